// The axes of the HTML report's plots, as a person reads them: ticks at round values (steps of
// 1, 2 or 5 times a power of ten), and time as clock times, or as minutes or seconds after the
// first event when the span is too short for a clock to tell the moments apart.
//
// Pure functions of their arguments, apart from the local time zone (TZ) that time_axis reads;
// thread-safe; nothing throws (but std::bad_alloc). Any input gives a usable axis: non-finite
// bounds become [0, 1], reversed bounds are swapped, a zero-width range is widened around its
// value; the results are finite, lo < hi, with at least two ticks (TickFit::inside: at least
// one, as for a chart of bars that all sit on one integer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace parapick::review {

/// How the ticks meet the data's range.
enum class TickFit {
  cover,   ///< the axis grows to the ticks around the data: an outer tick at each end
  inside,  ///< the axis keeps the data's range, ticks only inside it (bars centred on integers)
};

struct NiceTicks {
  double lo = 0, hi = 1;       ///< the axis range (with cover: the outer ticks)
  double step = 1;             ///< 1, 2 or 5 times 10^exponent
  int exponent = 0;            ///< of the step: how many decimals a label needs
  std::vector<double> values;  ///< ascending, each a whole multiple of step, rounded correctly
};

/// Ticks at the finest 1-2-5 step that leaves at most max_intervals intervals (taken as at least
/// 1) and is no finer than min_step (1 for counts and steps, which have no halves).
NiceTicks nice_ticks(double lo, double hi, int max_intervals, double min_step = 0,
                     TickFit fit = TickFit::cover);
/// A tick's label: as many decimals as the step needs, no more ("0.02", "-8", "200000").
std::string tick_label(double value, const NiceTicks& ticks);

struct AxisTick {
  double at = 0;
  std::string label;
  std::string date;  ///< a second line under a clock time: where a new day begins, else empty
};

struct Axis {
  double lo = 0, hi = 1;
  std::vector<AxisTick> ticks;
  bool clock = false;  ///< labels are local HH:MM (with date lines) rather than numbers
  std::string title;   ///< what the positions mean, e.g. "local time, 2026-12-12"
};

/// A numeric axis from nice_ticks; title left empty for the caller.
Axis number_axis(double lo, double hi, int max_intervals, double min_step = 0,
                 TickFit fit = TickFit::cover);
/// A time axis over [first_ms, last_ms] (UTC ms since the epoch); positions are UTC ms. Spans of
/// 10 minutes and more: clock ticks at 1, 2, 5, 10, 15, 30 min, 1, 2, 3, 6, 12 h or whole days,
/// aligned to the local clock, labelled HH:MM, each new day's date under its first tick when
/// the span crosses midnight. Shorter: minutes (from 1 min) or seconds after first_ms.
Axis time_axis(std::int64_t first_ms, std::int64_t last_ms, int max_intervals);

}  // namespace parapick::review
