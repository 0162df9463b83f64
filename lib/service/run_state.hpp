// What a restart does with the daemon's progress on disk (the state file: its schema, phases and
// writing in lib/config/state_file.hpp): start afresh, resume at an operation, or ask the operator
// first, and what the operator's answer to that question means. Pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "lib/config/state_file.hpp"

namespace parapick::service {

/// What a restart does with a state it finds.
struct ResumePlan {
  enum class Kind { fresh, resume, ask_operator };
  Kind kind = Kind::fresh;
  int cycle = 0, operation = 0;
  std::string reason;  ///< for ask_operator: what is known, and the decisions
  /// resume: the state was left by a crash while running (not by an ending the daemon wrote, nor
  /// during an ending the operator had asked for). Only then may `service.resume_after_crash:
  /// automatic` resume without an operator.
  bool after_crash = false;
};

/// True for the phases written when a job ends (done, stopped, aborted, failed, idle).
bool is_terminal_phase(config::RunPhase phase);

/// The operation after the state's one (the next cycle's first after a cycle's last); Kind::fresh
/// when that was the job's last.
ResumePlan next_after(const config::RunState& state, std::size_t operations_per_cycle);

/// From the state left behind and the job now loaded (its digest must match to resume).
ResumePlan plan_resume(const config::RunState& state, std::uint64_t job_digest,
                       std::size_t operations_per_cycle);

/// The operator's answer to ask_operator: "retry" (the gripper is empty and the part is back at its
/// pick place: redo the operation) or "skip" (the part was taken out by hand: go on with the next).
/// When the job changed since (another digest), only "skip" is allowed and starts it afresh.
/// Returns the plan, or std::nullopt for a decision that does not apply.
std::optional<ResumePlan> plan_after_ack(const config::RunState& state, const std::string& decision,
                                         std::uint64_t job_digest,
                                         std::size_t operations_per_cycle);

}  // namespace parapick::service
