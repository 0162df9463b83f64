#include "drivers/camera/frame_grabber.hpp"

#include <fmt/format.h>

#include <opencv2/core.hpp>

#include "lib/common/log.hpp"

namespace {
const parapick::log::Part grabber_log("camera");  // lib/common/log.hpp
}  // namespace

namespace parapick::drivers {

using Clock = std::chrono::steady_clock;

FrameGrabber::FrameGrabber(GrabberOptions options, std::function<bool(cv::Mat&)> read,
                           std::function<void()> reopen)
    : options_(std::move(options)), read_(std::move(read)), reopen_(std::move(reopen)) {
  thread_ = std::thread([this] { loop(); });
}

FrameGrabber::~FrameGrabber() {
  quit_ = true;
  fresh_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int FrameGrabber::reopen_attempts() const {
  std::lock_guard lock(mutex_);
  return reopen_attempts_;
}

bool FrameGrabber::lost() const {
  std::lock_guard lock(mutex_);
  return lost_;
}

Clock::duration FrameGrabber::newest_frame_age() const {
  std::lock_guard lock(mutex_);
  return Clock::now() - last_delivery_;
}

void FrameGrabber::loop() {
  auto backoff = options_.backoff_initial;
  // A camera that stays unplugged is one warning, then one line every 30 s, not one per attempt.
  log::RepeatLimiter reopen_failures(std::chrono::seconds(30));
  cv::Mat raw;
  while (!quit_) {
    bool is_lost;
    {
      std::lock_guard lock(mutex_);
      is_lost = lost_;
    }
    if (is_lost) {
      {
        std::unique_lock lock(mutex_);
        fresh_.wait_for(lock, backoff, [this] { return quit_.load(); });
      }
      if (quit_) break;
      try {
        reopen_();
        std::lock_guard lock(mutex_);
        lost_ = false;
        backoff = options_.backoff_initial;
        grabber_log->info(
            "{}: reopened{}", options_.name,
            reopen_failures.suppressed() > 0
                ? fmt::format(" after {} more failed attempts", reopen_failures.suppressed())
                : "");
        reopen_failures.clear();
      } catch (const ports::CameraError& e) {
        std::lock_guard lock(mutex_);
        ++reopen_attempts_;
        backoff = std::min(backoff * 2, options_.backoff_max);
        const auto line =
            reopen_failures.note("reopening",
                                 fmt::format("{}: reopening (attempt {}): {}", options_.name,
                                             reopen_attempts_, e.what()),
                                 Clock::now());
        if (line) grabber_log->warn("{}", *line);
      }
      continue;
    }
    if (!read_(raw) || raw.empty()) {
      std::lock_guard lock(mutex_);
      lost_ = true;
      have_frame_ = false;
      grabber_log->error("{}: lost (read failed); reopening", options_.name);
      continue;
    }
    const auto delivered = Clock::now();
    ports::Frame f;
    switch (options_.rotate_deg) {
      case 90:
        cv::rotate(raw, f.bgr, cv::ROTATE_90_CLOCKWISE);
        break;
      case 180:
        cv::rotate(raw, f.bgr, cv::ROTATE_180);
        break;
      case 270:
        cv::rotate(raw, f.bgr, cv::ROTATE_90_COUNTERCLOCKWISE);
        break;
      default:
        f.bgr = raw.clone();
    }
    f.exposed_at = delivered - options_.latency;
    {
      std::lock_guard lock(mutex_);
      newest_ = std::move(f);
      have_frame_ = true;
      last_delivery_ = delivered;
    }
    fresh_.notify_all();
  }
}

ports::Frame FrameGrabber::frame_after(Clock::time_point after,
                                       std::chrono::milliseconds deadline) {
  std::unique_lock lock(mutex_);
  const bool ok = fresh_.wait_until(lock, Clock::now() + deadline,
                                    [&] { return have_frame_ && newest_.exposed_at >= after; });
  if (!ok) {
    if (lost_)
      throw ports::CameraError(
          fmt::format("camera {} lost: reopening (attempt {}); no frame within {} ms",
                      options_.name, reopen_attempts_, deadline.count()));
    throw ports::CameraError(
        fmt::format("camera {}: no frame exposed after the request within {} ms", options_.name,
                    deadline.count()));
  }
  return {newest_.bgr.clone(), newest_.exposed_at};
}

}  // namespace parapick::drivers
