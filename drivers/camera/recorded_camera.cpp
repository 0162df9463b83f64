#include "drivers/camera/recorded_camera.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "drivers/camera/image_file.hpp"
#include "drivers/camera/v4l2_camera.hpp"
#include "lib/config/config_error.hpp"
#include "lib/config/samples_file.hpp"

namespace parapick::drivers {

namespace fs = std::filesystem;

ImageFolderCamera::ImageFolderCamera(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ports::CameraError(fmt::format("images:{}: no such directory", dir));
  const fs::path index = fs::path(dir) / "samples.yaml";
  if (fs::exists(index)) {
    try {
      for (const auto& s : config::load_samples_file(index.string())) {
        files_.push_back(s.image);
        poses_.emplace_back(s.base_T_tool);
      }
    } catch (const config::ConfigError& e) {
      throw ports::CameraError(std::string("images:") + e.what());
    }
  } else {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (entry.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" ||
                                      ext == ".bmp" || ext == ".tif" || ext == ".tiff"))
        files_.push_back(entry.path().string());
    }
    std::sort(files_.begin(), files_.end());
    poses_.resize(files_.size());
  }
  if (files_.empty())
    throw ports::CameraError(fmt::format("images:{}: no images (png, jpg, bmp, tif) in it", dir));
}

ports::Frame ImageFolderCamera::frame_after(std::chrono::steady_clock::time_point,
                                            std::chrono::milliseconds) {
  if (next_ >= files_.size())
    throw ports::CameraError(
        fmt::format("images:{}: no more frames ({} used)", dir_, files_.size()));
  try {
    ports::Frame f{read_frame(files_[next_]), std::chrono::steady_clock::now()};
    last_pose_ = poses_[next_];
    ++next_;
    return f;
  } catch (const ImageFileError& e) {
    throw ports::CameraError(e.what());
  }
}

VideoFileCamera::VideoFileCamera(const std::string& path)
    : path_(path), cap_(std::make_unique<cv::VideoCapture>()) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ports::CameraError(fmt::format("video:{}: no such file", path));
  if (!cap_->open(path))
    throw ports::CameraError(
        fmt::format("video:{}: cannot be read as a video (format or codec?)", path));
}

VideoFileCamera::~VideoFileCamera() = default;

ports::Frame VideoFileCamera::frame_after(std::chrono::steady_clock::time_point,
                                          std::chrono::milliseconds) {
  cv::Mat frame;
  if (!cap_->read(frame) || frame.empty())
    throw ports::CameraError(fmt::format("video:{}: no more frames ({} read)", path_, read_));
  ++read_;
  return {frame, std::chrono::steady_clock::now()};
}

std::unique_ptr<ports::Camera> open_camera(const config::CaptureConfig& capture) {
  const std::string& s = capture.source;
  if (s.rfind("images:", 0) == 0) return std::make_unique<ImageFolderCamera>(s.substr(7));
  if (s.rfind("video:", 0) == 0) return std::make_unique<VideoFileCamera>(s.substr(6));
  return std::make_unique<V4l2Camera>(capture);
}

}  // namespace parapick::drivers
