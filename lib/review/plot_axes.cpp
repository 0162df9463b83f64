#include "lib/review/plot_axes.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "lib/common/time.hpp"

namespace parapick::review {

namespace {

// Slack for the divisions below: 0.3 / 0.1 is 2.9999999999999996, and an axis must not grow by
// a tick for that.
constexpr double kSlack = 1e-9;

// m * 10^e computed so that k * step is the double nearest the decimal (3 * 0.1 would be
// 0.30000000000000004, which a test comparing labels to multiples would trip on).
double multiple(long long k, int m, int e) {
  const double scaled = static_cast<double>(k) * m;
  return e < 0 ? scaled / std::pow(10.0, -e) : scaled * std::pow(10.0, e);
}

// Floor division of possibly negative ms.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a / b - (a % b != 0 && a < 0);
}

Axis numbers_after(std::int64_t first_ms, double span, double unit_ms, const char* unit,
                   int max_intervals) {
  const NiceTicks n = nice_ticks(0, span > 0 ? span : 1, max_intervals);
  Axis a;
  a.lo = static_cast<double>(first_ms) + n.lo * unit_ms;
  a.hi = static_cast<double>(first_ms) + n.hi * unit_ms;
  for (double v : n.values)
    a.ticks.push_back({static_cast<double>(first_ms) + v * unit_ms, tick_label(v, n), {}});
  a.title =
      fmt::format("{} after {}", unit, common::format_ms(first_ms, "%Y-%m-%d %H:%M:%S", true));
  return a;
}

}  // namespace

NiceTicks nice_ticks(double lo, double hi, int max_intervals, double min_step, TickFit fit) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= std::max(std::abs(lo), std::abs(hi)) * kSlack) {
    const double half = lo == 0 ? 1 : std::abs(lo) * 0.1;
    lo -= half, hi += half;
  }
  max_intervals = std::max(1, max_intervals);
  if (!(min_step > 0) || !std::isfinite(min_step)) min_step = 0;
  // From a power of ten below the step that would fit exactly, up: the first that fits wins.
  int e = static_cast<int>(std::floor(std::log10((hi - lo) / max_intervals))) - 1;
  for (;; ++e) {
    for (const int m : {1, 2, 5}) {
      const double step = multiple(1, m, e);
      if (step < min_step * (1 - kSlack)) continue;
      long long k0, k1;
      if (fit == TickFit::cover) {
        k0 = static_cast<long long>(std::floor(lo / step + kSlack));
        k1 = std::max(k0 + 1, static_cast<long long>(std::ceil(hi / step - kSlack)));
      } else {
        k0 = static_cast<long long>(std::ceil(lo / step - kSlack));
        k1 = static_cast<long long>(std::floor(hi / step + kSlack));
        // No multiple of min_step inside (counts between 0.5 and 0.9): a coarser step has none
        // either, so the axis has to grow.
        if (k1 < k0) return nice_ticks(lo, hi, max_intervals, min_step, TickFit::cover);
      }
      if (k1 - k0 > max_intervals) continue;
      NiceTicks t;
      t.step = step;
      t.exponent = e;
      for (long long k = k0; k <= k1; ++k) t.values.push_back(multiple(k, m, e));
      t.lo = fit == TickFit::cover ? t.values.front() : lo;
      t.hi = fit == TickFit::cover ? t.values.back() : hi;
      return t;
    }
  }
}

std::string tick_label(double value, const NiceTicks& ticks) {
  if (std::abs(value) < ticks.step * kSlack) value = 0;  // no "-0"
  return fmt::format("{:.{}f}", value, std::max(0, -ticks.exponent));
}

Axis number_axis(double lo, double hi, int max_intervals, double min_step, TickFit fit) {
  const NiceTicks n = nice_ticks(lo, hi, max_intervals, min_step, fit);
  Axis a;
  a.lo = n.lo, a.hi = n.hi;
  for (double v : n.values) a.ticks.push_back({v, tick_label(v, n), {}});
  return a;
}

Axis time_axis(std::int64_t first_ms, std::int64_t last_ms, int max_intervals) {
  if (last_ms < first_ms) std::swap(first_ms, last_ms);
  max_intervals = std::max(1, max_intervals);
  const std::int64_t span = last_ms - first_ms;
  if (span < 60'000) return numbers_after(first_ms, span / 1e3, 1e3, "seconds", max_intervals);
  if (span < 600'000) return numbers_after(first_ms, span / 6e4, 6e4, "minutes", max_intervals);
  // Steps a clock is read in; past a week, whole weeks.
  static constexpr std::array<std::int64_t, 15> kMinutes = {
      1, 2, 5, 10, 15, 30, 60, 120, 180, 360, 720, 1440, 2 * 1440, 3 * 1440, 7 * 1440};
  // Aligned to the local clock at the first event (a change of daylight saving time within the
  // span shifts the later ticks' labels by the hour; the positions stay right).
  const std::int64_t offset = common::local_offset_ms(first_ms);
  std::int64_t step = 0, k0 = 0, k1 = 0;
  for (std::size_t i = 0;; ++i) {
    step =
        (i < kMinutes.size() ? kMinutes[i] : kMinutes.back() * (i - kMinutes.size() + 2)) * 60'000;
    k0 = floor_div(first_ms + offset, step);
    k1 = -floor_div(-(last_ms + offset), step);
    if (k1 - k0 <= max_intervals) break;
  }
  Axis a;
  a.clock = true;
  a.lo = static_cast<double>(k0 * step - offset);
  a.hi = static_cast<double>(k1 * step - offset);
  std::string previous_date;
  for (std::int64_t k = k0; k <= k1; ++k) {
    const std::int64_t at = k * step - offset;
    std::string date = common::format_ms(at, "%Y-%m-%d", true);
    a.ticks.push_back({static_cast<double>(at), common::format_ms(at, "%H:%M", true),
                       date != previous_date ? date : std::string()});
    previous_date = std::move(date);
  }
  const bool one_day = std::all_of(a.ticks.begin() + 1, a.ticks.end(),
                                   [](const AxisTick& t) { return t.date.empty(); });
  a.title = one_day ? "local time, " + a.ticks.front().date : "local time";
  if (one_day) a.ticks.front().date.clear();
  return a;
}

}  // namespace parapick::review
