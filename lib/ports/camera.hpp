// The Camera port: frames from the camera on the flange.
//
// frame_after(t) returns a frame whose exposure began at or after `t` (steady clock), so a frame
// taken while the robot was still moving is never used: the caller passes the time the motion
// ended plus the settle time. Throws CameraError when no such frame arrives within the deadline.
// Thread-safety: one caller at a time.
#pragma once

#include <chrono>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>

namespace parapick::ports {

class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Frame {
  cv::Mat bgr;  ///< CV_8UC3
  std::chrono::steady_clock::time_point exposed_at;
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual Frame frame_after(std::chrono::steady_clock::time_point after,
                            std::chrono::milliseconds deadline) = 0;

  /// For a health check: how long ago a streaming camera last delivered a frame (since it was
  /// opened, if it never has). nullopt for sources that make frames on request (the simulation,
  /// recorded images): nothing there can go stale. Callable from any thread.
  virtual std::optional<std::chrono::steady_clock::duration> newest_frame_age() const {
    return std::nullopt;
  }
};

}  // namespace parapick::ports
