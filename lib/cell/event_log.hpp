// The event log on disk: JSON-lines files (schema in events.hpp) under the logs directory, one per
// day or one per shift, switched when the day or shift turns over even in a process that runs
// for weeks, and capped in total size by deleting the oldest files (never the one being written).
//
//   DIR/events-2026-12-12.jsonl        per: day
//   DIR/events-2026-12-12-0600.jsonl   per: shift, the shift that started at 06:00 local time
//
// The cap holds for the file being written too: the bytes of every file are counted before each
// line, older files go first, and when the current file alone would exceed the cap, lines are
// dropped (counted, reported once) until the next day or shift opens a new one.
//
// Thread-safety: emit() may be called from any thread. A failing disk is reported once on stderr
// and the job goes on (events are lost, not the run); the file is opened again at most once a
// second until writing works, and the recovery is reported with the number of events lost.
//
// What to keep and where (the cell file's `logging:` section): lib/config/log_policy.hpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <mutex>
#include <string>
#include <vector>

#include "lib/cell/events.hpp"
#include "lib/config/log_policy.hpp"

namespace parapick::cell {

/// The file name for local time `tm` under `policy` ("events-2026-12-12.jsonl"). Pure. A time
/// before the day's first shift belongs to the previous day's last shift.
std::string event_log_name(const config::LogPolicy& policy, const std::tm& local);

/// Deletes the oldest files of `dir` whose names start with `prefix` until their total size is
/// at most `max_bytes` (and, when max_files > 0, at most that many remain), never `keep`. Names
/// sort by time, so the oldest is the first. Returns the number deleted.
int enforce_cap(const std::string& dir, const std::string& prefix, std::uint64_t max_bytes,
                int max_files = 0, const std::string& keep = "");

class RotatingEventLog final : public EventSink {
 public:
  /// Creates the directory if needed; throws std::runtime_error naming it when it cannot.
  explicit RotatingEventLog(config::LogPolicy policy);
  ~RotatingEventLog() override;
  RotatingEventLog(const RotatingEventLog&) = delete;
  RotatingEventLog& operator=(const RotatingEventLog&) = delete;
  void emit(const Event& e) noexcept override;
  /// The file being written now.
  std::string path() const;
  /// Events lost since the log was created: failed writes and lines over the cap.
  std::uint64_t lost() const;

 private:
  void open_for(const std::string& name);
  void note_loss(const char* why);
  // Under mutex_: deletes old files until `more` bytes fit; false when the current file alone
  // leaves no room.
  bool make_room(std::uint64_t more);

  config::LogPolicy policy_;
  mutable std::mutex mutex_;
  std::string name_;
  int open_errno_ = 0;  ///< why the last open failed
  int fd_ =
      -1;  ///< O_APPEND, one write per line: nothing buffered that a failure could leave half-sent
  std::uint64_t current_bytes_ = 0;  ///< the current file's size, as written
  std::uint64_t other_bytes_ = 0;    ///< the other events-* files, at the last listing
  std::uint64_t lost_ = 0;
  std::uint64_t lost_in_episode_ = 0;
  bool failing_ = false;
  std::chrono::steady_clock::time_point retry_at_{};
};

}  // namespace parapick::cell
