// The daemon's journal of a running job: follows the sequencer's events to keep state.json and the
// counters of `status` (lib/config/state_file.hpp), and is the sequencer's Checkpoint: the steps a
// resume depends on (operation_start, gripping) are on disk before they are commanded, or the
// commit throws and the sequencer commands nothing more.
// Thread-safety: emit() and commit() from the sequencer's thread; status() and snapshot() from any.
#pragma once

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

#include "lib/cell/events.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/common/json.hpp"
#include "lib/config/state_file.hpp"

namespace parapick::app {

class RunProgress final : public cell::EventSink, public cell::Checkpoint {
 public:
  using Clock = std::chrono::steady_clock;
  /// `fail_at`: a rehearsal (dry runs): the first commit of this event kind fails.
  RunProgress(std::string path, config::RunState base,
              std::optional<cell::EventKind> fail_at = std::nullopt);

  void emit(const cell::Event& e) noexcept override;
  void commit(const cell::Event& e) override;

  /// The counters and position, for `status`.
  common::Json status() const;
  /// Where the job is, as the last event left it (the sequencer's view, not the file's).
  config::RunState snapshot() const;
  /// The operator asked for an ending ("stop", "abort", "pause"; "" after resume): written at once
  /// and carried by every later write (RunState::ending). Best effort: a failure is logged.
  void set_ending(const std::string& ending);
  /// A reload at a cycle boundary: the cycles to come run this job.
  void job_changed(std::string job, std::uint64_t digest);
  Clock::duration since_last_event() const;

 private:
  std::string path_;
  std::mutex write_mutex_;  // keeps the writes in event order
  mutable std::mutex mutex_;
  config::RunState state_;
  std::optional<cell::EventKind> fail_at_;
  int succeeded_ = 0, failed_ = 0, picks_ = 0;
  std::string last_outcome_;
  Clock::time_point last_event_ = Clock::now();
};

}  // namespace parapick::app
