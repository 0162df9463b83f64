// The `capture:` section of the cell file: where frames come from and how the webcam is locked.
// A cheap webcam changes its exposure, white balance and focus by itself unless told not to;
// every value set here is read back from the device, and one it ignores is reported by name.
// Pure data; read by lib/config (cell_file.cpp), used by drivers/camera.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace parapick::config {

struct CaptureConfig {
  /// A V4L2 device (/dev/video0, /dev/v4l/by-id/...), images:DIR or video:FILE.
  std::string source = "/dev/video0";
  int width_px = 1280, height_px = 720;  ///< what the device delivers, before rotate_deg
  int rotate_deg = 90;  ///< 0, 90, 180, 270 clockwise: to the camera model's orientation
  double fps = 30;
  std::string pixel_format = "MJPG";  ///< MJPG or YUYV
  std::optional<double>
      exposure;  ///< V4L2 exposure_time_absolute (100 us); set = auto exposure off
  std::optional<double> gain;
  std::optional<double> white_balance_k;  ///< set = auto white balance off
  std::optional<double> focus;            ///< focus_absolute; set = autofocus off
  /// How long after a frame's exposure starts it can be delivered, at most: a frame delivered at t
  /// counts as exposed at t - latency, so "exposed after" errs on the safe side.
  std::chrono::milliseconds latency{100};
  std::chrono::milliseconds backoff_initial{200}, backoff_max{5000};  ///< reopening a lost camera
};

}  // namespace parapick::config
