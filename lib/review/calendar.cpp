#include "lib/review/calendar.hpp"

#include <cstdio>
#include <ctime>

#include "lib/common/time.hpp"

namespace parapick::review {

namespace {

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// A date and time that exist: month 1-12, a day the month has (29 February in leap years only),
// 00:00:00 to 23:59:60 (a leap second).
bool valid_time(int y, int mo, int d, int h, int mi, int s) {
  static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (y < 1970 || y > 9999 || mo < 1 || mo > 12 || d < 1) return false;
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (d > days[mo - 1] + (mo == 2 && leap ? 1 : 0)) return false;
  return h >= 0 && h <= 23 && mi >= 0 && mi <= 59 && s >= 0 && s <= 60;
}

}  // namespace

std::optional<std::int64_t> fast_utc_ms(std::string_view t) {
  auto digits = [&](std::size_t at, std::size_t n) -> int {
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) {
      if (i >= t.size() || t[i] < '0' || t[i] > '9') return -1;
      v = v * 10 + (t[i] - '0');
    }
    return v;
  };
  if (t.size() != 24 || t[4] != '-' || t[10] != 'T' || t[19] != '.' || t[23] != 'Z')
    return std::nullopt;
  const int y = digits(0, 4), mo = digits(5, 2), d = digits(8, 2), h = digits(11, 2),
            mi = digits(14, 2), s = digits(17, 2), ms = digits(20, 3);
  if (ms < 0 || !valid_time(y, mo, d, h, mi, s)) return std::nullopt;
  return ((days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 24 + h) * 60 +
          mi) *
             60000LL +
         s * 1000LL + ms;
}

int local_minute_of_day(std::int64_t utc_ms) {
  // The local offset changes twice a year at most: cached per hour.
  static thread_local std::int64_t cached_hour = INT64_MIN;
  static thread_local std::int64_t offset_ms = 0;
  const std::int64_t hour = utc_ms / 3600000;
  if (hour != cached_hour) {
    offset_ms = common::local_offset_ms(hour * 3600000);
    cached_hour = hour;
  }
  const std::int64_t local = utc_ms + offset_ms;
  return static_cast<int>(((local / 60000) % 1440 + 1440) % 1440);
}

std::string short_local(std::int64_t ms) {
  return common::format_ms(ms, "%Y-%m-%d %H:%M", true);
}

std::optional<std::int64_t> parse_time_ms(const std::string& t) {
  if (auto fast = fast_utc_ms(t)) return fast;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char z = 0;
  std::tm tm{};
  if (std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &z) == 7 &&
      z == 'Z' && t.size() == 20) {
    if (!valid_time(y, mo, d, h, mi, s)) return std::nullopt;
    return ((days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 24 + h) *
                60 +
            mi) *
               60000LL +
           s * 1000LL;
  }
  const int n = std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d", &y, &mo, &d, &h, &mi);
  if ((n == 3 && t.size() == 10) || (n == 5 && t.size() == 16)) {  // local time
    if (!valid_time(y, mo, d, n == 5 ? h : 0, n == 5 ? mi : 0, 0)) return std::nullopt;
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = n == 5 ? h : 0;
    tm.tm_min = n == 5 ? mi : 0;
    tm.tm_isdst = -1;
    const std::time_t tt = std::mktime(&tm);
    if (tt == -1) return std::nullopt;
    return static_cast<std::int64_t>(tt) * 1000;
  }
  return std::nullopt;
}

std::optional<std::pair<int, int>> parse_shift(const std::string& t) {
  int h1 = -1, m1 = -1, h2 = -1, m2 = -1;
  if (t.size() != 11 || std::sscanf(t.c_str(), "%2d:%2d-%2d:%2d", &h1, &m1, &h2, &m2) != 4)
    return std::nullopt;
  if (h1 < 0 || h1 > 24 || h2 < 0 || h2 > 24 || m1 < 0 || m1 > 59 || m2 < 0 || m2 > 59)
    return std::nullopt;
  const int a = h1 * 60 + m1, b = h2 * 60 + m2;
  if (a == b || a > 1440 || b > 1440) return std::nullopt;
  return std::pair{a % 1440, b % 1440 == 0 && b != 0 ? 1440 : b};
}

}  // namespace parapick::review
