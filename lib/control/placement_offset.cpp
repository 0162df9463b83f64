#include "lib/control/placement_offset.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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

std::optional<PlanarOffset> PlacementTable::correction(const std::string& key,
                                                       std::uint64_t context) {
  if (!config_.enabled) return std::nullopt;
  const LearnedPlacement* entry = entry_in_context(entries_, key, context);
  if (!entry || entry->errors.empty()) return std::nullopt;
  const auto& errors = entry->errors;
  std::vector<double> x, y, yaw;
  for (const auto& e : errors) x.push_back(e.x_mm), y.push_back(e.y_mm), yaw.push_back(e.yaw_rad);
  PlanarOffset c = inverse({median(x), median(y), median(yaw)});
  if (const double mm = c.mm(); mm > config_.cap_mm)
    c.x_mm *= config_.cap_mm / mm, c.y_mm *= config_.cap_mm / mm;
  const double cap = geometry::deg_to_rad(config_.cap_deg);
  c.yaw_rad = std::clamp(c.yaw_rad, -cap, cap);
  return c;
}

bool PlacementTable::learn(const std::string& key, std::uint64_t context,
                           const PlanarOffset& applied, const PlanarOffset& measured) {
  if (!config_.enabled) return false;
  const PlanarOffset e = compose(inverse(applied), measured);
  if (!(e.mm() <= config_.max_sample_mm) || !(e.deg() <= config_.max_sample_deg)) return false;
  LearnedPlacement& entry = entries_[key];
  if (entry.context != context) entry = LearnedPlacement{{}, context};
  entry.errors.push_back(e);
  const auto window = static_cast<std::size_t>(std::max(1, config_.window));
  if (entry.errors.size() > window)
    entry.errors.erase(entry.errors.begin(),
                       entry.errors.end() - static_cast<std::ptrdiff_t>(window));
  return true;
}

}  // namespace parapick::control
