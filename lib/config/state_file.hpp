// The daemon's progress on disk (state.json): which job, which operation, and whether a part may
// be in the gripper, written atomically (temporary file, fsync, rename, fsync of the directory) at
// every step that matters, so that after a crash or a power cut the daemon resumes at the right
// operation and never picks a part twice or forgets one in the gripper. What a restart makes of
// it: lib/service/run_state.hpp.
//
// Schema "parapick.state/1":
//   {"schema", "job": path, "job_digest": FNV-1a of the job text, "cycles": total, "cycle",
//    "operation", "part", "phase", "updated": ISO time}
// phase, while a job runs (a restart finding one of these found a crash):
//   started (operation begun, gripper open), holding (the gripper was told to close: a part may be
//   held), placed (the operation's part released at its target);
// and when it has ended (terminal: a restart never takes these for a crash):
//   idle (no job yet), done (completed), stopped | aborted | failed (ended by ctl stop, by an abort
//   or a signal, by a fault whose recovery is stop; cycle and operation say where `ctl start`
//   resumes), awaiting_operator (a part may be held, or the state could not be recorded: a
//   decision is needed before anything moves).
// A write that a resume depends on (operation_start, gripping) is a precondition of the step: it
// must succeed before the step is commanded (lib/cell/sequencer.hpp, Checkpoint).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/vocabulary.hpp"

namespace parapick::config {

inline constexpr const char* kStateSchema = "parapick.state/1";

/// The phases above; the strings are what state.json says ("phase", and `status`'s progress):
/// never change one.
enum class RunPhase {
  started,
  holding,
  placed,
  idle,
  done,
  stopped,
  aborted,
  failed,
  awaiting_operator
};
inline constexpr common::Vocabulary<RunPhase, 9> kRunPhases{{{
    {RunPhase::started, "started"},
    {RunPhase::holding, "holding"},
    {RunPhase::placed, "placed"},
    {RunPhase::idle, "idle"},
    {RunPhase::done, "done"},
    {RunPhase::stopped, "stopped"},
    {RunPhase::aborted, "aborted"},
    {RunPhase::failed, "failed"},
    {RunPhase::awaiting_operator, "awaiting_operator"},
}}};
constexpr std::string_view to_string(RunPhase p) {
  return kRunPhases.name(p);
}
/// std::nullopt for a phase this version does not write (read_state asks the operator then).
constexpr std::optional<RunPhase> run_phase_from_string(std::string_view s) {
  return kRunPhases.find(s);
}

struct RunState {
  std::string job;
  std::uint64_t job_digest = 0;
  int cycles = 1;
  int cycle = 0;
  int operation = 0;
  std::string part;
  RunPhase phase = RunPhase::idle;
  std::string note;  ///< for awaiting_operator: what the daemon knows
  /// An ending the operator asked for while the job ran (stop, abort, pause), written when asked:
  /// a restart that finds it knows the job did not crash, even if the job's own end never reached
  /// the disk. "" when none.
  std::string ending;
};

std::uint64_t text_digest(const std::string& text);

/// Writes atomically and durably (common::write_file_atomically, mode 0640 when new); throws
/// common::FileError naming the path when it cannot.
void write_state(const std::string& path, const RunState& state);
/// std::nullopt when there is no file; throws ConfigError naming the file for a damaged one. A
/// phase this version does not know is read as awaiting_operator, its note saying so.
std::optional<RunState> read_state(const std::string& path);
/// What the operator is told of a phase this version does not know (read_state's note, and the
/// resume plan's reason for asking).
std::string unknown_phase_note(std::string_view phase);

}  // namespace parapick::config
