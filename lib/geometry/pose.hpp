// Poses and frames on Eigen.
//
// Naming: `A_T_B` is the pose of frame B expressed in frame A, so that
// `base_T_marker = base_T_tool * tool_T_cam * cam_T_marker` reads left to right. Translations are
// in millimetres, angles in radians, everywhere inside parapick. All functions are pure and
// thread-safe.
#pragma once

#include <Eigen/Geometry>
#include <numbers>

namespace parapick::geometry {

using Pose = Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double deg_to_rad(double deg) {
  return deg * std::numbers::pi / 180.0;
}
constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

/// Basic rotations about the x, y and z axes (right-handed, angle in radians).
Matrix3d rot_x(double angle_rad);
Matrix3d rot_y(double angle_rad);
Matrix3d rot_z(double angle_rad);

/// A rigid transform from a rotation and a translation in mm. `rotation` must be orthonormal.
Pose make_pose(const Matrix3d& rotation, const Vector3d& translation_mm);

/// The rotation nearest to `m` in the Frobenius norm (SVD projection onto SO(3)).
Matrix3d nearest_rotation(const Matrix3d& m);

/// Angle of the relative rotation between `a` and `b`, in [0, pi] radians.
double rotation_angle_between(const Matrix3d& a, const Matrix3d& b);

/// Angle between the z axes of two rotations (the "tilt" difference), in [0, pi] radians.
double z_axis_angle_between(const Matrix3d& a, const Matrix3d& b);

/// Wraps `angle_rad` into (-period/2, period/2]. `period_rad` must be > 0.
double wrap_angle(double angle_rad, double period_rad = 2.0 * std::numbers::pi);

/// The pose of a camera at `eye_mm` whose optical axis (+z) points at `target_mm`, expressed in
/// the frame both points are given in. The image's "down" (+y) is taken as close as possible to
/// `down_hint` (which must not be parallel to the optical axis); `roll_rad` then turns the camera
/// about its optical axis. Throws std::invalid_argument when eye == target or the hint is parallel.
Pose look_at(const Vector3d& eye_mm, const Vector3d& target_mm, const Vector3d& down_hint,
             double roll_rad = 0.0);

}  // namespace parapick::geometry
