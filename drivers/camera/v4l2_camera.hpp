// The flange webcam through OpenCV's V4L2 back-end, behind the Camera port.
//
// Opening: the device path is checked first (missing, not a character device), then the format,
// size and rate are set and every setting of the `capture:` section is read back; one the device
// ignores is a warning naming it (warnings()). A size other than the configured one is an error:
// the camera model would not fit the frames.
// Capture: a FrameGrabber (frame_grabber.hpp) keeps only the newest frame; a frame counts as
// exposed at delivery - capture.latency, so frame_after(t) never returns a frame exposed before t
// (the robot was still moving then). A lost camera is reopened with a capped backoff; meanwhile
// frame_after throws CameraError when its deadline passes, naming the device and the attempt.
// Thread-safety: frame_after() from one thread at a time; the grabber is internal.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/camera/frame_grabber.hpp"
#include "lib/config/capture_config.hpp"
#include "lib/ports/camera.hpp"

namespace parapick::drivers {

class V4l2Camera final : public ports::Camera {
 public:
  /// Opens the device and starts grabbing. Throws ports::CameraError naming the device and what is
  /// wrong (no such device, not a video device, cannot be opened, wrong size).
  explicit V4l2Camera(config::CaptureConfig config);
  ~V4l2Camera() override;

  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;
  std::optional<std::chrono::steady_clock::duration> newest_frame_age() const override {
    return grabber_->newest_frame_age();
  }

  /// Settings the device did not take, one sentence each ("exposure: set 156, reads 250").
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Checks a device path without opening it: empty when usable, else the reason. Pure.
  static std::string check_device_path(const std::string& path);

 private:
  struct Device;

  config::CaptureConfig config_;
  std::unique_ptr<Device> device_;
  std::vector<std::string> warnings_;
  std::unique_ptr<FrameGrabber> grabber_;  // last: stopped first
};

}  // namespace parapick::drivers
