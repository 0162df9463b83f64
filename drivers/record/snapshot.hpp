// Failure snapshots: when an operation fails, what the camera last saw, with the last detection
// drawn on it, and the events that led there, so that the person reviewing the shift sees the
// failure rather than reads about it.
//
//   LOGDIR/snapshots/snap-20261212T130405.123Z-c0-o1-marker_not_found.jpg   (half size, JPEG)
//   LOGDIR/snapshots/snap-20261212T130405.123Z-c0-o1-marker_not_found.jsonl (the last N events)
//
// Disk use is bounded by the policy (files and bytes; the oldest go first). The JSON-lines file is
// written last, through a temporary name: a snapshot whose .jsonl exists is complete.
// Thread-safety: SnapshotCamera as the Camera port (one caller); SnapshotSink::emit from any
// thread.
#pragma once

#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "lib/cell/event_log.hpp"
#include "lib/cell/events.hpp"
#include "lib/ports/camera.hpp"

namespace parapick::record {

/// The newest frame the sequencer was given, shared (not copied) between the camera tap and the
/// sink; it outlives the cameras of a daemon's successive cycles.
class LastFrame {
 public:
  void set(const cv::Mat& m) {
    std::lock_guard lock(mutex_);
    frame_ = m;
  }
  cv::Mat get() const {
    std::lock_guard lock(mutex_);
    return frame_;
  }

 private:
  mutable std::mutex mutex_;
  cv::Mat frame_;
};

/// Passes frames through and keeps the newest in a LastFrame.
class SnapshotCamera final : public ports::Camera {
 public:
  SnapshotCamera(ports::Camera& inner, std::shared_ptr<LastFrame> last)
      : inner_(inner), last_(std::move(last)) {}
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;
  std::optional<std::chrono::steady_clock::duration> newest_frame_age() const override {
    return inner_.newest_frame_age();
  }

 private:
  ports::Camera& inner_;
  std::shared_ptr<LastFrame> last_;
};

class SnapshotSink final : public cell::EventSink {
 public:
  /// `dir` is the snapshots directory (created when the first snapshot is written).
  SnapshotSink(std::string dir, config::SnapshotPolicy policy,
               std::shared_ptr<const LastFrame> frames);
  void emit(const cell::Event& e) noexcept override;
  int written() const;

 private:
  void write(const cell::Event& end);

  std::string dir_;
  config::SnapshotPolicy policy_;
  std::shared_ptr<const LastFrame> frames_;
  mutable std::mutex mutex_;
  // The last events, kept as events: they are serialised only when a snapshot is written, not a
  // second time for every event (the event log already does that once).
  std::deque<cell::Event> recent_;
  std::optional<vision::Corners> last_corners_;
  int written_ = 0;
};

}  // namespace parapick::record
