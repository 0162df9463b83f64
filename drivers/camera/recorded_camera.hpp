// Recorded frame sources behind the Camera port, selectable wherever a camera is:
//   images:DIR   the images of DIR in name order, or in the order of DIR/samples.yaml (the
//                samples file of lib/config/samples_file.hpp), which also gives each frame's pose;
//   video:FILE   the frames of a video file, in order.
// Each frame_after() returns the next frame, stamped "now"; when they are used up it throws
// CameraError. open_camera() picks the source from a capture.source string.
// Thread-safety: one caller at a time.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/config/capture_config.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/ports/camera.hpp"

namespace cv {
class VideoCapture;
}

namespace parapick::drivers {

class ImageFolderCamera final : public ports::Camera {
 public:
  /// Throws CameraError for a missing directory or one without images.
  explicit ImageFolderCamera(const std::string& dir);
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;
  std::size_t size() const { return files_.size(); }
  const std::vector<std::string>& files() const { return files_; }
  /// The robot pose of the frame last returned, when DIR/samples.yaml gives it.
  std::optional<geometry::Pose> last_pose() const { return last_pose_; }

 private:
  std::string dir_;
  std::vector<std::string> files_;
  std::vector<std::optional<geometry::Pose>> poses_;
  std::size_t next_ = 0;
  std::optional<geometry::Pose> last_pose_;
};

class VideoFileCamera final : public ports::Camera {
 public:
  /// Throws CameraError when the file cannot be opened as a video.
  explicit VideoFileCamera(const std::string& path);
  ~VideoFileCamera() override;
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;
  int frames_read() const { return read_; }

 private:
  std::string path_;
  std::unique_ptr<cv::VideoCapture> cap_;
  int read_ = 0;
};

/// images:DIR, video:FILE, or a V4L2 device path (the capture section's other settings apply).
/// Throws CameraError.
std::unique_ptr<ports::Camera> open_camera(const config::CaptureConfig& capture);

}  // namespace parapick::drivers
