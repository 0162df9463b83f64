#include "lib/geometry/hiwin_abc.hpp"

#include <cmath>

namespace parapick::geometry {

Matrix3d rotation_from_abc_deg(double a_deg, double b_deg, double c_deg) {
  return rot_z(deg_to_rad(c_deg)) * rot_y(deg_to_rad(b_deg)) * rot_x(deg_to_rad(a_deg));
}

Vector3d abc_deg_from_rotation(const Matrix3d& r) {
  // r(2,0) = -sin B; cos B = hypot(r(0,0), r(1,0)) is the stable way to get B near +-90 degrees.
  const double cos_b = std::hypot(r(0, 0), r(1, 0));
  const double b = std::atan2(-r(2, 0), cos_b);
  double a = 0.0;
  double c = 0.0;
  if (cos_b > 1e-9) {
    a = std::atan2(r(2, 1), r(2, 2));
    c = std::atan2(r(1, 0), r(0, 0));
  } else {
    // Gimbal lock: with A = 0 both B = +90 and B = -90 give r(0,1) = -sin C, r(1,1) = cos C.
    c = std::atan2(-r(0, 1), r(1, 1));
  }
  return {rad_to_deg(wrap_angle(a)), rad_to_deg(b), rad_to_deg(wrap_angle(c))};
}

Pose pose_from_xyzabc(const XyzAbc& p) {
  return make_pose(rotation_from_abc_deg(p.a_deg, p.b_deg, p.c_deg), {p.x_mm, p.y_mm, p.z_mm});
}

XyzAbc xyzabc_from_pose(const Pose& pose) {
  const Vector3d abc = abc_deg_from_rotation(pose.linear());
  const Vector3d& t = pose.translation();
  return {t.x(), t.y(), t.z(), abc.x(), abc.y(), abc.z()};
}

}  // namespace parapick::geometry
