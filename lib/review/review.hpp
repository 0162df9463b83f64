// The shift review: reads the JSON-lines event logs (schema in lib/cell/events.hpp) and the
// failure snapshots that `parapick run` and `parapick serve` leave in a log directory, and
// answers what happened: operations, success rate, failures by reason, cycle times, robot moves
// per alignment, final errors, and how the coarse correction trended (a growing coarse correction
// is the usual sign of a camera that moved or a calibration gone bad).
//
// Streaming: a week of logs (100,000 operations, 1.4 million lines) is read line by line, a file
// per core at a time, and only compact per-operation and per-alignment records are kept, plus the
// convergence traces of a few chosen alignments. Robust: truncated or garbled lines, unknown schema versions and
// snapshot files that are gone are counted, reported with examples, and skipped; the rest is
// still reviewed. Pure apart from reading the files it is given; read_logs uses a thread per core
// internally, everything else is single-threaded and thread-compatible.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/json.hpp"

namespace parapick::review {

struct Filter {
  std::optional<std::int64_t> since_ms, until_ms;  ///< UTC, ms since the epoch; until is exclusive
  /// Local time of day, minutes [start, end); end < start wraps past midnight (a night shift).
  std::optional<std::pair<int, int>> shift_min;
};

/// "2026-12-12T13:04:05.123Z" (or without ms, or a date "2026-12-12" = its local midnight, or
/// local "2026-12-12T06:00"). nullopt for anything else.
std::optional<std::int64_t> parse_time_ms(const std::string& text);
/// "06:00-14:00" as minutes; nullopt for anything else.
std::optional<std::pair<int, int>> parse_shift(const std::string& text);

struct Operation {
  std::int64_t end_ms = 0;
  int cycle = 0, operation = 0;
  std::string part, target, outcome, message;
  double duration_s = 0.0;
};

struct Alignment {
  std::int64_t end_ms = 0;
  int moves = 0;
  std::array<double, 6> final_errors{};  ///< e1..e4 px, e5 rad, e6 mm, as logged
  std::optional<double> coarse_mm;       ///< the first (coarse) move's translation
};

/// One alignment's e1..e6 at every step: the paper's Fig. 7, for all six errors.
struct Trace {
  std::string label;  ///< "red_block pick, cycle 3 op 0, 2026-12-12 13:04"
  int moves = 0;
  std::vector<std::array<double, 6>> steps;
};

struct Snapshot {
  std::string events_file, image_file;  ///< image_file empty when it is missing
  std::string time, part, target, outcome, message;
};

struct Problems {
  int bad_lines = 0;           ///< not JSON, truncated, or without kind
  int unknown_schema = 0;      ///< another parapick.events version, or not ours
  int missing_snapshot_files = 0;
  int unreadable_files = 0;
  int long_lines = 0;          ///< over 1 MiB: damage, skipped without being parsed
  std::vector<std::string> examples;  ///< the first few, "file:line: why"
  bool any() const { return bad_lines || unknown_schema || missing_snapshot_files || unreadable_files || long_lines; }
};

/// The learned first-move correction a station was last aligned with (strategy fast).
struct LearnedSeen {
  double mm = 0, deg = 0;  ///< size of the correction
  int samples = 0;
  std::int64_t time_ms = 0;
};

struct Review {
  std::vector<std::string> files;
  std::map<std::string, LearnedSeen> learned;  ///< by "phase/station", the latest seen
  std::int64_t first_ms = 0, last_ms = 0;
  long lines = 0;
  int jobs = 0;
  std::vector<Operation> operations;
  std::vector<Alignment> alignments;
  std::vector<Trace> traces;  ///< the alignments that took the most moves, then the latest
  std::vector<Snapshot> snapshots;
  Problems problems;
};

/// Reads event logs: files, or directories (their events-*.jsonl files, and snapshots/).
Review read_logs(const std::vector<std::string>& paths, const Filter& filter, std::size_t traces_kept = 6);

struct Percentiles {
  double p50 = 0, p95 = 0, max = 0, mean = 0;
  int n = 0;
};
Percentiles percentiles(std::vector<double> values);

/// Fewer coarse corrections than this give no trend and no drift warning.
inline constexpr int kTrendMinimum = 8;

struct Summary {
  int operations = 0, succeeded = 0, failed = 0;
  std::map<std::string, int> failures_by_reason;
  Percentiles cycle_time_s, moves_per_alignment;
  std::array<Percentiles, 6> final_abs_errors;  ///< of |e1|..|e6| (e5 in degrees here)
  Percentiles coarse_mm;
  double coarse_first_quarter_mm = 0, coarse_last_quarter_mm = 0;
  std::optional<double> coarse_slope_mm_per_h;  ///< least squares; only over half an hour of log or more
  std::string drift_warning;  ///< empty when the coarse correction did not grow
};
Summary summarize(const Review& r);

common::Json to_json(const Review& r, const Summary& s);
std::string to_text(const Review& r, const Summary& s);
/// One self-contained HTML file: inline CSS and SVG, snapshots as data: URIs, no scripts.
std::string to_html(const Review& r, const Summary& s);

}  // namespace parapick::review
