// The statistics of a review: percentiles, success and failure counts, and the trend of the
// coarse correction that raises the drift warning.
#include "lib/review/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace parapick::review {

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.n = static_cast<int>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {  // linear interpolation between closest ranks
    const double x = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(x);
    return i + 1 < v.size() ? v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
  };
  p.p50 = at(0.5);
  p.p95 = at(0.95);
  p.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  p.mean = sum / static_cast<double>(v.size());
  return p;
}

Summary summarize(const Review& r) {
  Summary s;
  s.operations = static_cast<int>(r.operations.size());
  std::vector<double> cycle;
  cycle.reserve(r.operations.size());
  for (const auto& o : r.operations) {
    if (o.outcome == "ok")
      ++s.succeeded;
    else
      ++s.failures_by_reason[o.outcome];
    cycle.push_back(o.duration_s);
  }
  s.failed = s.operations - s.succeeded;
  s.cycle_time_s = percentiles(std::move(cycle));
  std::vector<double> moves, coarse;
  std::array<std::vector<double>, 6> errs;
  std::vector<std::pair<double, double>> coarse_t;  // (hours since the first, mm)
  for (const auto& a : r.alignments) {
    moves.push_back(a.moves);
    for (int k = 0; k < 6; ++k)
      errs[k].push_back(
          std::abs(k == 4 ? a.final_errors[k] * 180.0 / std::numbers::pi : a.final_errors[k]));
    if (a.coarse_mm) {
      coarse.push_back(*a.coarse_mm);
      coarse_t.emplace_back((a.end_ms - r.first_ms) / 3.6e6, *a.coarse_mm);
    }
  }
  s.moves_per_alignment = percentiles(moves);
  for (int k = 0; k < 6; ++k) s.final_abs_errors[k] = percentiles(errs[k]);
  s.coarse_mm = percentiles(coarse);
  if (coarse_t.size() >= static_cast<std::size_t>(kTrendMinimum)) {
    const std::size_t q = coarse_t.size() / 4;
    double a = 0, b = 0;
    for (std::size_t i = 0; i < q; ++i)
      a += coarse_t[i].second, b += coarse_t[coarse_t.size() - 1 - i].second;
    s.coarse_first_quarter_mm = a / static_cast<double>(q);
    s.coarse_last_quarter_mm = b / static_cast<double>(q);
    double mt = 0, my = 0;
    for (const auto& [t, y] : coarse_t) mt += t, my += y;
    mt /= static_cast<double>(coarse_t.size());
    my /= static_cast<double>(coarse_t.size());
    double sxy = 0, sxx = 0;
    for (const auto& [t, y] : coarse_t) sxy += (t - mt) * (y - my), sxx += (t - mt) * (t - mt);
    // A rate per hour from a few minutes of log would be noise scaled up: only over half an hour.
    const double span_h = coarse_t.back().first - coarse_t.front().first;
    if (span_h >= 0.5 && sxx > 0) s.coarse_slope_mm_per_h = sxy / sxx;
    // Parts are scattered, so the coarse move varies; a drift is the last quarter's mean clearly
    // above the first's, by half again and by at least 2 mm.
    if (s.coarse_last_quarter_mm > 1.5 * s.coarse_first_quarter_mm &&
        s.coarse_last_quarter_mm - s.coarse_first_quarter_mm > 2.0)
      s.drift_warning = fmt::format(
          "the coarse correction grew from {:.1f} mm (first quarter) to {:.1f} mm (last quarter): "
          "has the camera moved, or the "
          "calibration gone bad? Run `parapick check`",
          s.coarse_first_quarter_mm, s.coarse_last_quarter_mm);
  }
  // The looks after release, per target and part, in log order (the latest correction last).
  std::map<std::string, std::array<std::vector<double>, 3>> seen;  // mm, |deg|, truth mm
  for (const auto& p : r.placements) {
    PlacedAt& at = s.placed[p.station];
    auto& v = seen[p.station];
    at.off += p.outcome == "placed_off";
    at.lost += p.outcome == "part_lost";
    if (p.mm) v[0].push_back(*p.mm);
    if (p.deg) v[1].push_back(std::abs(*p.deg));
    if (p.truth_mm) v[2].push_back(*p.truth_mm);
    if (p.correction_mm)
      at.correction_mm = p.correction_mm, at.correction_samples = p.correction_samples;
  }
  for (auto& [station, at] : s.placed) {
    const auto& v = seen[station];
    at.mm = percentiles(v[0]);
    at.deg = percentiles(v[1]);
    if (!v[2].empty()) at.truth_mean_mm = percentiles(v[2]).mean;
  }
  return s;
}

std::string placed_line(const std::string& station, const PlacedAt& p) {
  std::string o = fmt::format("placed  {}: ", station);
  if (p.mm.n)
    o += fmt::format("seen p50 {:.3f} mm, p95 {:.3f} mm, max {:.3f} mm, p95 {:.3f} deg ({} look{})",
                     p.mm.p50, p.mm.p95, p.mm.max, p.deg.p95, p.mm.n, p.mm.n == 1 ? "" : "s");
  else
    o += "never seen";
  o += fmt::format("; {} placed_off, {} part_lost", p.off, p.lost);
  if (p.truth_mean_mm) o += fmt::format("; true mean {:.3f} mm", *p.truth_mean_mm);
  if (p.correction_mm)
    o += fmt::format("; learned {:.3f} mm ({} samples)", *p.correction_mm, p.correction_samples);
  return o;
}

}  // namespace parapick::review
