// The review's first stage: event logs in, compact records out. Finds the logs (files, or the
// events-*.jsonl files and snapshots/ of directories), reads them a file per core at a time, and
// keeps per operation and per alignment only what the statistics and the outputs need, plus the
// convergence traces of a few chosen alignments; the memory stays bounded by that, not by the
// size of the logs (a week: 100,000 operations, 1.4 million lines).
//
// What can fail: damage in the logs never throws. Truncated or garbled lines, another schema
// version, lines over 1 MiB, files that cannot be read and snapshot images that are gone are
// counted in Problems, with the first few as examples, and skipped; the rest is still reviewed.
// A directory that cannot be listed is read as empty.
// Thread-safety: read_logs starts its own threads and joins them before it returns; two calls
// may run at once. The records are plain values.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace parapick::review {

struct Filter {
  std::optional<std::int64_t> since_ms, until_ms;  ///< UTC, ms since the epoch; until is exclusive
  /// Local time of day, minutes [start, end); end < start wraps past midnight (a night shift).
  std::optional<std::pair<int, int>> shift_min;
};

// Each record's `cell`: which cell wrote it, an index into Review::cells (an index, not the name:
// a week holds half a million records). A cell is named by the `cell` key of its events, or, in a
// log written before events named their cell, by the directory its log file is in.

struct Operation {
  std::int64_t end_ms = 0;
  int cycle = 0, operation = 0;
  std::string part, target, outcome, message;
  std::uint32_t cell = 0;
  double duration_s = 0.0;
};

struct Alignment {
  std::int64_t end_ms = 0;
  int moves = 0;
  std::uint32_t cell = 0;                ///< here, where it costs no padding: 200,000 a week
  std::array<double, 6> final_errors{};  ///< e1..e4 px, e5 rad, e6 mm, as logged
  std::optional<double> coarse_mm;       ///< the first (coarse) move's translation
};

/// One look after release (the `placed` event): where the part was seen against its place.
struct Placement {
  std::int64_t end_ms = 0;
  std::string station;                  ///< "target/part"
  std::string outcome;                  ///< ok, placed_off or part_lost
  std::optional<double> mm, deg;        ///< measured (absent for part_lost)
  std::optional<double> truth_mm;       ///< simulation only
  std::optional<double> correction_mm;  ///< the learned offset the release was commanded with
  int correction_samples = 0;
  std::uint32_t cell = 0;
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
  std::uint32_t cell = 0;
};

struct Problems {
  int bad_lines = 0;       ///< not JSON, truncated, or without kind
  int unknown_schema = 0;  ///< another parapick.events version, or not ours
  int missing_snapshot_files = 0;
  int unreadable_files = 0;
  int long_lines = 0;                 ///< over 1 MiB: damage, skipped without being parsed
  std::vector<std::string> examples;  ///< the first few, "file:line: why"
  bool any() const {
    return bad_lines || unknown_schema || missing_snapshot_files || unreadable_files || long_lines;
  }
};

/// The learned first-move correction a station was last aligned with (strategy fast).
struct LearnedSeen {
  double mm = 0, deg = 0;  ///< size of the correction
  int samples = 0;
  std::int64_t time_ms = 0;
  /// Of the alignments there that had a correction, how many, and how many took one move: whether
  /// the correction does what it is for.
  int applied = 0, one_move = 0;
};

/// A cell the log speaks of (the records' `cell`), seen within the filter.
struct CellSeen {
  std::string name;
  std::int64_t first_ms = 0, last_ms = 0;  ///< its first and last event's time; 0: none had one
  int jobs = 0;
};

struct Review {
  std::vector<std::string> files;
  std::vector<CellSeen> cells;  ///< every cell with an event or a snapshot, as first read
  std::map<std::string, LearnedSeen> learned;  ///< by "phase/station", the latest seen
  std::int64_t first_ms = 0, last_ms = 0;
  long lines = 0;
  int jobs = 0;
  std::vector<Operation> operations;
  std::vector<Alignment> alignments;
  std::vector<Placement> placements;
  std::vector<Trace> traces;  ///< the alignments that took the most moves, then the latest
  std::vector<Snapshot> snapshots;
  Problems problems;
};

/// The event logs of a log directory (its events-*.jsonl files), in name order (= time order);
/// none when it holds none or cannot be listed.
std::vector<std::string> log_files(const std::string& dir);

/// Reads event logs: files, or directories (their events-*.jsonl files, and snapshots/). With a
/// filter, only the events inside it; an event whose time cannot be read is then left out (a
/// failure snapshot's is kept).
Review read_logs(const std::vector<std::string>& paths, const Filter& filter,
                 std::size_t traces_kept = 6);

}  // namespace parapick::review
