#include "lib/control/placement_offset.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "lib/control/context_entries.hpp"
#include "lib/geometry/pose.hpp"

namespace parapick::control {

namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

double PlanarOffset::mm() const {
  return std::hypot(x_mm, y_mm);
}
double PlanarOffset::deg() const {
  return std::abs(geometry::rad_to_deg(yaw_rad));
}

PlanarOffset compose(const PlanarOffset& a, const PlanarOffset& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return {a.x_mm + c * b.x_mm - s * b.y_mm, a.y_mm + s * b.x_mm + c * b.y_mm,
          geometry::wrap_angle(a.yaw_rad + b.yaw_rad)};
}

PlanarOffset inverse(const PlanarOffset& a) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return {-(c * a.x_mm + s * a.y_mm), -(-s * a.x_mm + c * a.y_mm),
          geometry::wrap_angle(-a.yaw_rad)};
}

PlanarOffset PlacementTable::predict(const std::vector<PlacementSample>& samples,
                                     const std::optional<ReleaseYaws>& at) const {
  if (samples.empty()) return {};
  std::vector<double> x, y, yaw;
  for (const auto& s : samples)
    x.push_back(s.error.x_mm), y.push_back(s.error.y_mm), yaw.push_back(s.error.yaw_rad);
  const double mx = median(x), my = median(y), myaw = median(yaw);
  std::vector<double> off_mm, off_deg;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    off_mm.push_back(std::hypot(x[i] - mx, y[i] - my));
    off_deg.push_back(std::abs(geometry::rad_to_deg(yaw[i] - myaw)));
  }
  // About 3 sigmas of a normal spread, from the median deviation (a 2-D distance's median is
  // 1.18 sigma, a 1-D one's 0.67); never tighter than a knock's size, so that the cell's own
  // spread (or a real slope) is not taken for knocks. Three samples or fewer cannot tell a knock
  // from a slope: none is left out then.
  const double limit_mm = std::max(config_.knock_mm, 2.55 * median(off_mm));
  const double limit_deg = std::max(config_.knock_deg, 4.45 * median(off_deg));
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (samples.size() <= 3 || (off_mm[i] <= limit_mm && off_deg[i] <= limit_deg))
      kept.push_back(i);
  // Each limit keeps at least half; together they could, in principle, keep none.
  if (kept.empty())
    for (std::size_t i = 0; i < samples.size(); ++i) kept.push_back(i);

  // The turns, relative to the first sample's (so that a turn through +-180 degrees stays
  // continuous), then centred over the samples that have them.
  const auto first = std::find_if(samples.begin(), samples.end(),
                                  [](const PlacementSample& s) { return s.yaws.has_value(); });
  const ReleaseYaws ref = first != samples.end() ? *first->yaws : ReleaseYaws{};
  auto turns = [&](const ReleaseYaws& r) {
    return Eigen::Vector2d(geometry::wrap_angle(r.pick_rad - ref.pick_rad),
                           geometry::wrap_angle(r.place_rad - ref.place_rad));
  };
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  int with_turns = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<std::optional<Eigen::Vector2d>> f(samples.size());  // each kept sample's turns
  for (const std::size_t i : kept) {
    mean += Eigen::Vector3d(x[i], y[i], yaw[i]);
    if (samples[i].yaws) centre += *(f[i] = turns(*samples[i].yaws)), ++with_turns;
  }
  mean /= static_cast<double>(kept.size());
  if (with_turns > 0) centre /= with_turns;
  // Ridge least squares for the slopes, the intercept the mean (both regressors centred); and the
  // range of the turns sampled, beyond which no slope is followed (a slope seen over 20 degrees
  // says nothing of 170).
  Eigen::Matrix2d normal = config_.yaw_ridge_rad2 * Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 2, 3> rhs = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  for (const std::size_t i : kept) {
    if (!f[i]) continue;  // at the centre: no say in the slopes
    const Eigen::Vector2d d = *f[i] - centre;
    normal += d * d.transpose();
    rhs += d * (Eigen::Vector3d(x[i], y[i], yaw[i]) - mean).transpose();
    lo = lo.cwiseMin(d), hi = hi.cwiseMax(d);  // the centre lies within the range
  }
  const Eigen::Matrix<double, 2, 3> slopes = normal.ldlt().solve(rhs);
  const Eigen::Vector2d q = at && with_turns > 0
                                ? Eigen::Vector2d((turns(*at) - centre).cwiseMax(lo).cwiseMin(hi))
                                : Eigen::Vector2d::Zero();
  const Eigen::Vector3d e = mean + slopes.transpose() * q;
  return {e.x(), e.y(), geometry::wrap_angle(e.z())};
}

std::optional<PlanarOffset> PlacementTable::correction(const std::string& key,
                                                       std::uint64_t context,
                                                       const std::optional<ReleaseYaws>& at) {
  if (!config_.enabled) return std::nullopt;
  const LearnedPlacement* entry = entry_in_context(entries_, key, context);
  if (!entry || entry->samples.empty()) return std::nullopt;
  PlanarOffset c = inverse(predict(entry->samples, at));
  if (const double mm = c.mm(); mm > config_.cap_mm)
    c.x_mm *= config_.cap_mm / mm, c.y_mm *= config_.cap_mm / mm;
  const double cap = geometry::deg_to_rad(config_.cap_deg);
  c.yaw_rad = std::clamp(c.yaw_rad, -cap, cap);
  return c;
}

bool PlacementTable::learn(const std::string& key, std::uint64_t context,
                           const PlanarOffset& applied, const PlanarOffset& measured,
                           const std::optional<ReleaseYaws>& at) {
  if (!config_.enabled) return false;
  const PlanarOffset e = compose(inverse(applied), measured);
  if (!(e.mm() <= config_.max_sample_mm) || !(e.deg() <= config_.max_sample_deg)) return false;
  LearnedPlacement& entry = entries_[key];
  if (entry.context != context) entry = LearnedPlacement{{}, context};
  entry.samples.push_back({e, at});
  const auto window = static_cast<std::size_t>(std::max(1, config_.window));
  if (entry.samples.size() > window)
    entry.samples.erase(entry.samples.begin(),
                        entry.samples.end() - static_cast<std::ptrdiff_t>(window));
  return true;
}

}  // namespace parapick::control
