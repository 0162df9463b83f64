// The steady-state correction of `fast` (issue 15): one move per alignment once the cell is known.
//
// The first move of an alignment (the coarse move) is executed through the arm and the hand-eye
// calibration, and both are wrong by the same amount at the same station every cycle: the move
// the camera makes is the commanded one times an error E (in the camera frame after the move), so
// the look after it sees the residual R = (L E)^-1 when the command was C L. The correction that
// cancels E is L* = R L. Each alignment that ends `aligned` moves L part of the way there (`rate`),
// so noise averages out and a slow drift (temperature, wear) is followed. A residual larger than
// the limits is an outlier (a part knocked, a marker swapped) and is not learned. The next
// alignment at that station commands C L; the look after it confirms (aligned, one move) or the
// usual refinement follows. A stale or noisy L can leave a larger first residual than none would,
// so it can cost moves: experimental, off by default (bench/RESULTS.md).
//
// Corrections are per key (the phase and the station: "pick/part_a"; a place's names the part too:
// "place/slot_a/part_a"). Pure and not thread-safe:
// one table per sequencer; lib/config/corrections_file.hpp keeps it on disk.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "lib/geometry/pose.hpp"

namespace parapick::control {

struct LearnConfig {
  /// For strategy fast (paper never learns). Off by default: in the simulated cell it does not yet
  /// reach one move per alignment (bench/RESULTS.md, "Learned first-move correction").
  bool enabled = false;
  double rate = 0.5;             ///< fraction of the way from L to R L per alignment, 0..1
  double max_residual_mm = 3.0;  ///< a larger residual after the first move is not learned
  double max_residual_deg = 1.5;
};

struct LearnedCorrection {
  geometry::Pose cam_T_correction =
      geometry::Pose::Identity();  ///< L, right-multiplied on the first move
  int samples = 0;                 ///< alignments learned from
  /// What it was learned under (the calibration and the station, as the caller fingerprints them):
  /// a correction is used, and added to, only under the same context; another drops it.
  std::uint64_t context = 0;
};

class CorrectionTable {
 public:
  explicit CorrectionTable(LearnConfig config = {}) : config_(config) {}

  /// The correction for `key` under `context`, or nullopt before anything was learned there, when
  /// disabled, or when it was learned under another context (it is dropped then).
  std::optional<geometry::Pose> correction(const std::string& key, std::uint64_t context);

  /// Learns from one alignment at `key` whose first move was the coarse move times `applied`
  /// (identity when none) and after which the camera saw `residual` = cam_T_marker * inverse(goal).
  /// Returns false (and learns nothing) when disabled or the residual is an outlier. An entry of
  /// another context is replaced.
  bool learn(const std::string& key, std::uint64_t context, const geometry::Pose& applied,
             const geometry::Pose& residual);

  void clear() { entries_.clear(); }
  const std::map<std::string, LearnedCorrection>& entries() const { return entries_; }
  void set(const std::string& key, LearnedCorrection c) { entries_[key] = std::move(c); }
  const LearnConfig& config() const { return config_; }

 private:
  LearnConfig config_;
  std::map<std::string, LearnedCorrection> entries_;
};

/// The move between two poses as translation mm and rotation degrees (for limits and reports).
struct MoveSize {
  double mm = 0, deg = 0;
};
MoveSize size_of(const geometry::Pose& p);

}  // namespace parapick::control
