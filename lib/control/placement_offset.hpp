// The learned placement offset (issue 18, item 3): where parts land against their target, as the
// look after release measures it, fed forward into the next release at that target.
//
// A release commanded at want * C (want: where the part's marker should be, the target's measured
// pose times the job's `place`; C: the correction the release was commanded with) lands the part
// at want * C * E, where E is what the arm and gripper do between the grasp and the open fingers
// (the arm's error between the two places, the part settling in the fingers, the hand-eye error
// that equal view does not cancel). The look after release measures M = want^-1 * placed = C * E
// in the target's plane, so E = C^-1 * M, free of whatever C was.
//
// E is not one constant per target. The arm's pose-dependent error acts on the grasp and on the
// release through levers that turn with the tool (the camera and the tool point are 100-170 mm
// apart), so in the marker's frame E changes with the tool's turn at the grasp and at the
// release: with the parts' +-10 degrees of scatter, by +-0.05 mm in the simulated cell, which a
// constant cannot take out (bench/RESULTS.md, "What the placed error is made of"). So the table
// keeps, with each E, the two turns it was made at, and predicts E for the next release as
// E = a + b_pick * (pick - mean) + b_place * (place - mean), per component (x, y, yaw), by least
// squares over the last `window` samples, with a ridge on the slopes (`yaw_ridge_rad2`): turns
// whose squared spreads sum to much less than yaw_ridge_rad2 say little about a slope, and the
// prediction stays near the samples' mean. With one sample, or with turns that do not vary, it is
// the mean; at a turn beyond those sampled, it is the prediction at the nearest sampled one.
// Before the fit, from 4 samples on, a sample further from the component-wise median than a knock
// could be (`knock_mm`, `knock_deg`, or about 3 robust sigmas if the samples spread wider) is
// left out: one knock must not tilt a slope. With 3 or fewer a knock cannot be told from a slope. A
// sample over the learn limits is a slip or a knock, not the cell's behaviour, and is not learned;
// C is never larger than the cap.
//
// Offsets are planar (x, y in mm in the target marker's frame, the turn about its normal): a part
// rests on the target, so its height and tilt are the fixture's, not the release's.
//
// Keys are "place/<target>/<part>" (the part's pick goal sets the place view under equal view, and
// parts differ in how they sit in the fingers). Pure and not thread-safe: one table per sequencer;
// lib/config/corrections_file.hpp keeps it on disk.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace parapick::control {

/// A rigid motion in a plane: first the turn about the origin, then the shift (mm, radians).
struct PlanarOffset {
  double x_mm = 0.0, y_mm = 0.0, yaw_rad = 0.0;
  double mm() const;   ///< the shift's length
  double deg() const;  ///< |yaw| in degrees
};
/// a then b, both in the frame a starts from: (a * b) as 2-D rigid motions.
PlanarOffset compose(const PlanarOffset& a, const PlanarOffset& b);
PlanarOffset inverse(const PlanarOffset& a);

/// The tool's turn about the base's z axis at the grasp that took the part and at the release
/// (before any correction), radians: what the placement error changes with.
struct ReleaseYaws {
  double pick_rad = 0.0;
  double place_rad = 0.0;
};

/// One release's E, with the turns it was made at (absent for samples written before they were
/// kept: those count for the mean and not for the slopes).
struct PlacementSample {
  PlanarOffset error;
  std::optional<ReleaseYaws> yaws;
};

struct PlacementLearnConfig {
  bool enabled = true;
  int window = 7;  ///< samples kept per key (the fit's span)
  /// The slopes' ridge, rad^2: turns whose squared deviations from their mean sum to this (two
  /// samples 8 degrees apart, seven of +-2.2 degrees) give a slope half its least-squares size.
  /// Chosen on the placement bench (bench/RESULTS.md): 0.002 followed the noise of the first few
  /// samples in the harsh cell, 0.02 gained nothing.
  double yaw_ridge_rad2 = 0.01;
  double knock_mm = 0.1;  ///< a sample this far from the median may be a knock
  double knock_deg = 0.1;
  double max_sample_mm = 1.0;  ///< a larger E is a slip or a knock: not learned
  double max_sample_deg = 1.0;
  double cap_mm = 1.0;  ///< the largest correction ever applied
  double cap_deg = 1.0;
};

struct LearnedPlacement {
  std::vector<PlacementSample> samples;  ///< the E's, oldest first, at most `window`
  /// What it was learned under (the calibration and both stations, as the caller fingerprints
  /// them): used and added to only under the same context; another drops it.
  std::uint64_t context = 0;
};

class PlacementTable {
 public:
  explicit PlacementTable(PlacementLearnConfig config = {}) : config_(config) {}

  /// The correction C to command the next release at `key` with, made at `at`, capped (the
  /// inverse of the E predicted there); nullopt when disabled, before anything was learned, or
  /// when learned under another context (dropped then). Without `at`: the mean E of the samples
  /// kept (knocks left out).
  std::optional<PlanarOffset> correction(const std::string& key, std::uint64_t context,
                                         const std::optional<ReleaseYaws>& at = std::nullopt);
  /// Learns E = applied^-1 * measured from one release made at `at` and commanded with `applied`
  /// (zero when none) after which the part was measured at `measured`. False (nothing learned)
  /// when disabled or E is over the learn limits. An entry of another context is replaced.
  bool learn(const std::string& key, std::uint64_t context, const PlanarOffset& applied,
             const PlanarOffset& measured, const std::optional<ReleaseYaws>& at = std::nullopt);
  /// The E predicted at `at` from `samples` (the fit described above); zero when empty.
  PlanarOffset predict(const std::vector<PlacementSample>& samples,
                       const std::optional<ReleaseYaws>& at) const;

  void clear() { entries_.clear(); }
  const std::map<std::string, LearnedPlacement>& entries() const { return entries_; }
  void set(const std::string& key, LearnedPlacement p) { entries_[key] = std::move(p); }
  const PlacementLearnConfig& config() const { return config_; }

 private:
  PlacementLearnConfig config_;
  std::map<std::string, LearnedPlacement> entries_;
};

}  // namespace parapick::control
