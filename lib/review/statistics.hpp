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

/// The looks after release at one target for one part ("target/part").
struct PlacedAt {
  Percentiles mm, deg;                  ///< measured, |deg|
  int off = 0, lost = 0;                ///< placed_off, part_lost
  std::optional<double> truth_mean_mm;  ///< simulation only
  std::optional<double> correction_mm;  ///< the latest learned offset applied
  int correction_samples = 0;
};

struct Summary {
  int operations = 0, succeeded = 0, failed = 0;
  std::map<std::string, int> failures_by_reason;
  Percentiles cycle_time_s, moves_per_alignment;
  std::array<Percentiles, 6> final_abs_errors;  ///< of |e1|..|e6| (e5 in degrees here)
  Percentiles coarse_mm;
  double coarse_first_quarter_mm = 0, coarse_last_quarter_mm = 0;
  std::optional<double>
      coarse_slope_mm_per_h;               ///< least squares; only over half an hour of log or more
  std::string drift_warning;               ///< empty when the coarse correction did not grow
  std::map<std::string, PlacedAt> placed;  ///< by "target/part"
};
Summary summarize(const Review& r);

/// "placed  slot_a/part_a: seen p50 0.05 mm, p95 0.09 mm, max 0.12 mm, p95 0.02 deg (12 looks);
/// 1 placed_off, 0 part_lost; true mean 0.04 mm; learned 0.11 mm (3 samples)", for the text and
/// HTML outputs.
std::string placed_line(const std::string& station, const PlacedAt& p);

}  // namespace parapick::review
