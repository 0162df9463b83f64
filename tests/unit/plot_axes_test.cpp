// The report's axes: round 1-2-5 ticks for any range a log can give (tiny, negative, huge, zero
// width, not finite), and time axes in clock times aligned to the local clock, or in minutes or
// seconds for short spans.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "lib/review/calendar.hpp"
#include "lib/review/plot_axes.hpp"
#include "tests/support/time_zone.hpp"

namespace parapick::review {
namespace {

std::vector<std::string> labels(const NiceTicks& t) {
  std::vector<std::string> out;
  for (double v : t.values) out.push_back(tick_label(v, t));
  return out;
}

std::vector<std::string> labels(const Axis& a) {
  std::vector<std::string> out;
  for (const auto& t : a.ticks) out.push_back(t.label);
  return out;
}

using Labels = std::vector<std::string>;

// What every result must be, whatever the input: a 1-2-5 step, evenly spaced whole multiples of
// it, finite, no more intervals than asked, and the finest step that fits.
void expect_nice(const NiceTicks& t, double lo, double hi, int max_intervals, TickFit fit,
                 bool finest = true) {
  SCOPED_TRACE(::testing::Message() << "[" << lo << ", " << hi << "] max " << max_intervals);
  ASSERT_GE(t.values.size(), fit == TickFit::cover ? 2u : 1u);
  ASSERT_TRUE(std::isfinite(t.lo) && std::isfinite(t.hi) && t.lo < t.hi);
  const double mantissa = t.step / std::pow(10.0, t.exponent);
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
              std::abs(mantissa - 5) < 1e-9)
      << t.step;
  EXPECT_LE(static_cast<int>(t.values.size()) - 1, max_intervals);
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    ASSERT_TRUE(std::isfinite(t.values[i]));
    const double k = t.values[i] / t.step;
    EXPECT_NEAR(k, std::round(k), 1e-6) << t.values[i];
    if (i) {
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, t.step * 1e-6);
    }
  }
  const double slack = t.step * 1e-6;
  if (fit == TickFit::cover) {
    EXPECT_LE(t.values.front(), lo + slack);
    EXPECT_GE(t.values.back(), hi - slack);
  } else {
    EXPECT_GE(t.values.front(), lo - slack);
    EXPECT_LE(t.values.back(), hi + slack);
  }
  if (!finest) return;
  // One step finer (5 -> 2, 2 -> 1, 1 -> 0.5) would have been too many.
  const double finer = std::abs(mantissa - 2) < 1e-9 ? t.step / 2 : t.step * 0.4;
  const double n = fit == TickFit::cover
                       ? std::ceil(hi / finer - 1e-9) - std::floor(lo / finer + 1e-9)
                       : std::floor(hi / finer + 1e-9) - std::ceil(lo / finer - 1e-9);
  EXPECT_GT(n, max_intervals) << "step " << t.step << " is not the finest that fits";
}

TEST(NiceTicks, SmallNegativeAndHugeRangesGetRoundSteps) {
  const NiceTicks small = nice_ticks(0.013, 0.087, 6);
  EXPECT_EQ(labels(small), (Labels{"0.00", "0.02", "0.04", "0.06", "0.08", "0.10"}));
  expect_nice(small, 0.013, 0.087, 6, TickFit::cover);
  const NiceTicks mixed = nice_ticks(-6.431, 2.456, 6);
  EXPECT_EQ(labels(mixed), (Labels{"-8", "-6", "-4", "-2", "0", "2", "4"}));
  EXPECT_DOUBLE_EQ(mixed.lo, -8);
  EXPECT_DOUBLE_EQ(mixed.hi, 4);
  expect_nice(mixed, -6.431, 2.456, 6, TickFit::cover);
  const NiceTicks huge = nice_ticks(0, 1e6, 6);
  EXPECT_EQ(labels(huge), (Labels{"0", "200000", "400000", "600000", "800000", "1000000"}));
  expect_nice(huge, 0, 1e6, 6, TickFit::cover);
  // 0.1 * 3 is not 0.3 in doubles; the ticks are the decimals themselves.
  const NiceTicks tenths = nice_ticks(0, 0.6, 6);
  ASSERT_EQ(tenths.values.size(), 7u);
  EXPECT_EQ(tenths.values[3], 0.3);
  EXPECT_EQ(labels(nice_ticks(-1, 1, 4)), (Labels{"-1.0", "-0.5", "0.0", "0.5", "1.0"}));
}

TEST(NiceTicks, ZeroWidthNotFiniteAndReversedRangesStillGiveAnAxis) {
  for (const double v : {0.0, 3.0, -2.5, 1e-9, 1e12}) {
    const NiceTicks t = nice_ticks(v, v, 5);
    expect_nice(t, v, v, 5, TickFit::cover, false);  // widened: no finer step to compare
    EXPECT_LT(t.lo, v);
    EXPECT_GT(t.hi, v);
  }
  const double nan = std::nan(""), inf = INFINITY;
  for (const auto& [lo, hi] : {std::pair{nan, 1.0}, {0.0, nan}, {-inf, inf}, {nan, nan}}) {
    const NiceTicks t = nice_ticks(lo, hi, 5);
    expect_nice(t, 0, 1, 5, TickFit::cover);
    EXPECT_EQ(labels(t).front(), "0.0");
    EXPECT_EQ(labels(t).back(), "1.0");
  }
  EXPECT_EQ(labels(nice_ticks(2.456, -6.431, 6)), labels(nice_ticks(-6.431, 2.456, 6)));
  expect_nice(nice_ticks(0, 1, 0), 0, 1, 1, TickFit::cover);  // max 0 is taken as 1
}

TEST(NiceTicks, CountsHaveNoHalvesAndBarsOnIntegersKeepTheirRange) {
  EXPECT_EQ(labels(nice_ticks(0, 3.3, 6, 1)), (Labels{"0", "1", "2", "3", "4"}));
  const NiceTicks moves = nice_ticks(0.5, 3.5, 8, 1, TickFit::inside);
  EXPECT_EQ(labels(moves), (Labels{"1", "2", "3"}));
  EXPECT_DOUBLE_EQ(moves.lo, 0.5);
  EXPECT_DOUBLE_EQ(moves.hi, 3.5);
  EXPECT_EQ(labels(nice_ticks(-0.5, 12.5, 8, 1, TickFit::inside)),
            (Labels{"0", "2", "4", "6", "8", "10", "12"}));
  EXPECT_EQ(labels(nice_ticks(1.5, 2.5, 8, 1, TickFit::inside)), Labels{"2"});  // one bar
  // No whole number inside: the axis grows to the ones around it.
  EXPECT_EQ(labels(nice_ticks(0.5, 0.9, 8, 1, TickFit::inside)), (Labels{"0", "1"}));
}

TEST(NiceTicks, AnyRangeGivesTheFinestRoundStepThatFits) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> exponent(-8, 8), unit(-1, 1);
  for (int i = 0; i < 3000; ++i) {
    double lo = unit(rng) * std::pow(10.0, exponent(rng)),
           hi = lo + std::abs(unit(rng)) * std::pow(10.0, exponent(rng));
    if (!(hi - lo > std::max(std::abs(lo), std::abs(hi)) * 1e-6)) continue;
    const int max_intervals = 2 + i % 7;
    const TickFit fit = i % 3 ? TickFit::cover : TickFit::inside;
    expect_nice(nice_ticks(lo, hi, max_intervals, 0, fit), lo, hi, max_intervals, fit);
    if (::testing::Test::HasFailure()) return;
  }
}

// The time zone for one test: time_axis reads the local clock.
class TimeAxis : public ::testing::Test {
 protected:
  void zone(const char* tz) {
    zone_.reset();  // the old zone back before the new one is set
    zone_.emplace(tz);
  }
  static std::int64_t at(const char* utc) { return *parse_time_ms(utc); }

 private:
  std::optional<parapick::testing::TimeZone> zone_;
};

TEST_F(TimeAxis, AShiftIsReadInClockTimesOfItsDay) {
  zone("UTC0");
  const Axis a = time_axis(at("2026-12-12T06:00:00Z"), at("2026-12-12T14:00:00Z"), 6);
  EXPECT_TRUE(a.clock);
  EXPECT_EQ(labels(a), (Labels{"06:00", "08:00", "10:00", "12:00", "14:00"}));
  EXPECT_EQ(a.title, "local time, 2026-12-12");
  for (const auto& t : a.ticks) EXPECT_EQ(t.date, "");
  const Axis odd = time_axis(at("2026-12-12T13:04:05Z"), at("2026-12-12T13:31:40Z"), 6);
  EXPECT_EQ(labels(odd), (Labels{"13:00", "13:10", "13:20", "13:30", "13:40"}));  // 5 min: 7
  EXPECT_LE(odd.lo, static_cast<double>(at("2026-12-12T13:04:05Z")));
  EXPECT_GE(odd.hi, static_cast<double>(at("2026-12-12T13:31:40Z")));
}

TEST_F(TimeAxis, ANightShiftShowsTheDateWhereTheDayChanges) {
  zone("UTC0");
  const Axis a = time_axis(at("2026-12-12T22:10:00Z"), at("2026-12-13T02:50:00Z"), 6);
  EXPECT_EQ(labels(a), (Labels{"22:00", "23:00", "00:00", "01:00", "02:00", "03:00"}));
  std::vector<std::string> dates;
  for (const auto& t : a.ticks) dates.push_back(t.date);
  EXPECT_EQ(dates, (Labels{"2026-12-12", "", "2026-12-13", "", "", ""}));
  EXPECT_EQ(a.title, "local time");
  const Axis week = time_axis(at("2026-12-07T05:00:00Z"), at("2026-12-13T21:00:00Z"), 6);
  // HH:MM by hand: std::regex trips GCC 12's maybe-uninitialized under the sanitizers (-Werror).
  auto hhmm = [](const std::string& l) {
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    return l.size() == 5 && digit(l[0]) && digit(l[1]) && l[2] == ':' && digit(l[3]) &&
           digit(l[4]) && std::stoi(l.substr(0, 2)) < 24 && std::stoi(l.substr(3, 2)) < 60;
  };
  for (const auto& t : week.ticks) EXPECT_TRUE(hhmm(t.label)) << t.label;
  EXPECT_LE(week.ticks.size(), 7u);
}

TEST_F(TimeAxis, TicksFollowTheLocalClockNotUtc) {
  zone("XST-5:30");  // UTC+5:30, no tz database needed
  const Axis a = time_axis(at("2026-12-12T00:30:00Z"), at("2026-12-12T08:30:00Z"), 6);
  EXPECT_EQ(labels(a), (Labels{"06:00", "08:00", "10:00", "12:00", "14:00"}));
  EXPECT_DOUBLE_EQ(a.lo, static_cast<double>(at("2026-12-12T00:30:00Z")));
}

TEST_F(TimeAxis, ShortSpansAreMinutesOrSecondsAfterTheFirstEvent) {
  zone("UTC0");
  const std::int64_t first = at("2026-12-12T13:04:05.123Z");
  const Axis s = time_axis(first, first + 900, 6);  // a dry run: under a second
  EXPECT_FALSE(s.clock);
  EXPECT_EQ(s.title, "seconds after 2026-12-12 13:04:05");
  EXPECT_EQ(labels(s), (Labels{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
  EXPECT_DOUBLE_EQ(s.lo, static_cast<double>(first));
  EXPECT_DOUBLE_EQ(s.ticks[1].at, static_cast<double>(first + 200));
  const Axis m = time_axis(first, first + 5 * 60'000 + 20'000, 6);
  EXPECT_EQ(m.title, "minutes after 2026-12-12 13:04:05");
  EXPECT_EQ(labels(m), (Labels{"0", "1", "2", "3", "4", "5", "6"}));
  const Axis none = time_axis(first, first, 6);  // one event
  EXPECT_LT(none.lo, none.hi);
  EXPECT_EQ(labels(none), (Labels{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
}

}  // namespace
}  // namespace parapick::review
