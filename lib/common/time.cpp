#include "lib/common/time.hpp"

#include <cstdio>

namespace parapick::common {

namespace {

// Floor division: the second (or the day) an instant before 1970 falls in is the earlier one.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a / b - (a % b != 0 && (a < 0) != (b < 0));
}

std::tm broken_down(std::int64_t utc_ms, bool local) {
  const auto t = static_cast<std::time_t>(floor_div(utc_ms, 1000));
  std::tm tm{};
  if (local)
    localtime_r(&t, &tm);
  else
    gmtime_r(&t, &tm);
  return tm;
}

}  // namespace

std::int64_t utc_ms(std::chrono::system_clock::time_point t) {
  return std::chrono::floor<std::chrono::milliseconds>(t.time_since_epoch()).count();
}

std::string format_ms(std::int64_t utc_ms, const char* format, bool local) {
  const std::tm tm = broken_down(utc_ms, local);
  char buf[64];
  // strftime leaves the buffer's content unspecified when the result does not fit.
  if (std::strftime(buf, sizeof buf, format, &tm) == 0) return "";
  return buf;
}

std::string iso_utc_ms(std::int64_t utc_ms) {
  const int ms = static_cast<int>(utc_ms - floor_div(utc_ms, 1000) * 1000);
  char frac[8];
  std::snprintf(frac, sizeof frac, ".%03dZ", ms);
  return format_ms(utc_ms, "%Y-%m-%dT%H:%M:%S", false) + frac;
}

std::string iso_utc_ms(std::chrono::system_clock::time_point t) {
  return iso_utc_ms(utc_ms(t));
}

std::string iso_utc_s(std::int64_t utc_ms) {
  return format_ms(utc_ms, "%Y-%m-%dT%H:%M:%SZ", false);
}

std::int64_t local_offset_ms(std::int64_t utc_ms) {
  return static_cast<std::int64_t>(broken_down(utc_ms, true).tm_gmtoff) * 1000;
}

std::tm local_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  return tm;
}

}  // namespace parapick::common
