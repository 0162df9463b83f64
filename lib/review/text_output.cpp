// The review as the terminal summary `parapick review` prints: a line per figure, times local.
#include "lib/review/review.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "lib/review/calendar.hpp"

namespace parapick::review {

namespace {
std::string skipped(const Problems& p) {
  return fmt::format(
      "skipped  {} bad line(s), {} over 1 MiB, {} of an unknown schema, {} missing snapshot "
      "file(s), {} unreadable file(s)",
      p.bad_lines, p.long_lines, p.unknown_schema, p.missing_snapshot_files, p.unreadable_files);
}
}  // namespace

std::string to_text(const Review& r, const Summary& s) {
  std::string o;
  o += fmt::format(
      "{} file(s), {} lines, {} job(s){}\n", r.files.size(), r.lines, r.jobs,
      r.first_ms ? fmt::format(", {} to {}", short_local(r.first_ms), short_local(r.last_ms)) : "");
  o += fmt::format("operations  {}: {} succeeded, {} failed ({:.1f} % success)\n", s.operations,
                   s.succeeded, s.failed, s.operations ? 100.0 * s.succeeded / s.operations : 0.0);
  for (const auto& [k, v] : s.failures_by_reason) o += fmt::format("  {:<22} {}\n", k, v);
  o += fmt::format("cycle time  p50 {:.2f} s, p95 {:.2f} s, max {:.2f} s\n", s.cycle_time_s.p50,
                   s.cycle_time_s.p95, s.cycle_time_s.max);
  o += fmt::format("moves per alignment  mean {:.2f}, p95 {:.0f}, max {:.0f} ({} alignments)\n",
                   s.moves_per_alignment.mean, s.moves_per_alignment.p95, s.moves_per_alignment.max,
                   s.moves_per_alignment.n);
  const auto& e = s.final_abs_errors;
  o += fmt::format(
      "final errors (mean / p95)  e1..e4 {:.3f}/{:.3f} {:.3f}/{:.3f} {:.3f}/{:.3f} {:.3f}/{:.3f} "
      "px, e5 {:.3f}/{:.3f} deg, "
      "e6 {:.3f}/{:.3f} mm\n",
      e[0].mean, e[0].p95, e[1].mean, e[1].p95, e[2].mean, e[2].p95, e[3].mean, e[3].p95, e[4].mean,
      e[4].p95, e[5].mean, e[5].p95);
  if (s.coarse_mm.n >= kTrendMinimum)
    o += fmt::format(
        "coarse correction  mean {:.1f} mm; first quarter {:.1f} mm, last quarter {:.1f} mm, trend "
        "{}\n",
        s.coarse_mm.mean, s.coarse_first_quarter_mm, s.coarse_last_quarter_mm,
        s.coarse_slope_mm_per_h ? fmt::format("{:+.2f} mm/h", *s.coarse_slope_mm_per_h)
                                : "n/a (under half an hour)");
  else if (s.coarse_mm.n)
    o += fmt::format("coarse correction  mean {:.1f} mm (too few alignments for a trend)\n",
                     s.coarse_mm.mean);
  if (!s.drift_warning.empty()) o += "WARNING: " + s.drift_warning + "\n";
  for (const auto& [k, v] : r.learned)
    o += fmt::format(
        "learned correction  {}: {:.3f} mm, {:.3f} deg ({} samples); one move in {} of {}\n", k,
        v.mm, v.deg, v.samples, v.one_move, v.applied);
  for (const auto& [k, v] : s.placed) o += placed_line(k, v) + "\n";
  if (!r.snapshots.empty()) o += fmt::format("failure snapshots  {}\n", r.snapshots.size());
  const auto& p = r.problems;
  if (p.any()) {
    o += skipped(p) + "\n";
    for (const auto& x : p.examples) o += "  " + x + "\n";
  }
  return o;
}

std::string to_text(const Review& r, const std::vector<CellReview>& cells) {
  std::size_t w = 4;
  for (const auto& c : cells) w = std::max(w, c.cell.size());
  std::string o =
      fmt::format("{} cell(s), {} file(s), {} lines\n", cells.size(), r.files.size(), r.lines);
  o += fmt::format("{:<{}}  {:>10}  {:>9}  {:>8}  {:>9}  {:>9}  {:>5}  {:<34}  {}\n", "cell", w,
                   "operations", "succeeded", "success", "cycle p50", "cycle p95", "moves",
                   "coarse correction (quarters)", "failures");
  for (const auto& c : cells) {
    const Summary& s = c.summary;
    o += fmt::format(
        "{:<{}}  {:>10}  {:>9}  {:>6.1f} %  {:>7.2f} s  {:>7.2f} s  {:>5.2f}  {:<34}  {}\n", c.cell,
        w, s.operations, s.succeeded, s.operations ? 100.0 * s.succeeded / s.operations : 0.0,
        s.cycle_time_s.p50, s.cycle_time_s.p95, s.moves_per_alignment.mean, coarse_text(s),
        failures_text(s));
  }
  for (const auto& c : cells)
    if (!c.summary.drift_warning.empty())
      o += fmt::format("WARNING {}: {}\n", c.cell, c.summary.drift_warning);
  if (r.problems.any()) o += skipped(r.problems) + " (the review without --by-cell lists them)\n";
  return o;
}

}  // namespace parapick::review
