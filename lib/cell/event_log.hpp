// The event log on disk: JSON-lines files (schema in events.hpp) under the logs directory, one per
// day or one per shift, switched when the day or shift turns over even in a process that runs
// for weeks, and capped in total size by deleting the oldest files (never the one being written).
//
//   DIR/events-2026-12-12.jsonl        per: day
//   DIR/events-2026-12-12-0600.jsonl   per: shift, the shift that started at 06:00 local time
//
// Thread-safety: emit() may be called from any thread. A failing disk is reported once on stderr
// and the job goes on (events are lost, not the run).
#pragma once

#include <cstdint>
#include <ctime>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "lib/cell/events.hpp"

namespace parapick::cell {

struct SnapshotPolicy {
  int max_files = 200;                       ///< failure snapshots kept (the oldest go first)
  std::uint64_t max_total_bytes = 200ull << 20;
  int last_events = 50;                      ///< events saved with each snapshot
};

struct LogPolicy {
  std::string dir;                           ///< empty: no event log unless a command names one
  bool per_shift = false;                    ///< one file per shift instead of per day
  std::vector<int> shift_starts_min{360, 840, 1320};  ///< local time of day, minutes, ascending
  std::uint64_t max_total_bytes = 1000ull << 20;      ///< all events-*.jsonl files together
  SnapshotPolicy snapshots;
};

/// The file name for local time `tm` under `policy` ("events-2026-12-12.jsonl"). Pure. A time
/// before the day's first shift belongs to the previous day's last shift.
std::string event_log_name(const LogPolicy& policy, const std::tm& local);

/// Deletes the oldest files of `dir` whose names start with `prefix` until their total size is
/// at most `max_bytes` (and, when max_files > 0, at most that many remain), never `keep`. Names
/// sort by time, so the oldest is the first. Returns the number deleted.
int enforce_cap(const std::string& dir, const std::string& prefix, std::uint64_t max_bytes, int max_files = 0,
                const std::string& keep = "");

class RotatingEventLog final : public EventSink {
 public:
  /// Creates the directory if needed; throws std::runtime_error naming it when it cannot.
  explicit RotatingEventLog(LogPolicy policy);
  void emit(const Event& e) noexcept override;
  /// The file being written now.
  std::string path() const;

 private:
  void open_for(const std::string& name);

  LogPolicy policy_;
  mutable std::mutex mutex_;
  std::string name_;
  std::ofstream out_;
  int writes_since_cap_ = 0;
  bool reported_failure_ = false;
};

}  // namespace parapick::cell
