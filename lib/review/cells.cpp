// Splitting a review by cell: every record goes to its cell's review, in the order read, so that
// a cell's quarters and trend are those of its own log.
#include "lib/review/cells.hpp"

#include <fmt/format.h>

#include <map>

namespace parapick::review {

std::vector<CellReview> split_by_cell(const Review& r) {
  std::map<std::string, Review> by;
  for (const auto& [name, seen] : r.cells) {
    Review& c = by[name];
    c.first_ms = seen.first_ms;
    c.last_ms = seen.last_ms;
    c.jobs = seen.jobs;
  }
  for (const auto& x : r.operations) by[x.cell].operations.push_back(x);
  for (const auto& x : r.alignments) by[x.cell].alignments.push_back(x);
  for (const auto& x : r.placements) by[x.cell].placements.push_back(x);
  for (const auto& x : r.snapshots) by[x.cell].snapshots.push_back(x);
  std::vector<CellReview> out;
  out.reserve(by.size());
  for (auto& [name, review] : by) {
    Summary s = summarize(review);
    out.push_back(CellReview{name, std::move(review), std::move(s)});
  }
  return out;
}

std::string coarse_text(const Summary& s) {
  if (s.coarse_mm.n == 0) return "-";
  if (s.coarse_mm.n < kTrendMinimum)
    return fmt::format("mean {:.1f} mm, no trend", s.coarse_mm.mean);
  return fmt::format(
      "{:.1f} -> {:.1f} mm, {}{}", s.coarse_first_quarter_mm, s.coarse_last_quarter_mm,
      s.coarse_slope_mm_per_h ? fmt::format("{:+.2f} mm/h", *s.coarse_slope_mm_per_h) : "trend n/a",
      s.drift_warning.empty() ? "" : ", DRIFT");
}

std::string failures_text(const Summary& s) {
  std::string o;
  for (const auto& [k, v] : s.failures_by_reason)
    o += fmt::format("{}{} {}", o.empty() ? "" : ", ", k, v);
  return o.empty() ? "-" : o;
}

}  // namespace parapick::review
