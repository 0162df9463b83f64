// Times in the review. The command line's --since, --until and --shift and the log's "time"
// field come in here; the outputs print theirs with lib/common/time. Every instant is UTC in
// milliseconds since the epoch; "local" is the process's time zone (TZ), the clock the cell's
// operators read, so a shift of 06:00-14:00 means their morning.
//
// Thread-safe: no shared state (local_minute_of_day caches the zone offset per thread, since the
// reading threads ask it for every line). Nothing here throws; a text that is not a time gives
// nullopt, and a caller decides what a time it cannot read means.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace parapick::review {

/// "2026-12-12T13:04:05.123Z" (or without ms, or a date "2026-12-12" = its local midnight, or
/// local "2026-12-12T06:00"). nullopt for anything else.
std::optional<std::int64_t> parse_time_ms(const std::string& text);
/// "06:00-14:00" as minutes; nullopt for anything else.
std::optional<std::pair<int, int>> parse_shift(const std::string& text);

// The rest is for lib/review's own files.

/// Only the fixed layout the sequencer writes, "2026-12-12T13:04:05.123Z", without sscanf: a week
/// of logs has over a million of them. nullopt for any other text (parse_time_ms reads those).
std::optional<std::int64_t> fast_utc_ms(std::string_view text);
/// Local minutes since midnight, [0, 1440).
int local_minute_of_day(std::int64_t utc_ms);
/// "2026-12-12 13:04", local: how the text summary and the trace labels name a moment.
std::string short_local(std::int64_t ms);

}  // namespace parapick::review
