// The shift review: reads the JSON-lines event logs (schema in lib/cell/events.hpp) and the
// failure snapshots that `parapick run` and `parapick serve` leave in a log directory, and
// answers what happened: operations, success rate, failures by reason, cycle times, robot moves
// per alignment, final errors, and how the coarse correction trended (a growing coarse correction
// is the usual sign of a camera that moved or a calibration gone bad).
//
// In stages, a file each:
//   calendar.hpp     times: the command line's and the log's in, the outputs' out
//   reading.hpp      logs in, compact records out (streaming, parallel, damage counted)
//   statistics.hpp   records to the figures and the drift warning
//   cells.hpp        the records split by cell, for the review across cells (--by-cell)
//   text_output.cpp, json_output.cpp, html_output.cpp   the three ways out, declared here
//   html_cells.cpp   the HTML page across cells; html_parts.hpp what both pages draw with
//   plot_axes.hpp    the HTML plots' round ticks and clock-time axes
// Pure apart from reading the files it is given; read_logs uses a thread per core internally,
// everything else is single-threaded and thread-compatible.
#pragma once

#include <string>

#include "lib/common/json.hpp"
#include "lib/review/calendar.hpp"
#include "lib/review/cells.hpp"
#include "lib/review/reading.hpp"
#include "lib/review/statistics.hpp"

namespace parapick::review {

common::Json to_json(const Review& r, const Summary& s);
std::string to_text(const Review& r, const Summary& s);
/// One self-contained HTML file: inline CSS and SVG, snapshots as data: URIs, no scripts.
std::string to_html(const Review& r, const Summary& s);

// Across cells (--by-cell): `cells` from split_by_cell(r), `r` what is left of the whole review.
/// {"cells": [{"cell", then the keys of to_json's figures (operations, succeeded, failed,
/// success_rate, failures_by_reason, cycle_time_s, alignments, moves_per_alignment,
/// final_abs_errors, coarse_correction_mm, drift_warning), from, to, jobs, snapshots}]}.
common::Json to_json(const std::vector<CellReview>& cells);
/// A table, a row per cell, then each cell's drift warning.
std::string to_text(const Review& r, const std::vector<CellReview>& cells);
/// The cells side by side: their table, and one plot per figure with a line (or dots) per cell.
std::string to_html(const Review& r, const std::vector<CellReview>& cells);

}  // namespace parapick::review
