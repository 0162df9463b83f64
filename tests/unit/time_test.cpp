// Wall-clock times as text: the exact strings the event log, the run state and the review print,
// the instants before 1970, and which millisecond (or second) an instant is shown in.
#include "lib/common/time.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/time_zone.hpp"

namespace parapick::common {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::system_clock;

constexpr std::int64_t kDay = 1797033600000LL;  // 2026-12-12T00:00:00Z (date -d 2026-12-12Z +%s)
constexpr std::int64_t kAt = kDay + ((13 * 60 + 4) * 60 + 5) * 1000LL + 123;  // 13:04:05.123

system_clock::time_point point(std::int64_t ms, std::int64_t extra_ns = 0) {
  return system_clock::time_point(
      std::chrono::duration_cast<system_clock::duration>(milliseconds(ms) + nanoseconds(extra_ns)));
}

TEST(Time, AKnownInstantGivesTheExactStrings) {
  EXPECT_EQ(iso_utc_ms(kAt), "2026-12-12T13:04:05.123Z");
  EXPECT_EQ(iso_utc_ms(point(kAt)), "2026-12-12T13:04:05.123Z");
  EXPECT_EQ(iso_utc_s(kAt), "2026-12-12T13:04:05Z");
  EXPECT_EQ(format_ms(kAt, "%Y-%m-%d %H:%M", false), "2026-12-12 13:04");
  EXPECT_EQ(iso_utc_ms(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(iso_utc_ms(kDay), "2026-12-12T00:00:00.000Z");
  EXPECT_EQ(utc_ms(point(kAt)), kAt);
}

TEST(Time, InstantsBefore1970FallInTheEarlierSecond) {
  EXPECT_EQ(iso_utc_ms(-1), "1969-12-31T23:59:59.999Z");
  EXPECT_EQ(iso_utc_ms(-1000), "1969-12-31T23:59:59.000Z");
  EXPECT_EQ(iso_utc_ms(-1001), "1969-12-31T23:59:58.999Z");
  EXPECT_EQ(iso_utc_s(-1), "1969-12-31T23:59:59Z");
  EXPECT_EQ(iso_utc_ms(-365 * 86400000LL), "1969-01-01T00:00:00.000Z");
  EXPECT_EQ(iso_utc_ms(point(-1)), "1969-12-31T23:59:59.999Z");
}

TEST(Time, AnInstantIsShownInTheMillisecondItFallsIn) {
  // Rounded down, never to the nearest: .123999999 is still .123, and 59.999 is not the next
  // second (a log line must not claim a moment that had not come yet).
  EXPECT_EQ(iso_utc_ms(point(kAt, 999'999)), "2026-12-12T13:04:05.123Z");
  EXPECT_EQ(utc_ms(point(kAt, 999'999)), kAt);
  EXPECT_EQ(iso_utc_s(kDay - 1), "2026-12-11T23:59:59Z");
  EXPECT_EQ(iso_utc_ms(point(0, -1)), "1969-12-31T23:59:59.999Z");
  EXPECT_EQ(utc_ms(point(0, -1)), -1);
  EXPECT_EQ(utc_ms(point(0, 1)), 0);
}

TEST(Time, AResultTooLongForTheBufferIsEmpty) {
  const std::string long_format(70, 'x');
  EXPECT_EQ(format_ms(kAt, long_format.c_str(), false), "");
}

TEST(Time, TheLocalOffsetFollowsDaylightSaving) {
  const parapick::testing::TimeZone zone("CET-1CEST,M3.5.0,M10.5.0/3");
  EXPECT_EQ(local_offset_ms(kAt), 3600000);                     // December: CET
  EXPECT_EQ(local_offset_ms(kAt - 180 * 86400000LL), 7200000);  // mid-June: CEST
  EXPECT_EQ(format_ms(kAt, "%H:%M:%S", true), "14:04:05");
  EXPECT_EQ(format_ms(kDay - 1, "%Y-%m-%d %H:%M", true), "2026-12-12 00:59");
}

}  // namespace
}  // namespace parapick::common
