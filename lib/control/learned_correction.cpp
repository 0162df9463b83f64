#include "lib/control/learned_correction.hpp"

#include <algorithm>

#include "lib/control/context_entries.hpp"

namespace parapick::control {

MoveSize size_of(const geometry::Pose& p) {
  return {p.translation().norm(), geometry::rad_to_deg(Eigen::AngleAxisd(p.linear()).angle())};
}

std::optional<geometry::Pose> CorrectionTable::correction(const std::string& key,
                                                          std::uint64_t context) {
  if (!config_.enabled) return std::nullopt;
  const LearnedCorrection* e = entry_in_context(entries_, key, context);
  if (!e || e->samples == 0) return std::nullopt;
  return e->cam_T_correction;
}

bool CorrectionTable::learn(const std::string& key, std::uint64_t context,
                            const geometry::Pose& applied, const geometry::Pose& residual) {
  if (!config_.enabled) return false;
  const MoveSize r = size_of(residual);
  if (!(r.mm <= config_.max_residual_mm) || !(r.deg <= config_.max_residual_deg)) return false;
  const geometry::Pose target = residual * applied;  // L* = R L
  LearnedCorrection& e = entries_[key];
  if (e.context != context) e = LearnedCorrection{geometry::Pose::Identity(), 0, context};
  const double a = e.samples == 0 ? 1.0 : std::clamp(config_.rate, 0.0, 1.0);
  // From where the table stands (not from `applied`, which a restart or a reset may have
  // replaced) part of the way to the target: translation linearly, rotation along the geodesic.
  const geometry::Pose from = e.samples == 0 ? applied : e.cam_T_correction;
  const Eigen::Quaterniond q0(from.linear()), q1(target.linear());
  geometry::Pose next = geometry::Pose::Identity();
  next.linear() = q0.slerp(a, q1).normalized().toRotationMatrix();
  next.translation() = (1.0 - a) * from.translation() + a * target.translation();
  e.cam_T_correction = next;
  ++e.samples;
  return true;
}

}  // namespace parapick::control
