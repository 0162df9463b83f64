#include "drivers/camera/v4l2_camera.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace parapick::drivers {

using Clock = std::chrono::steady_clock;

struct V4l2Camera::Device {
  cv::VideoCapture cap;
};

namespace {

void turn(const cv::Mat& in, cv::Mat& out, int rotate_deg) {
  switch (rotate_deg) {
    case 90: cv::rotate(in, out, cv::ROTATE_90_CLOCKWISE); break;
    case 180: cv::rotate(in, out, cv::ROTATE_180); break;
    case 270: cv::rotate(in, out, cv::ROTATE_90_COUNTERCLOCKWISE); break;
    default: out = in.clone();
  }
}

std::string fourcc_text(double v) {
  const int c = static_cast<int>(v);
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((c >> (8 * i)) & 0xFF);
  return s;
}

/// Opens and configures; warnings for settings that did not take.
void open_device(cv::VideoCapture& cap, const cell::CaptureConfig& c, std::vector<std::string>& warnings) {
  const std::string why = V4l2Camera::check_device_path(c.source);
  if (!why.empty()) throw ports::CameraError(why);
  if (!cap.open(c.source, cv::CAP_V4L2))
    throw ports::CameraError(fmt::format("{}: cannot be opened as a V4L2 capture device (busy, or not a camera?)", c.source));
  const auto& f = c.pixel_format;
  cap.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]));
  cap.set(cv::CAP_PROP_FRAME_WIDTH, c.width_px);
  cap.set(cv::CAP_PROP_FRAME_HEIGHT, c.height_px);
  cap.set(cv::CAP_PROP_FPS, c.fps);
  cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
  const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (w != c.width_px || h != c.height_px) {
    cap.release();
    throw ports::CameraError(fmt::format("{}: delivers {}x{} px, capture.size_px asks for {}x{}: pick a size the device lists "
                                         "(v4l2-ctl --list-formats-ext)",
                                         c.source, w, h, c.width_px, c.height_px));
  }
  const std::string got = fourcc_text(cap.get(cv::CAP_PROP_FOURCC));
  if (got != f) warnings.push_back(fmt::format("pixel_format: set {}, the device reports {}", f, got));
  auto locked = [&](const char* name, int prop, double value, std::optional<std::pair<int, double>> manual) {
    if (manual) cap.set(manual->first, manual->second);  // the automatic mode off first
    cap.set(prop, value);
    const double back = cap.get(prop);
    if (std::abs(back - value) > 1e-6 * std::max(1.0, std::abs(value)))
      warnings.push_back(fmt::format("{}: set {}, the device reports {} (not supported, or out of its range)", name, value, back));
  };
  // V4L2 through OpenCV: auto exposure 1 = manual, 3 = aperture priority.
  if (c.exposure) locked("exposure", cv::CAP_PROP_EXPOSURE, *c.exposure, std::pair{int(cv::CAP_PROP_AUTO_EXPOSURE), 1.0});
  if (c.gain) locked("gain", cv::CAP_PROP_GAIN, *c.gain, std::nullopt);
  if (c.white_balance_k) locked("white_balance_k", cv::CAP_PROP_WB_TEMPERATURE, *c.white_balance_k, std::pair{int(cv::CAP_PROP_AUTO_WB), 0.0});
  if (c.focus) locked("focus", cv::CAP_PROP_FOCUS, *c.focus, std::pair{int(cv::CAP_PROP_AUTOFOCUS), 0.0});
  const double fps = cap.get(cv::CAP_PROP_FPS);
  if (std::abs(fps - c.fps) > 0.5) warnings.push_back(fmt::format("fps: set {}, the device reports {}", c.fps, fps));
}

}  // namespace

std::string V4l2Camera::check_device_path(const std::string& path) {
  std::error_code ec;
  const auto target = std::filesystem::canonical(path, ec);  // /dev/v4l/by-id/... are symlinks
  if (ec) return fmt::format("{}: no such device (is the camera plugged in? see ls /dev/v4l/by-id/)", path);
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return fmt::format("{}: {}", path, std::strerror(errno));
  if (!S_ISCHR(st.st_mode))
    return fmt::format("{}: not a video device ({} is not a character device such as /dev/video0)", path, target.string());
  return "";
}

V4l2Camera::V4l2Camera(cell::CaptureConfig config) : config_(std::move(config)), device_(std::make_unique<Device>()) {
  open_device(device_->cap, config_, warnings_);
  for (const auto& w : warnings_) spdlog::warn("camera {}: {}", config_.source, w);
  grabber_ = std::thread([this] { grab_loop(); });
}

V4l2Camera::~V4l2Camera() {
  quit_ = true;
  fresh_.notify_all();
  if (grabber_.joinable()) grabber_.join();
}

void V4l2Camera::grab_loop() {
  auto backoff = config_.backoff_initial;
  cv::Mat raw;
  while (!quit_) {
    if (!device_->cap.isOpened()) {
      {
        std::unique_lock lock(mutex_);
        fresh_.wait_for(lock, backoff, [this] { return quit_.load(); });
      }
      if (quit_) break;
      try {
        std::vector<std::string> ignored;
        open_device(device_->cap, config_, ignored);
        std::lock_guard lock(mutex_);
        lost_ = false;
        backoff = config_.backoff_initial;
        spdlog::info("camera {}: reopened", config_.source);
      } catch (const ports::CameraError& e) {
        std::lock_guard lock(mutex_);
        ++reopen_attempts_;
        backoff = std::min(backoff * 2, config_.backoff_max);
        spdlog::warn("camera {}: reopening (attempt {}): {}", config_.source, reopen_attempts_, e.what());
      }
      continue;
    }
    if (!device_->cap.read(raw) || raw.empty()) {
      device_->cap.release();
      std::lock_guard lock(mutex_);
      lost_ = true;
      have_frame_ = false;
      spdlog::error("camera {}: lost (read failed); reopening", config_.source);
      continue;
    }
    const auto delivered = Clock::now();
    ports::Frame f;
    turn(raw, f.bgr, config_.rotate_deg);
    f.exposed_at = delivered - config_.latency;
    {
      std::lock_guard lock(mutex_);
      newest_ = std::move(f);
      have_frame_ = true;
    }
    fresh_.notify_all();
  }
}

ports::Frame V4l2Camera::frame_after(Clock::time_point after, std::chrono::milliseconds deadline) {
  std::unique_lock lock(mutex_);
  const bool ok = fresh_.wait_until(lock, Clock::now() + deadline, [&] { return have_frame_ && newest_.exposed_at >= after; });
  if (!ok) {
    if (lost_)
      throw ports::CameraError(fmt::format("camera {} lost: reopening (attempt {}); no frame within {} ms", config_.source,
                                           reopen_attempts_, deadline.count()));
    throw ports::CameraError(fmt::format("camera {}: no frame exposed after the request within {} ms", config_.source, deadline.count()));
  }
  ports::Frame f{newest_.bgr.clone(), newest_.exposed_at};
  return f;
}

}  // namespace parapick::drivers
