// A time zone without changing the machine's: TZ for one scope, for the code that reads the
// local clock (the review's labels, lib/common/time).
#pragma once

#include <time.h>

#include <cstdlib>
#include <optional>
#include <string>

namespace parapick::testing {

/// Sets TZ to `tz` (POSIX form, e.g. "CET-1CEST,M3.5.0,M10.5.0/3") and puts the previous value,
/// or its absence, back on destruction. Applies to the whole process: single-threaded tests.
class TimeZone {
 public:
  explicit TimeZone(const char* tz) {
    if (const char* old = std::getenv("TZ")) saved_ = old;
    setenv("TZ", tz, 1);
    tzset();
  }
  ~TimeZone() {
    if (saved_)
      setenv("TZ", saved_->c_str(), 1);
    else
      unsetenv("TZ");
    tzset();
  }
  TimeZone(const TimeZone&) = delete;
  TimeZone& operator=(const TimeZone&) = delete;

 private:
  std::optional<std::string> saved_;
};

}  // namespace parapick::testing
