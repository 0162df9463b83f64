// Named loggers share one set of sinks and say their part; a repeated warning is one line, then a
// count, and a new condition or its end is said at once (lib/common/log.hpp).
#include "lib/common/log.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>

namespace parapick::log {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
using Clock = RepeatLimiter::Clock;

TEST(RepeatLimiter, SaysAConditionOnceThenCountsItOncePerPeriod) {
  RepeatLimiter limiter(10s);
  const Clock::time_point t0{};
  EXPECT_EQ(limiter.note("link down", t0 + 1s), "link down");
  EXPECT_EQ(limiter.note("link down", t0 + 2s), std::nullopt);
  EXPECT_EQ(limiter.note("link down", t0 + 10s), std::nullopt);
  EXPECT_EQ(limiter.suppressed(), 2);
  EXPECT_EQ(limiter.note("link down", t0 + 11s), "link down (3 more times in the last 10 s)");
  EXPECT_EQ(limiter.suppressed(), 0);
  EXPECT_EQ(limiter.note("link down", t0 + 12s), std::nullopt);
}

TEST(RepeatLimiter, ANewConditionIsSaidAtOnce) {
  RepeatLimiter limiter(10s);
  const Clock::time_point t0{};
  ASSERT_TRUE(limiter.note("camera old", t0));
  EXPECT_EQ(limiter.note("link down", t0 + 1s), "link down");
  EXPECT_EQ(limiter.note("link down", t0 + 2s), std::nullopt);
}

TEST(RepeatLimiter, TheKeyTellsConditionsApartAndTheNewestTextIsPrinted) {
  RepeatLimiter limiter(60s);
  const Clock::time_point t0{};
  EXPECT_EQ(limiter.note("sequencer", "quiet for 31 s", t0), "quiet for 31 s");
  EXPECT_EQ(limiter.note("sequencer", "quiet for 36 s", t0 + 5s), std::nullopt);
  EXPECT_EQ(limiter.note("sequencer", "quiet for 92 s", t0 + 61s),
            "quiet for 92 s (2 more times in the last 61 s)");
  EXPECT_EQ(limiter.note("camera", "frame 80 ms old", t0 + 62s), "frame 80 ms old");
}

TEST(RepeatLimiter, ClearSaysTheConditionEndedOnlyIfItWasSaid) {
  RepeatLimiter limiter(10s);
  EXPECT_EQ(limiter.clear(), std::nullopt);
  const Clock::time_point t0{};
  ASSERT_TRUE(limiter.note("link down", t0));
  ASSERT_FALSE(limiter.note("link down", t0 + 1s));
  EXPECT_EQ(limiter.clear(), "link down: no longer (1 more times since the last line)");
  EXPECT_EQ(limiter.clear(), std::nullopt);
  EXPECT_EQ(limiter.note("link down", t0 + 2s), "link down");  // said again at once
  EXPECT_EQ(limiter.clear(), "link down: no longer");
}

TEST(NamedLoggers, ShareTheProcessSinksAndNameTheirPart) {
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("parapick", sink));
  spdlog::set_pattern("%l %n: %v");
  spdlog::set_level(spdlog::level::info);

  const Part hiwin("test_hiwin");
  hiwin->warn("reconnecting: {}", "refused");
  EXPECT_EQ(get("test_hiwin").get(), hiwin.operator->());  // one logger per part
  set_level(spdlog::level::err);
  hiwin->warn("not shown");
  get("test_camera")->error("lost");

  EXPECT_EQ(out.str(), "warning test_hiwin: reconnecting: refused\nerror test_camera: lost\n");
  spdlog::drop("test_hiwin");
  spdlog::drop("test_camera");
  spdlog::set_default_logger(previous);
}

}  // namespace
}  // namespace parapick::log
