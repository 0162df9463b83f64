// Splitting a review by cell: every record goes to its cell's review, in the order read, so that
// a cell's quarters and trend are those of its own log.
#include "lib/review/cells.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace parapick::review {

std::vector<CellReview> split_by_cell(Review& r) {
  std::vector<CellReview> out(r.cells.size());
  for (std::size_t k = 0; k < r.cells.size(); ++k) {
    const CellSeen& seen = r.cells[k];
    out[k].cell = seen.name;
    Review& c = out[k].review;
    c.cells = {seen};  // its records' cell is 0, in here
    c.first_ms = seen.first_ms;
    c.last_ms = seen.last_ms;
    c.jobs = seen.jobs;
  }
  // A record whose cell is not in r.cells (a review made by hand) belongs to no row.
  // Moved, not copied: a week's records are most of the review's memory.
  auto take = [&](auto member) {
    for (auto& x : r.*member) {
      if (x.cell >= out.size()) continue;
      auto& into = out[x.cell].review.*member;
      x.cell = 0;
      into.push_back(std::move(x));
    }
    (r.*member).clear();
    (r.*member).shrink_to_fit();
  };
  take(&Review::operations);
  take(&Review::alignments);
  take(&Review::placements);
  take(&Review::snapshots);
  std::sort(out.begin(), out.end(),
            [](const CellReview& a, const CellReview& b) { return a.cell < b.cell; });
  for (auto& c : out) c.summary = summarize(c.review);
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
