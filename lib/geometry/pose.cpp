#include "lib/geometry/pose.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace parapick::geometry {

Matrix3d rot_x(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Vector3d::UnitX()).matrix();
}
Matrix3d rot_y(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Vector3d::UnitY()).matrix();
}
Matrix3d rot_z(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Vector3d::UnitZ()).matrix();
}

Pose make_pose(const Matrix3d& rotation, const Vector3d& translation_mm) {
  Pose pose = Pose::Identity();
  pose.linear() = rotation;
  pose.translation() = translation_mm;
  return pose;
}

Matrix3d nearest_rotation(const Matrix3d& m) {
  const Eigen::JacobiSVD<Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d d = Matrix3d::Identity();
  // A reflection is not a rotation: flip the weakest direction instead.
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double rotation_angle_between(const Matrix3d& a, const Matrix3d& b) {
  const Eigen::AngleAxisd rel(a.transpose() * b);
  return std::abs(rel.angle());
}

double z_axis_angle_between(const Matrix3d& a, const Matrix3d& b) {
  const double c = std::clamp(a.col(2).dot(b.col(2)), -1.0, 1.0);
  return std::acos(c);
}

double wrap_angle(double angle_rad, double period_rad) {
  const double half = period_rad / 2.0;
  double w = std::fmod(angle_rad + half, period_rad);
  if (w <= 0.0) w += period_rad;
  return w - half;
}

Pose look_at(const Vector3d& eye_mm, const Vector3d& target_mm, const Vector3d& down_hint,
             double roll_rad) {
  const Vector3d forward = target_mm - eye_mm;
  if (forward.norm() < 1e-9) throw std::invalid_argument("look_at: eye and target coincide");
  const Vector3d z = forward.normalized();
  const Vector3d y_raw = down_hint - down_hint.dot(z) * z;
  if (y_raw.norm() < 1e-9) throw std::invalid_argument("look_at: down hint parallel to the view");
  const Vector3d y = y_raw.normalized();
  const Vector3d x = y.cross(z);
  Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return make_pose(r * rot_z(roll_rad), eye_mm);
}

}  // namespace parapick::geometry
