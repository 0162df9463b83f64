// The learned placement offset (issue 18, item 3): where parts land against their target, as the
// look after release measures it, fed forward into the next release at that target.
//
// A release commanded at want * C (want: where the part's marker should be, the target's measured
// pose times the job's `place`; C: the correction the release was commanded with) lands the part
// at want * C * E, where E is what the arm and gripper do between the grasp and the open fingers
// (the arm's error between the two places, the part settling in the fingers, the hand-eye error
// that equal view does not cancel). The look after release measures M = want^-1 * placed = C * E
// in the target's plane, so E = C^-1 * M, free of whatever C was. The table keeps the last
// `window` E's per key and commands C = median(E)^-1 next: the component-wise median ignores a
// single knock, and a short window follows a slow drift. A sample over the learn limits is a slip
// or a knock, not the cell's behaviour, and is not learned; C is never larger than the cap.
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

struct PlacementLearnConfig {
  bool enabled = true;
  int window = 7;              ///< samples kept per key (the median's span)
  double max_sample_mm = 1.0;  ///< a larger E is a slip or a knock: not learned
  double max_sample_deg = 1.0;
  double cap_mm = 1.0;  ///< the largest correction ever applied
  double cap_deg = 1.0;
};

struct LearnedPlacement {
  std::vector<PlanarOffset> errors;  ///< the E's, oldest first, at most `window`
  /// What it was learned under (the calibration and both stations, as the caller fingerprints
  /// them): used and added to only under the same context; another drops it.
  std::uint64_t context = 0;
};

class PlacementTable {
 public:
  explicit PlacementTable(PlacementLearnConfig config = {}) : config_(config) {}

  /// The correction C to command the next release at `key` with, capped; nullopt when disabled,
  /// before anything was learned, or when learned under another context (dropped then).
  std::optional<PlanarOffset> correction(const std::string& key, std::uint64_t context);
  /// Learns E = applied^-1 * measured from one release commanded with `applied` (zero when none)
  /// after which the part was measured at `measured`. False (nothing learned) when disabled or
  /// E is over the learn limits. An entry of another context is replaced.
  bool learn(const std::string& key, std::uint64_t context, const PlanarOffset& applied,
             const PlanarOffset& measured);

  void clear() { entries_.clear(); }
  const std::map<std::string, LearnedPlacement>& entries() const { return entries_; }
  void set(const std::string& key, LearnedPlacement p) { entries_[key] = std::move(p); }
  const PlacementLearnConfig& config() const { return config_; }

 private:
  PlacementLearnConfig config_;
  std::map<std::string, LearnedPlacement> entries_;
};

}  // namespace parapick::control
