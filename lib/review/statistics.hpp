// The review's second stage: the records of reading.hpp reduced to the figures a shift is judged
// by. Pure functions of their arguments, single-threaded, thread-compatible; they do not throw
// (but std::bad_alloc). Units: seconds, millimetres, pixels; e5 in degrees (the log has radians).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lib/review/reading.hpp"

namespace parapick::review {

struct Percentiles {
  double p50 = 0, p95 = 0, max = 0, mean = 0;
  int n = 0;
};
Percentiles percentiles(std::vector<double> values);

/// Fewer coarse corrections than this give no trend and no drift warning.
inline constexpr int kTrendMinimum = 8;

struct Summary {
  int operations = 0, succeeded = 0, failed = 0;
  std::map<std::string, int> failures_by_reason;
  Percentiles cycle_time_s, moves_per_alignment;
  std::array<Percentiles, 6> final_abs_errors;  ///< of |e1|..|e6| (e5 in degrees here)
  Percentiles coarse_mm;
  double coarse_first_quarter_mm = 0, coarse_last_quarter_mm = 0;
  std::optional<double>
      coarse_slope_mm_per_h;  ///< least squares; only over half an hour of log or more
  std::string drift_warning;  ///< empty when the coarse correction did not grow
};
Summary summarize(const Review& r);

}  // namespace parapick::review
