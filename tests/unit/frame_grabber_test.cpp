// The webcam's grabber without a webcam: a scripted frame source at 200 Hz. Only frames exposed
// after the request are returned, the newest one; a failing source is reported within the
// deadline and reopened with backoff; a source that comes back delivers again.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/camera/frame_grabber.hpp"

namespace parapick::drivers {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using ::testing::HasSubstr;

struct Source {
  std::atomic<int> counter{0};
  std::atomic<bool> failing{false};
  std::atomic<int> reopen_calls{0};
  std::atomic<bool> reopen_works{true};
  bool read(cv::Mat& m) {
    std::this_thread::sleep_for(5ms);
    if (failing) return false;
    m = cv::Mat(4, 6, CV_8UC3, cv::Scalar(++counter % 256, 0, 0));
    return true;
  }
  void reopen() {
    ++reopen_calls;
    if (!reopen_works) throw ports::CameraError("device gone");
    failing = false;
  }
};

GrabberOptions options(std::chrono::milliseconds latency = 20ms) {
  GrabberOptions o;
  o.name = "scripted";
  o.latency = latency;
  o.backoff_initial = 10ms;
  o.backoff_max = 40ms;
  return o;
}

TEST(FrameGrabber, OnlyAFrameExposedAfterTheRequestIsReturned) {
  Source s;
  FrameGrabber g(
      options(30ms), [&](cv::Mat& m) { return s.read(m); }, [&] { s.reopen(); });
  for (int i = 0; i < 5; ++i) {
    const auto after = Clock::now();
    const int before = s.counter;
    const auto f = g.frame_after(after, 1s);
    EXPECT_GE(f.exposed_at, after);
    // Delivered at least `latency` after the request: several frames later than the last one seen.
    EXPECT_GE(s.counter - before, 3);
    EXPECT_EQ(f.bgr.cols, 6);
  }
}

TEST(FrameGrabber, RotatesFramesToTheCameraModel) {
  Source s;
  GrabberOptions o = options();
  o.rotate_deg = 90;
  FrameGrabber g(
      o, [&](cv::Mat& m) { return s.read(m); }, [&] { s.reopen(); });
  const auto f = g.frame_after(Clock::now(), 1s);
  EXPECT_EQ(f.bgr.cols, 4);
  EXPECT_EQ(f.bgr.rows, 6);
}

TEST(FrameGrabber, ALostSourceIsReportedWithinTheDeadlineAndReopenedWithBackoff) {
  Source s;
  s.reopen_works = false;
  FrameGrabber g(
      options(), [&](cv::Mat& m) { return s.read(m); }, [&] { s.reopen(); });
  g.frame_after(Clock::now(), 1s);
  s.failing = true;
  std::this_thread::sleep_for(30ms);
  const auto t = Clock::now();
  try {
    g.frame_after(Clock::now(), 150ms);
    FAIL() << "a frame from a failed source";
  } catch (const ports::CameraError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera scripted lost: reopening (attempt"));
  }
  const double waited = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  EXPECT_GE(waited, 149);
  EXPECT_LT(waited, 150 + 300);
  EXPECT_TRUE(g.lost());
  // 10, 20, 40, 40 ms... : a handful of attempts in 200 ms, not a spin.
  EXPECT_GE(s.reopen_calls.load(), 2);
  EXPECT_LE(s.reopen_calls.load(), 12);
  s.reopen_works = true;  // plugged back in
  const auto f = g.frame_after(Clock::now(), 1s);
  EXPECT_FALSE(f.bgr.empty());
  EXPECT_FALSE(g.lost());
}

TEST(FrameGrabber, NoFrameInTimeIsAnErrorNotAHang) {
  Source s;
  FrameGrabber g(
      options(), [&](cv::Mat& m) { return s.read(m); }, [&] { s.reopen(); });
  // A request for frames exposed an hour from now: the deadline ends it.
  try {
    g.frame_after(Clock::now() + std::chrono::hours(1), 50ms);
    FAIL();
  } catch (const ports::CameraError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no frame exposed after the request within 50 ms"));
  }
}

TEST(FrameGrabber, TheNewestFrameAgeGrowsWhileTheSourceIsSilentAndResetsWhenItDelivers) {
  Source s;
  s.reopen_works = false;
  FrameGrabber g(
      options(), [&](cv::Mat& m) { return s.read(m); }, [&] { s.reopen(); });
  g.frame_after(Clock::now(), 1s);
  EXPECT_LT(g.newest_frame_age(), 100ms);  // 200 Hz: a frame every 5 ms
  s.failing = true;
  std::this_thread::sleep_for(120ms);
  EXPECT_GE(g.newest_frame_age(), 100ms);  // what the daemon's watchdog looks at
  s.reopen_works = true;
  g.frame_after(Clock::now(), 1s);
  EXPECT_LT(g.newest_frame_age(), 100ms);
}

}  // namespace
}  // namespace parapick::drivers
