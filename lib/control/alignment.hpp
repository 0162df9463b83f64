// Camera alignment: the coarse-to-fine look-and-move control of the paper's Section 3.
//
// Alignment is pure: it is fed one observation of the marker per robot stop and answers with the
// next camera move (in the current camera frame), "aligned", or a failure. The sequencer turns
// camera moves into tool moves through tool_T_cam and runs them.
//
// Strategy `paper` (Section 3.3, with the Step 2.1 branch as intended — DESIGN.md):
//
//        observation at the look pose
//                  |
//             [coarse]  eq. 7: cam_T_cam' = cam_T_marker (eq. 4-6) * inverse(cam_T_goal)
//                  |
//                  v
//        +--> [2.1 translate] --- max(|e1|,|e2|) > eps ------> move (K1 e1, K2 e2, 0); stay
//        |         |
//        |         +-- else max(|e3|,|e4|) > delta ----------> [2.2 rotate]
//        |         |                                             | Rx(K3 e3) Ry(K4 e4) while
//        |         |                                             | max(|e3|,|e4|) > delta
//        +---------|---------------------- else ------------------'
//                  |
//          else (both within) --> [aligned]: Step 3's Rz(K5 e5), dz = K6 e6 are returned as the
//                                  marker's pose in the camera for the grasp, not moved here.
//
// K3 = -sgn(u1v1 - u2v2 + u3v3 - u4v4) K (u, v relative to the principal point), K4 = -K3.
// Gains: K1, K2 in mm per px by default (PaperGains::units says how they are read; the paper gives
// no units), K in degrees per px, K5 in degrees per degree, K6 in mm per mm. Rotations are about
// the camera's origin, as published.
//
// Step 2.2 at any goal angle (ours; the paper's goal is upright): e3, e4, the sign sum and the
// Rx/Ry command are taken in image axes turned by the goal angle theta_g, so the law sees the
// marker as the paper did at 0 degrees. In raw image axes the sum of a rectangle turned 45
// degrees is zero and its sign is noise: the loop needed 24 moves at 30 degrees and diverged from
// 40. A sum within what one pixel of corner error could change (k3_sign_margin_px) leaves the
// sign undecided: the alignment fails (`not_converged`, with that reason), it never makes null
// moves. With the marker at the goal's turn the sum is the marker's area term and far from zero;
// it is undecided only when the marker's turn is some 45 degrees from the goal's.
//
// Strategy `fast` (ours): the coarse move from the IPPE pose (aimed at the goal turned by
// coarse_turn_deg, see there), then full 6-DOF corrections
// cam_T_cam' = cam_T_marker * inverse(cam_T_goal) from the measured pose until the measured
// residual is inside the tolerances — each correction removes all but the robot's and the hand-eye
// calibration's relative error (~1 %), so one or two suffice.
// Near the goal one look's noise is about as large as the tolerances (tilt above all: a frontal
// marker's tilt is the least-determined part of its pose), so a stop whose residual is just
// outside them would often move to chase noise. Such a stop is looked at again with more frames
// (`frames_near_tolerance`; Decision::Kind::look_again), and decided on the larger average.
//
// Every strategy stops with `not_converged` after max_moves moves (coarse included).
// Not thread-safe: one Alignment per alignment.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "lib/control/align_state.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::control {

enum class Strategy { paper, fast };
std::string_view to_string(Strategy s);

/// How K1 and K2 are read. The paper gives K1..K4 without units (only K5 = K6 = 1, because e5 is
/// in degrees and e6 in mm), so both readings are interpretations:
/// - mm_per_px: the move is K1 e1 mm (0.2463 mm per px of centre error, at any depth);
/// - depth_normalised: K1 is a dimensionless fraction of the error removed per move, the pixel
///   error turned into mm at the depth eq. 3 estimates: the move is K1 e1 Z/ku (Z = e6 + the
///   goal's depth). With 0.2463 each move removes about a quarter of the error.
enum class GainUnits { mm_per_px, depth_normalised };
std::string_view to_string(GainUnits u);

struct PaperGains {  // Table 2 of the paper
  GainUnits units = GainUnits::mm_per_px;
  double k1_mm_per_px = 0.2463;  ///< depth_normalised: dimensionless
  double k2_mm_per_px = 0.2463;
  double k_deg_per_px = 0.3175;  ///< |K3| = |K4|; signs from the K3 rule
  double k5 = 1.0;
  double k6 = 1.0;
};

struct AlignmentConfig {
  Strategy strategy = Strategy::fast;
  PaperGains gains;
  double epsilon_px = 4.0;  ///< Step 2.1 threshold on e1, e2
  double delta_px = 2.0;    ///< Step 2.2 threshold on e3, e4
  /// Step 2.2: the K3 sign is undecided when the sign sum is within what this much error in every
  /// corner coordinate could change (px); see the header comment. Not a cell-file key.
  double k3_sign_margin_px = 1.0;
  // fast: tolerances on the measured residual
  double lateral_tol_mm = 0.08;
  double depth_tol_mm = 0.15;
  double angle_tol_deg = 0.08;
  int max_moves = 20;  ///< coarse included
  /// fast: frames in all to average at a stop (after the coarse move or later) whose measured
  /// residual is outside the tolerances by at most `near_tolerance_band` times each; such a stop
  /// asks once for a second look (Decision::Kind::look_again) before moving. 0, or no more frames
  /// than the stop already has: never. Frames cost time, not moves.
  int frames_near_tolerance = 0;
  /// fast: the band above, as a multiple of each tolerance (> 1). Not a cell-file key.
  double near_tolerance_band = 3.0;
  /// fast: the coarse move aims at the goal turned by this much about the marker's normal, so that
  /// the look after it (whose measured pose commands the second move) does not see the marker
  /// within a few tenths of a degree of the goal's turn. There a side crosses a fraction of a
  /// pixel row or column along its length, and the edges' MJPG bias (which depends on where an
  /// edge lies in its pixel and its 8 x 8 block) changes along it and tilts the fitted line; along
  /// the grid (the goal itself) the bias is the same all along, across a few pixels it averages
  /// out. Near frontal the sides' slopes are the tilt: measured at a 0.1-0.2 degree turn, 0.07
  /// degrees RMS of tilt error, at 0 or 0.5 degrees and more 0.02-0.04 (bench/RESULTS.md, "The
  /// look after the coarse move"). The second move turns back; a larger turn costs accuracy there
  /// (the hand-eye error turns a 1.5 degree turn into some 0.05 mm of lateral error). 0: eq. 7 as
  /// is. Not applied with a learned correction, whose aim is a coarse move that lands within the
  /// tolerances. Not a cell-file key.
  double coarse_turn_deg = 0.75;
  /// fast: the learned correction of this station's first move (learned_correction.hpp): given
  /// the coarse move eq. 7 asks for, the L it is commanded times, or nullopt for none. Set (even
  /// when it may answer nullopt), the coarse move aims at the goal itself. Not used by paper.
  std::function<std::optional<geometry::Pose>(const geometry::Pose& cam_T_camnext)>
      first_move_correction;
  /// fast, with first_move_correction: the look pose's measured marker pose as the station's
  /// earlier looks refine it (CorrectionTable::refine_look); the coarse move aims from it.
  std::function<geometry::Pose(const geometry::Pose& cam_T_marker)> refine_look;
};

// AlignState, the steps as the event log names them: align_state.hpp.

/// What the camera sees of the marker at one robot stop.
struct Observation {
  vision::Corners corners_undistorted_px;  ///< the mean of `frames` frames' corners
  int frames = 1;
  vision::ImageErrors errors;
  geometry::Pose cam_T_marker = geometry::Pose::Identity();        ///< IPPE
  geometry::Pose cam_T_marker_paper = geometry::Pose::Identity();  ///< eq. 4-6
};

struct Decision {
  /// look_again (fast only): stay, average `frames` frames in all at this stop (those seen
  /// included) and call next() again with that observation; asked at most once per stop.
  enum class Kind { move, look_again, aligned, failed };
  Kind kind = Kind::failed;
  AlignState state = AlignState::failed;  ///< the step that decided
  /// move: the camera's next pose in the current camera frame.
  geometry::Pose cam_T_camnext = geometry::Pose::Identity();
  /// aligned: where the controller believes the marker is in the current camera frame; the grasp
  /// (or release) is computed from it. paper: Step 3's e5/e6 correction applied to the goal; fast:
  /// the measured pose.
  geometry::Pose cam_T_marker = geometry::Pose::Identity();
  std::string reason;  ///< failed: why
  int frames = 0;      ///< look_again: frames wanted in all
};

/// The goal pose of the marker in the camera frame: Rz(theta_g), t = (0, 0, h_g).
geometry::Pose cam_T_goal(const vision::AlignmentGoal& goal);

/// Eq. 7: the camera move that brings the marker from cam_T_marker to the goal.
geometry::Pose coarse_move(const geometry::Pose& cam_T_marker, const geometry::Pose& cam_T_goal);

/// The K3 rule in image axes turned by `goal_angle_rad`: K3 = -sgn(S) * k, K4 = -K3, with S the
/// alternating sum of u_i v_i about the principal point in those axes. `sum_px2` is S and
/// `margin_px2` what an error of `margin_px` in every corner coordinate could change it by; when
/// |S| <= margin the sign is undecided and k3 = k4 = 0.
struct RotationGains {
  double k3 = 0, k4 = 0;
  double sum_px2 = 0, margin_px2 = 0;
  bool decided() const { return k3 != 0.0; }
};
RotationGains rotation_gains(const vision::Corners& undistorted_px,
                             const vision::CameraModel& camera, double k,
                             double goal_angle_rad = 0.0, double margin_px = 0.0);

/// Eq. 9 and 10 as camera moves. rotate_law takes e3, e4 in the axes turned by `goal_angle_rad`
/// and turns the Rx(K3 e3') Ry(K4 e4') command back to the camera's axes.
/// `depth_mm` is the eq. 3 depth, used only by GainUnits::depth_normalised; `camera` gives ku, kv.
/// depth_normalised without a camera or with depth_mm <= 0 throws std::invalid_argument.
geometry::Pose translate_law(const vision::ImageErrors& e, const PaperGains& g,
                             double depth_mm = 0.0, const vision::CameraModel* camera = nullptr);
geometry::Pose rotate_law(const vision::ImageErrors& e, const RotationGains& g,
                          double goal_angle_rad = 0.0);

class Alignment {
 public:
  Alignment(AlignmentConfig config, vision::AlignmentGoal goal, vision::CameraModel camera);

  /// The next decision given the marker as seen now (after the last move, or at the look pose).
  Decision next(const Observation& obs);

  AlignState state() const { return state_; }
  int moves_coarse() const { return moves_coarse_; }
  int moves_fine() const { return moves_fine_; }
  /// Of the fine moves, the paper's Step 2.1 translations and Step 2.2 rotations (fast: 0 and 0,
  /// its fine moves are whole-pose corrections).
  int moves_translate() const { return moves_translate_; }
  int moves_rotate() const { return moves_rotate_; }
  int moves() const { return moves_coarse_ + moves_fine_; }
  const geometry::Pose& goal_pose() const { return cam_T_goal_; }
  /// Where the coarse move aims: the goal, turned by coarse_turn_deg about the marker's normal
  /// (fast without a learned correction), else the goal.
  geometry::Pose coarse_goal() const;
  /// fast: what the look after the coarse move measured, cam_T_marker * inverse(goal) (what the
  /// learned correction learns from); nullopt before that look, and for paper.
  /// (With coarse_turn_deg the coarse move's aim is coarse_goal(), and the residual is against it.)
  const std::optional<geometry::Pose>& first_residual() const { return first_residual_; }
  /// The correction the coarse move was commanded with; nullopt before it, or when none was.
  const std::optional<geometry::Pose>& applied_correction() const { return applied_correction_; }
  /// fast: the marker's pose the first look measured (before refine_look); nullopt before it.
  const std::optional<geometry::Pose>& first_look() const { return first_look_; }
  /// The coarse move as commanded (eq. 7 times the applied correction); nullopt before it.
  const std::optional<geometry::Pose>& coarse_command() const { return coarse_command_; }

 private:
  Decision move(AlignState from, const geometry::Pose& cam_T_camnext);
  /// Ends the alignment: state failed, the decision names the step and the reason.
  Decision fail(AlignState from, std::string reason);
  Decision decide_paper(const Observation& obs);
  Decision decide_fast(const Observation& obs);
  Decision paper_step3(const Observation& obs);
  Decision paper_rotate(const Observation& obs);
  Decision paper_translate(const Observation& obs);

  AlignmentConfig config_;
  vision::AlignmentGoal goal_;
  vision::CameraModel camera_;
  geometry::Pose cam_T_goal_;
  AlignState state_ = AlignState::coarse;
  int moves_coarse_ = 0;
  int moves_fine_ = 0;
  int moves_translate_ = 0;
  int moves_rotate_ = 0;
  bool looked_again_ = false;  ///< at this stop
  std::optional<geometry::Pose> first_residual_;
  std::optional<geometry::Pose> applied_correction_, coarse_command_, first_look_;
};

/// The residual of a marker pose against the goal: lateral and depth mm, tilt and yaw degrees
/// (yaw wrapped by `symmetry_rad`). Used for the fast strategy's stop test and the truth reports.
struct PoseResidual {
  double lateral_mm = 0, depth_mm = 0, tilt_deg = 0, yaw_deg = 0;
};
PoseResidual residual(const geometry::Pose& cam_T_marker, const geometry::Pose& cam_T_goal,
                      double symmetry_rad);

}  // namespace parapick::control
