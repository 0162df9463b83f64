#include "lib/config/recovery_policy.hpp"

namespace parapick::config {

namespace {
constexpr std::array<std::string_view, kOutcomeCount> kNames = {"ok",
                                                                "marker_not_found",
                                                                "ambiguous",
                                                                "marker_left_image",
                                                                "not_converged",
                                                                "step_too_large",
                                                                "outside_workspace",
                                                                "robot_fault",
                                                                "camera_fault",
                                                                "link_lost",
                                                                "part_not_gripped",
                                                                "placed_off",
                                                                "part_lost",
                                                                "aborted",
                                                                "state_not_saved"};
}

std::string_view to_string(Outcome o) {
  return kNames[static_cast<std::size_t>(o)];
}

std::optional<Outcome> outcome_from_string(std::string_view s) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == s) return static_cast<Outcome>(i);
  return std::nullopt;
}

std::string_view to_string(RecoveryAction a) {
  switch (a) {
    case RecoveryAction::retry:
      return "retry";
    case RecoveryAction::skip:
      return "skip";
    case RecoveryAction::stop:
      return "stop";
  }
  return "?";
}

}  // namespace parapick::config
