// The steady-state correction of `fast` (issue 15): one move per alignment once the cell is known.
//
// The first move of an alignment (the coarse move) is executed through the arm and the hand-eye
// calibration. Commanded as the camera move C (camera frame, from the far look), the camera makes
// C D instead, and the look after it sees the residual (L D)^-1 when the command was C L. D is not
// a constant of the station: the arm's error depends on where the tool goes and the hand-eye error
// enters as a conjugation, H^-1 C H, so both follow the commanded move. With the camera 100 mm off
// the tool's axis a part turned 10 degrees moves the tool 17 mm on an arc, and in the simulated
// cell D then differs by up to half a millimetre between cycles at one station (bench/RESULTS.md,
// "Learned first-move correction"). To first order D is affine in the commanded move:
//
//   d = d_s + B (c - c_s)
//
// with d the move's error and c the commanded move measured from the station's first one (each as
// translation mm and rotation vector degrees), d_s and c_s their means at the station s, and B one
// 6 x 6 map for the cell (the arm's error gradient and the hand-eye error are the cell's, not a
// station's). B is fitted by least squares over every station's last `window` samples, each
// centred on its own station's means, with a ridge that keeps directions the commanded moves never
// varied in (depth, tilt) near zero slope, and is followed beyond the moves it was fitted on by
// no more than as far again as they spread.
// The correction for the next move is L = D^-1 at its predicted d, with all of D's translation and
// `rotation_share` of its rotation as the marker sees them (a look measures where the marker is to
// a few um, its tilt to a few hundredths of a degree). The look pose's measured normal, which the
// first move's tilt inherits, is averaged with the station's earlier looks (refine_look). A
// station's first alignment (no mean yet) is not corrected; from its second one it is, with the
// slopes of all. The look after the move confirms it (aligned in one move) or the usual refinement
// follows.
//
// Corrections are per key (the phase and the station: "pick/part_a"; a place's names the part too:
// "place/slot_a/part_a"), each under the context (calibration and station fingerprint) it was
// learned under; slopes are pooled only over entries of the same calibration. Pure and not
// thread-safe: one table per sequencer; lib/config/corrections_file.hpp keeps it on disk.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lib/geometry/pose.hpp"

namespace parapick::control {

struct LearnConfig {
  /// For strategy fast (paper never learns).
  bool enabled = true;
  int window = 8;                ///< samples kept per station, the oldest leaves first (drift)
  double max_residual_mm = 3.0;  ///< a larger residual after the first move is not learned
  double max_residual_deg = 1.5;
  /// The slopes' ridge in mm^2 (a degree counts as a mm): commanded moves whose deviations from
  /// their stations' means square-sum to much less than this say little about a slope.
  double ridge = 1.0;
  /// How much of the predicted rotation (as the marker sees it) is corrected, 0..1. Its
  /// measurement is about as noisy as the error itself: all of it follows the looks' noise and
  /// tilts the move more than it straightens it; half was best once the slopes were followed
  /// beyond the moves seen (replayed on 60 held-out looks, 0.25, the first choice, left 12 over
  /// the stop tolerance, 0.5 left 4; bench/RESULTS.md). Not a cell-file key.
  double rotation_share = 0.5;
  /// A look whose normal is this far from the station's earlier ones is taken as it is, and not
  /// learned from. Not a cell-file key.
  double max_look_tilt_deg = 1.0;
};

/// A small rigid motion as 6 numbers: translation mm, then rotation vector in degrees.
using MoveVector = std::array<double, 6>;
MoveVector to_move_vector(const geometry::Pose& p);
geometry::Pose from_move_vector(const MoveVector& v);

/// One alignment's first move: what was commanded (C L, camera frame) and the error D of it, and
/// the marker's normal as the look before it measured it (camera frame of the look pose).
struct MoveSample {
  MoveVector commanded{};
  MoveVector error{};
  std::array<double, 3> look_normal{0.0, 0.0, -1.0};
};

struct LearnedCorrection {
  std::vector<MoveSample> samples;  ///< oldest first, at most `window`
  /// What it was learned under (the calibration and the station, as the caller fingerprints them):
  /// a correction is used, and added to, only under the same context; another drops it.
  std::uint64_t context = 0;
  /// The calibration alone: the slopes are pooled over the entries that share it.
  std::uint64_t calibration = 0;
  /// Looks refused in a row for lying otherwise than the samples' (not kept on disk).
  int refused_in_a_row = 0;
};

/// After this many looks in a row that lie otherwise than its samples, a station starts over.
inline constexpr int kRefusalsToStartOver = 3;

class CorrectionTable {
 public:
  explicit CorrectionTable(LearnConfig config = {}) : config_(config) {}

  /// Whether `key` has samples under `context` (an entry of another context is dropped); false
  /// when disabled.
  bool has(const std::string& key, std::uint64_t context);

  /// The marker's pose seen from the look pose, `cam_T_marker`, with its normal averaged with the
  /// normals of the earlier alignments' looks at `key` (the part lies on the same plane and the
  /// look pose is the same, only its place and turn on the plane change): the tilt a look measures
  /// is its least certain part, a tenth of a degree and up to a third at a frontal look, and
  /// it is what the first move's tilt is left with. Unchanged without earlier looks, or when this
  /// look's normal is further than `max_look_tilt_deg` from theirs (the part lies otherwise).
  geometry::Pose refine_look(const std::string& key, std::uint64_t context,
                             const geometry::Pose& cam_T_marker);

  /// The correction L to right-multiply on the commanded first move `cam_T_camnext` at `key`, whose
  /// goal is `cam_T_goal`, or nullopt when has() is false, or when the predicted error exceeds the
  /// learning limits (it is then not a systematic error this table can vouch for).
  std::optional<geometry::Pose> correction(const std::string& key, std::uint64_t context,
                                           std::uint64_t calibration,
                                           const geometry::Pose& cam_T_camnext,
                                           const geometry::Pose& cam_T_goal);

  /// Learns from one alignment at `key` whose look pose saw the marker at `look` (as measured,
  /// before refine_look), whose first move was commanded as `commanded` (the coarse move times
  /// `applied`, identity when none) and after which the camera saw `residual` =
  /// cam_T_marker * inverse(goal). Returns false (and learns nothing) when disabled, when an input
  /// is not finite, when the residual is an outlier, or when the look's normal lies further than
  /// `max_look_tilt_deg` from the samples' (the part lay otherwise), unless that is the
  /// kRefusalsToStartOver-th such look in a row: the station's samples are then dropped and this
  /// one starts them afresh. An entry of another context is replaced.
  bool learn(const std::string& key, std::uint64_t context, std::uint64_t calibration,
             const geometry::Pose& look, const geometry::Pose& commanded,
             const geometry::Pose& applied, const geometry::Pose& residual);

  void clear() { entries_.clear(); }
  const std::map<std::string, LearnedCorrection>& entries() const { return entries_; }
  /// Puts an entry (as read from disk), keeping its newest `window` samples.
  void set(const std::string& key, LearnedCorrection c);
  const LearnConfig& config() const { return config_; }

 private:
  void keep_window(LearnedCorrection& e) const;  ///< drops all but the newest `window` samples

  LearnConfig config_;
  std::map<std::string, LearnedCorrection> entries_;
};

/// The move between two poses as translation mm and rotation degrees (for limits and reports).
struct MoveSize {
  double mm = 0, deg = 0;
};
MoveSize size_of(const geometry::Pose& p);

}  // namespace parapick::control
