// The named ways an operation can end, and what to do about each (the cell file's `recovery`).
// Here rather than in lib/cell because the cell file names them: the sequencer (lib/cell) ends
// operations with them, lib/config reads the policy.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace parapick::config {

enum class Outcome {
  ok,
  marker_not_found,   ///< not seen (or not usable) at the look pose after the configured retries
  ambiguous,          ///< several equally good markers in view
  marker_left_image,  ///< lost during alignment (cut by the border, or gone)
  not_converged,      ///< still not aligned after the configured number of moves
  step_too_large,     ///< a move larger than the cap: not sent
  outside_workspace,  ///< a pose outside the workspace box: not sent
  robot_fault,
  camera_fault,
  link_lost,
  part_not_gripped,  ///< the gripper closed on nothing
  placed_off,        ///< the look after release saw the part beyond placement.tolerance
  part_lost,         ///< the look after release did not see the part where it was released
  // Not in the cell file's recovery: these always stop the job.
  aborted,  ///< halted by a STOP (ctl abort, a signal, the pendant) or an unexpected error; motion
            ///< latched
  state_not_saved,  ///< the state file could not record a step a restart depends on: nothing more
                    ///< was commanded
};
inline constexpr std::size_t kOutcomeCount = 15;
/// The outcomes the cell file's recovery may configure (1 .. this - 1).
inline constexpr std::size_t kConfigurableOutcomes = 13;

std::string_view to_string(Outcome o);
std::optional<Outcome> outcome_from_string(std::string_view s);

enum class RecoveryAction { retry, skip, stop };
std::string_view to_string(RecoveryAction a);

struct Recovery {
  RecoveryAction action = RecoveryAction::skip;
  int attempts = 0;  ///< retry: how many more tries before skipping
};

/// Defaults: retry detection and alignment problems, skip the operation for unsafe moves, stop the
/// job for hardware faults. A part in the gripper always turns "skip" into "stop". A retry of
/// placed_off picks the part up from where it lies and places it again; part_lost always stops
/// (the part may have stuck to the gripper: nothing may start before someone has looked).
struct RecoveryPolicy {
  std::array<Recovery, kOutcomeCount> by_outcome = {
      Recovery{RecoveryAction::skip, 0},   // ok (unused)
      Recovery{RecoveryAction::retry, 2},  // marker_not_found
      Recovery{RecoveryAction::skip, 0},   // ambiguous
      Recovery{RecoveryAction::retry, 1},  // marker_left_image
      Recovery{RecoveryAction::retry, 1},  // not_converged
      Recovery{RecoveryAction::skip, 0},   // step_too_large
      Recovery{RecoveryAction::skip, 0},   // outside_workspace
      Recovery{RecoveryAction::stop, 0},   // robot_fault
      Recovery{RecoveryAction::stop, 0},   // camera_fault
      Recovery{RecoveryAction::stop, 0},   // link_lost
      Recovery{RecoveryAction::stop, 0},   // part_not_gripped
      Recovery{RecoveryAction::retry, 1},  // placed_off: pick it up again and place it again
      Recovery{RecoveryAction::stop, 0},   // part_lost: it may be anywhere, the gripper included
      Recovery{RecoveryAction::stop, 0},   // aborted
      Recovery{RecoveryAction::stop, 0},   // state_not_saved
  };
  const Recovery& operator[](Outcome o) const { return by_outcome[static_cast<std::size_t>(o)]; }
  Recovery& operator[](Outcome o) { return by_outcome[static_cast<std::size_t>(o)]; }
};

}  // namespace parapick::config
