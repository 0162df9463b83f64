// The newest-frame grabber behind the webcam driver, separate from V4L2 so that its guarantees are
// tested without a device: a thread reads frames continuously and keeps only the newest, stamped
// "exposed at delivery - latency"; frame_after(t) waits for one exposed at or after t; a failed
// read marks the source lost and the thread reopens it with a capped backoff, while frame_after
// reports the loss when its deadline passes. Never a hang: every wait is bounded.
// Thread-safety: frame_after() from one thread at a time; the grabber thread is internal.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "lib/ports/camera.hpp"

namespace parapick::drivers {

struct GrabberOptions {
  std::string name;                        ///< the source, for messages
  std::chrono::milliseconds latency{100};  ///< delivery - exposure start, at most
  std::chrono::milliseconds backoff_initial{200}, backoff_max{5000};
  int rotate_deg = 0;  ///< clockwise, applied to every frame
};

class FrameGrabber {
 public:
  /// `read` blocks until the next frame (false: the source failed); `reopen` reopens the source
  /// after a failure (throws ports::CameraError when it cannot). Both run on the grabber thread.
  FrameGrabber(GrabberOptions options, std::function<bool(cv::Mat&)> read,
               std::function<void()> reopen);
  ~FrameGrabber();
  FrameGrabber(const FrameGrabber&) = delete;
  FrameGrabber& operator=(const FrameGrabber&) = delete;

  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline);
  int reopen_attempts() const;
  bool lost() const;
  /// Time since the source last delivered a frame (since construction before the first). Any
  /// thread.
  std::chrono::steady_clock::duration newest_frame_age() const;

 private:
  void loop();

  GrabberOptions options_;
  std::function<bool(cv::Mat&)> read_;
  std::function<void()> reopen_;
  mutable std::mutex mutex_;
  std::condition_variable fresh_;
  ports::Frame newest_;
  bool have_frame_ = false;
  std::chrono::steady_clock::time_point last_delivery_ = std::chrono::steady_clock::now();
  bool lost_ = false;
  int reopen_attempts_ = 0;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace parapick::drivers
