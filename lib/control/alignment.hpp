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
// Gains follow the paper's units: K1, K2 in mm per px, K and K5 in degrees per px and per degree,
// K6 in mm per mm. Rotations are about the camera's origin, as published.
//
// Strategy `fast` (ours): the coarse move from the IPPE pose, then full 6-DOF corrections
// cam_T_cam' = cam_T_marker * inverse(cam_T_goal) from the measured pose until the measured residual
// is inside the tolerances — each correction removes all but the robot's and the hand-eye
// calibration's relative error (~1 %), so one or two suffice.
//
// Every strategy stops with `not_converged` after max_moves moves (coarse included).
// Not thread-safe: one Alignment per alignment.
#pragma once

#include <string>
#include <string_view>

#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::control {

enum class Strategy { paper, fast };
std::string_view to_string(Strategy s);

struct PaperGains {  // Table 2 of the paper
  double k1_mm_per_px = 0.2463;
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
  // fast: tolerances on the measured residual
  double lateral_tol_mm = 0.08;
  double depth_tol_mm = 0.15;
  double angle_tol_deg = 0.08;
  int max_moves = 20;  ///< coarse included
};

enum class AlignState { coarse, translate, rotate, refine, aligned, failed };
std::string_view to_string(AlignState s);

/// What the camera sees of the marker at one robot stop.
struct Observation {
  vision::Corners corners_undistorted_px;
  vision::ImageErrors errors;
  geometry::Pose cam_T_marker = geometry::Pose::Identity();        ///< IPPE
  geometry::Pose cam_T_marker_paper = geometry::Pose::Identity();  ///< eq. 4-6
};

struct Decision {
  enum class Kind { move, aligned, failed };
  Kind kind = Kind::failed;
  AlignState state = AlignState::failed;  ///< the step that decided
  /// move: the camera's next pose in the current camera frame.
  geometry::Pose cam_T_camnext = geometry::Pose::Identity();
  /// aligned: where the controller believes the marker is in the current camera frame; the grasp
  /// (or release) is computed from it. paper: Step 3's e5/e6 correction applied to the goal; fast:
  /// the measured pose.
  geometry::Pose cam_T_marker = geometry::Pose::Identity();
  std::string reason;  ///< failed: why
};

/// The goal pose of the marker in the camera frame: Rz(theta_g), t = (0, 0, h_g).
geometry::Pose cam_T_goal(const vision::AlignmentGoal& goal);

/// Eq. 7: the camera move that brings the marker from cam_T_marker to the goal.
geometry::Pose coarse_move(const geometry::Pose& cam_T_marker, const geometry::Pose& cam_T_goal);

/// The K3 rule: K3 = -sgn(sum of alternating u_i v_i about the principal point) * k, K4 = -K3.
struct RotationGains {
  double k3 = 0, k4 = 0;
};
RotationGains rotation_gains(const vision::Corners& undistorted_px, const vision::CameraModel& camera, double k);

/// Eq. 9 and 10 as camera moves.
geometry::Pose translate_law(const vision::ImageErrors& e, const PaperGains& g);
geometry::Pose rotate_law(const vision::ImageErrors& e, const RotationGains& g);

class Alignment {
 public:
  Alignment(AlignmentConfig config, vision::AlignmentGoal goal, vision::CameraModel camera);

  /// The next decision given the marker as seen now (after the last move, or at the look pose).
  Decision next(const Observation& obs);

  AlignState state() const { return state_; }
  int moves_coarse() const { return moves_coarse_; }
  int moves_fine() const { return moves_fine_; }
  int moves() const { return moves_coarse_ + moves_fine_; }
  const geometry::Pose& goal_pose() const { return cam_T_goal_; }

 private:
  Decision move(AlignState from, const geometry::Pose& cam_T_camnext);
  Decision decide_paper(const Observation& obs);
  Decision decide_fast(const Observation& obs);
  Decision paper_step3(const Observation& obs);

  AlignmentConfig config_;
  vision::AlignmentGoal goal_;
  vision::CameraModel camera_;
  geometry::Pose cam_T_goal_;
  AlignState state_ = AlignState::coarse;
  int moves_coarse_ = 0;
  int moves_fine_ = 0;
};

/// The residual of a marker pose against the goal: lateral and depth mm, tilt and yaw degrees
/// (yaw wrapped by `symmetry_rad`). Used for the fast strategy's stop test and the truth reports.
struct PoseResidual {
  double lateral_mm = 0, depth_mm = 0, tilt_deg = 0, yaw_deg = 0;
};
PoseResidual residual(const geometry::Pose& cam_T_marker, const geometry::Pose& cam_T_goal, double symmetry_rad);

}  // namespace parapick::control
