#include "lib/control/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace parapick::control {

using geometry::deg_to_rad;
using geometry::Pose;

std::string_view to_string(Strategy s) {
  return s == Strategy::paper ? "paper" : "fast";
}

std::string_view to_string(GainUnits u) {
  return u == GainUnits::depth_normalised ? "depth_normalised" : "mm_per_px";
}

Pose cam_T_goal(const vision::AlignmentGoal& goal) {
  return geometry::make_pose(geometry::rot_z(goal.angle_rad), {0.0, 0.0, goal.depth_mm});
}

Pose coarse_move(const Pose& cam_T_marker, const Pose& cam_T_goal) {
  return cam_T_marker * cam_T_goal.inverse();
}

RotationGains rotation_gains(const vision::Corners& c, const vision::CameraModel& camera, double k,
                             double goal_angle_rad, double margin_px) {
  const double cs = std::cos(goal_angle_rad), sn = std::sin(goal_angle_rad);
  RotationGains g;
  for (int i = 0; i < 4; ++i) {
    const double u = c[i].x() - camera.u0;
    const double v = c[i].y() - camera.v0;
    const double ut = cs * u + sn * v;  // the point in image axes turned by the goal angle
    const double vt = -sn * u + cs * v;
    g.sum_px2 += (i % 2 == 0 ? 1.0 : -1.0) * ut * vt;
    // d(sum)/d(ut) = +-vt and d(sum)/d(vt) = +-ut: the most `margin_px` per coordinate can change.
    g.margin_px2 += margin_px * (std::abs(ut) + std::abs(vt));
  }
  if (std::abs(g.sum_px2) <= g.margin_px2) return g;
  const double sign = g.sum_px2 > 0 ? 1.0 : -1.0;
  g.k3 = -sign * k;
  g.k4 = -g.k3;
  return g;
}

Pose translate_law(const vision::ImageErrors& e, const PaperGains& g, double depth_mm,
                   const vision::CameraModel* camera) {
  double sx = 1.0, sy = 1.0;  // mm per px of error at which the gain applies
  if (g.units == GainUnits::depth_normalised) {
    if (!camera || !(depth_mm > 0.0))
      throw std::invalid_argument(
          "translate_law: depth_normalised needs the camera and a depth > 0");
    sx = depth_mm / camera->ku;
    sy = depth_mm / camera->kv;
  }
  return geometry::make_pose(Eigen::Matrix3d::Identity(),
                             {g.k1_mm_per_px * e.e1 * sx, g.k2_mm_per_px * e.e2 * sy, 0.0});
}

Pose rotate_law(const vision::ImageErrors& e, const RotationGains& g, double goal_angle_rad) {
  // (e3, e4) is a difference of corner positions, so it turns with the image axes.
  const double cs = std::cos(goal_angle_rad), sn = std::sin(goal_angle_rad);
  const double e3t = cs * e.e3 + sn * e.e4;
  const double e4t = -sn * e.e3 + cs * e.e4;
  const Eigen::Matrix3d turn = geometry::rot_z(goal_angle_rad);
  const Eigen::Matrix3d in_turned =
      geometry::rot_x(deg_to_rad(g.k3 * e3t)) * geometry::rot_y(deg_to_rad(g.k4 * e4t));
  return geometry::make_pose(turn * in_turned * turn.transpose(), Eigen::Vector3d::Zero());
}

PoseResidual residual(const Pose& cam_T_marker, const Pose& cam_T_goal, double symmetry_rad) {
  PoseResidual r;
  const Eigen::Vector3d d = cam_T_marker.translation() - cam_T_goal.translation();
  r.lateral_mm = std::hypot(d.x(), d.y());
  r.depth_mm = d.z();
  r.tilt_deg = geometry::rad_to_deg(
      geometry::z_axis_angle_between(cam_T_marker.linear(), cam_T_goal.linear()));
  const Eigen::Matrix3d rel = cam_T_goal.linear().transpose() * cam_T_marker.linear();
  r.yaw_deg =
      geometry::rad_to_deg(geometry::wrap_angle(std::atan2(rel(1, 0), rel(0, 0)), symmetry_rad));
  return r;
}

Alignment::Alignment(AlignmentConfig config, vision::AlignmentGoal goal, vision::CameraModel camera)
    : config_(std::move(config)),
      goal_(goal),
      camera_(std::move(camera)),
      cam_T_goal_(control::cam_T_goal(goal)) {}

Decision Alignment::fail(AlignState from, std::string reason) {
  state_ = AlignState::failed;
  Decision d;
  d.kind = Decision::Kind::failed;
  d.state = from;
  d.reason = std::move(reason);
  return d;
}

Decision Alignment::move(AlignState from, const Pose& cam_T_camnext) {
  if (moves() >= config_.max_moves)
    return fail(from, "not converged in " + std::to_string(config_.max_moves) + " moves");
  if (from == AlignState::coarse)
    ++moves_coarse_;
  else
    ++moves_fine_;
  if (from == AlignState::fine_translate) ++moves_translate_;
  if (from == AlignState::fine_rotate) ++moves_rotate_;
  looked_again_ = false;
  Decision d;
  d.kind = Decision::Kind::move;
  d.state = from;
  d.cam_T_camnext = cam_T_camnext;
  return d;
}

Decision Alignment::next(const Observation& obs) {
  if (state_ == AlignState::aligned || state_ == AlignState::failed) {
    Decision d;
    d.kind = Decision::Kind::failed;
    d.state = state_;
    d.reason = "alignment already finished";
    return d;
  }
  return config_.strategy == Strategy::paper ? decide_paper(obs) : decide_fast(obs);
}

Decision Alignment::paper_step3(const Observation& obs) {
  // Step 3: the marker is taken to be at the goal but for the remaining turn e5 and depth e6,
  // which the pick motion corrects relative to the end-effector (e5 in degrees, K5 = 1).
  state_ = AlignState::aligned;
  Decision d;
  d.kind = Decision::Kind::aligned;
  d.state = AlignState::aligned;
  const Pose c3 = geometry::make_pose(
      geometry::rot_z(deg_to_rad(config_.gains.k5 * geometry::rad_to_deg(obs.errors.e5))),
      {0.0, 0.0, config_.gains.k6 * obs.errors.e6});
  d.cam_T_marker = c3 * cam_T_goal_;
  return d;
}

Decision Alignment::paper_translate(const Observation& obs) {
  const double depth_mm = obs.errors.e6 + goal_.depth_mm;  // eq. 3
  if (config_.gains.units == GainUnits::depth_normalised && !(depth_mm > 0.0))
    return fail(AlignState::fine_translate,
                fmt::format("eq. 3 gives no depth ({:.1f} mm) to turn the centre error into a move "
                            "(gains.units: depth_normalised)",
                            depth_mm));
  return move(AlignState::fine_translate,
              translate_law(obs.errors, config_.gains, depth_mm, &camera_));
}

Decision Alignment::paper_rotate(const Observation& obs) {
  const RotationGains g =
      rotation_gains(obs.corners_undistorted_px, camera_, config_.gains.k_deg_per_px,
                     goal_.angle_rad, config_.k3_sign_margin_px);
  if (!g.decided())
    return fail(AlignState::fine_rotate,
                fmt::format("the K3 rule cannot tell the turn's sign: the sign sum is {:.0f} px^2, "
                            "within the {:.0f} px^2 that {} px "
                            "of corner error could make (the marker is turned some 45 degrees from "
                            "the goal's {:.1f})",
                            g.sum_px2, g.margin_px2, config_.k3_sign_margin_px,
                            geometry::rad_to_deg(goal_.angle_rad)));
  return move(AlignState::fine_rotate, rotate_law(obs.errors, g, goal_.angle_rad));
}

Decision Alignment::decide_paper(const Observation& obs) {
  const auto& e = obs.errors;
  const bool off_centre = std::max(std::abs(e.e1), std::abs(e.e2)) > config_.epsilon_px;
  const bool tilted = std::max(std::abs(e.e3), std::abs(e.e4)) > config_.delta_px;
  switch (state_) {
    case AlignState::coarse:
      state_ = AlignState::fine_translate;
      return move(AlignState::coarse, coarse_move(obs.cam_T_marker_paper, cam_T_goal_));
    case AlignState::fine_translate:
      if (off_centre) return paper_translate(obs);
      // The printed Step 2.1 says "else if tilted go to Step 3"; the intended branch goes to 2.2.
      if (tilted) {
        state_ = AlignState::fine_rotate;
        return paper_rotate(obs);
      }
      return paper_step3(obs);
    case AlignState::fine_rotate:
      if (tilted) return paper_rotate(obs);
      state_ = AlignState::fine_translate;
      if (off_centre) return paper_translate(obs);
      return paper_step3(obs);
    default:
      break;
  }
  return {};
}

Pose Alignment::coarse_goal() const {
  if (config_.strategy != Strategy::fast || config_.first_move_correction ||
      config_.coarse_turn_deg == 0.0)
    return cam_T_goal_;
  return cam_T_goal_ * geometry::make_pose(geometry::rot_z(deg_to_rad(config_.coarse_turn_deg)),
                                           Eigen::Vector3d::Zero());
}

Decision Alignment::decide_fast(const Observation& obs) {
  if (state_ == AlignState::coarse) {
    state_ = AlignState::fine_pose;
    first_look_ = obs.cam_T_marker;
    const Pose seen =
        config_.refine_look ? config_.refine_look(obs.cam_T_marker) : obs.cam_T_marker;
    const Pose c = coarse_move(seen, coarse_goal());
    if (config_.first_move_correction) applied_correction_ = config_.first_move_correction(c);
    coarse_command_ = applied_correction_ ? c * *applied_correction_ : c;
    return move(AlignState::coarse, *coarse_command_);
  }
  if (moves_fine_ == 0) first_residual_ = coarse_move(obs.cam_T_marker, coarse_goal());
  // The marker's symmetry is already folded into the detector's corner order, so the measured
  // pose is compared with the goal directly.
  const PoseResidual r = residual(obs.cam_T_marker, cam_T_goal_, 2.0 * std::numbers::pi);
  // The residual in tolerances: within them when <= 1 on every axis.
  const double worst =
      std::max({r.lateral_mm / config_.lateral_tol_mm, std::abs(r.depth_mm) / config_.depth_tol_mm,
                r.tilt_deg / config_.angle_tol_deg, std::abs(r.yaw_deg) / config_.angle_tol_deg});
  if (worst > 1.0 && worst <= config_.near_tolerance_band && !looked_again_ &&
      obs.frames < config_.frames_near_tolerance) {
    // Just outside: the move would be about the size of this look's noise. A larger average
    // tells a residual that is there from one that is not, for a few frames' time.
    looked_again_ = true;
    Decision d;
    d.kind = Decision::Kind::look_again;
    d.state = AlignState::fine_pose;
    d.frames = config_.frames_near_tolerance;
    return d;
  }
  if (worst <= 1.0) {
    state_ = AlignState::aligned;
    Decision d;
    d.kind = Decision::Kind::aligned;
    d.state = AlignState::aligned;
    d.cam_T_marker = obs.cam_T_marker;
    return d;
  }
  return move(AlignState::fine_pose, coarse_move(obs.cam_T_marker, cam_T_goal_));
}

}  // namespace parapick::control
