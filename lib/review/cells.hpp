// The review across cells (`parapick review DIR... --by-cell`): one review's records split by the
// cell that wrote them (reading.hpp: an event's `cell` key, or, in logs written before events
// named their cell, the log directory's name), each summarized as a review of that cell's logs
// alone would be. Pure (but for split_by_cell emptying the records it takes), single-threaded,
// thread-compatible; they do not throw (but std::bad_alloc).
#pragma once

#include <string>
#include <vector>

#include "lib/review/reading.hpp"
#include "lib/review/statistics.hpp"

namespace parapick::review {

struct CellReview {
  std::string cell;
  /// That cell's operations, alignments, placements and snapshots, in log order; its time span
  /// and jobs. What is not kept per cell (files, lines, traces, learned corrections, problems)
  /// is left empty: it is the whole review's.
  Review review;
  Summary summary;  ///< summarize(review)
};

/// One per cell of Review::cells (a cell with an event or a snapshot), in name order. Moves the
/// records (operations, alignments, placements, snapshots) out of `r` into the cells' reviews, so
/// that a week is not held twice; the rest of `r` (files, lines, cells, time span, problems)
/// stays, for what the outputs say of the whole.
std::vector<CellReview> split_by_cell(Review& r);

/// For a row of the table of cells: "61.1 -> 62.1 mm, +0.50 mm/h" (the first and last quarter's
/// mean coarse correction and the trend; ", DRIFT" with a drift warning), "mean 61.3 mm, no
/// trend" (fewer than kTrendMinimum), "-" (none).
std::string coarse_text(const Summary& s);
/// "marker_not_found 1, robot_fault 1", or "-".
std::string failures_text(const Summary& s);

}  // namespace parapick::review
