#include "drivers/camera/v4l2_camera.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "lib/common/log.hpp"

namespace {
const parapick::log::Part v4l2_log("camera");  // lib/common/log.hpp
}  // namespace

namespace parapick::drivers {

struct V4l2Camera::Device {
  cv::VideoCapture cap;
};

namespace {

std::string fourcc_text(double v) {
  const int c = static_cast<int>(v);
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((c >> (8 * i)) & 0xFF);
  return s;
}

/// Opens and configures; warnings for settings that did not take.
void open_device(cv::VideoCapture& cap, const config::CaptureConfig& c,
                 std::vector<std::string>& warnings) {
  const std::string why = V4l2Camera::check_device_path(c.source);
  if (!why.empty()) throw ports::CameraError(why);
  if (!cap.open(c.source, cv::CAP_V4L2))
    throw ports::CameraError(fmt::format(
        "{}: cannot be opened as a V4L2 capture device (busy, or not a camera?)", c.source));
  const auto& f = c.pixel_format;
  cap.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]));
  cap.set(cv::CAP_PROP_FRAME_WIDTH, c.width_px);
  cap.set(cv::CAP_PROP_FRAME_HEIGHT, c.height_px);
  cap.set(cv::CAP_PROP_FPS, c.fps);
  cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
  const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)),
            h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (w != c.width_px || h != c.height_px) {
    cap.release();
    throw ports::CameraError(fmt::format(
        "{}: delivers {}x{} px, capture.size_px asks for {}x{}: pick a size the device lists "
        "(v4l2-ctl --list-formats-ext)",
        c.source, w, h, c.width_px, c.height_px));
  }
  const std::string got = fourcc_text(cap.get(cv::CAP_PROP_FOURCC));
  if (got != f)
    warnings.push_back(fmt::format("pixel_format: set {}, the device reports {}", f, got));
  auto locked = [&](const char* name, int prop, double value,
                    std::optional<std::pair<int, double>> manual) {
    if (manual) cap.set(manual->first, manual->second);  // the automatic mode off first
    cap.set(prop, value);
    const double back = cap.get(prop);
    if (std::abs(back - value) > 1e-6 * std::max(1.0, std::abs(value)))
      warnings.push_back(
          fmt::format("{}: set {}, the device reports {} (not supported, or out of its range)",
                      name, value, back));
  };
  // V4L2 through OpenCV: auto exposure 1 = manual, 3 = aperture priority.
  if (c.exposure)
    locked("exposure", cv::CAP_PROP_EXPOSURE, *c.exposure,
           std::pair{int(cv::CAP_PROP_AUTO_EXPOSURE), 1.0});
  if (c.gain) locked("gain", cv::CAP_PROP_GAIN, *c.gain, std::nullopt);
  if (c.white_balance_k)
    locked("white_balance_k", cv::CAP_PROP_WB_TEMPERATURE, *c.white_balance_k,
           std::pair{int(cv::CAP_PROP_AUTO_WB), 0.0});
  if (c.focus)
    locked("focus", cv::CAP_PROP_FOCUS, *c.focus, std::pair{int(cv::CAP_PROP_AUTOFOCUS), 0.0});
  const double fps = cap.get(cv::CAP_PROP_FPS);
  if (std::abs(fps - c.fps) > 0.5)
    warnings.push_back(fmt::format("fps: set {}, the device reports {}", c.fps, fps));
}

}  // namespace

std::string V4l2Camera::check_device_path(const std::string& path) {
  std::error_code ec;
  const auto target = std::filesystem::canonical(path, ec);  // /dev/v4l/by-id/... are symlinks
  if (ec)
    return fmt::format("{}: no such device (is the camera plugged in? see ls /dev/v4l/by-id/)",
                       path);
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return fmt::format("{}: {}", path, std::strerror(errno));
  if (!S_ISCHR(st.st_mode))
    return fmt::format("{}: not a video device ({} is not a character device such as /dev/video0)",
                       path, target.string());
  return "";
}

V4l2Camera::V4l2Camera(config::CaptureConfig config)
    : config_(std::move(config)), device_(std::make_unique<Device>()) {
  open_device(device_->cap, config_, warnings_);
  for (const auto& w : warnings_) v4l2_log->warn("{}: {}", config_.source, w);
  GrabberOptions g{config_.source, config_.latency, config_.backoff_initial, config_.backoff_max,
                   config_.rotate_deg};
  grabber_ = std::make_unique<FrameGrabber>(
      g,
      [this](cv::Mat& frame) {
        if (device_->cap.read(frame)) return true;
        device_->cap.release();
        return false;
      },
      [this] {
        std::vector<std::string> ignored;
        open_device(device_->cap, config_, ignored);
      });
}

V4l2Camera::~V4l2Camera() {
  grabber_.reset();
}

ports::Frame V4l2Camera::frame_after(std::chrono::steady_clock::time_point after,
                                     std::chrono::milliseconds deadline) {
  return grabber_->frame_after(after, deadline);
}

}  // namespace parapick::drivers
