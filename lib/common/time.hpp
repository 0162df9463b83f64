// Wall-clock times as text, in one place: the event log's "time" field, the run state's
// "updated", the snapshot file names and the review's labels all come from here. An instant is
// UTC milliseconds since the Unix epoch (negative before 1970); "local" is the process's time
// zone (TZ), the clock the cell's operators read.
//
// Rounding: an instant is shown in the millisecond, and a whole-second format in the second, that
// it falls in (floor, also before 1970: -1 ms is 1969-12-31T23:59:59.999Z).
//
// Thread-safe: gmtime_r and localtime_r, no shared state. Nothing throws but std::bad_alloc.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>

namespace parapick::common {

/// Milliseconds since the epoch of `t`, rounded down.
std::int64_t utc_ms(std::chrono::system_clock::time_point t);

/// "2026-12-12T13:04:05.123Z": the event log's layout, 24 characters for the years 0-9999 (the
/// review reads it back by position, review::fast_utc_ms).
std::string iso_utc_ms(std::int64_t utc_ms);
std::string iso_utc_ms(std::chrono::system_clock::time_point t);

/// "2026-12-12T13:04:05Z": the second the instant falls in.
std::string iso_utc_s(std::int64_t utc_ms);

/// std::strftime of `format` for the second `utc_ms` falls in, in local time or UTC. "" when the
/// result would be longer than 63 characters.
std::string format_ms(std::int64_t utc_ms, const char* format, bool local);

/// How far the local clock is ahead of UTC at that instant, in ms (Central Europe in winter:
/// 3'600'000; daylight saving included).
std::int64_t local_offset_ms(std::int64_t utc_ms);

/// The local calendar date and time now (what names a day's or a shift's log file).
std::tm local_now();

}  // namespace parapick::common
