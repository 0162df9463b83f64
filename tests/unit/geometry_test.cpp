#include <gtest/gtest.h>

#include <random>

#include "lib/geometry/hiwin_abc.hpp"
#include "lib/geometry/pose.hpp"

namespace parapick::geometry {
namespace {

TEST(HiwinAbc, IsFixedAxisXyzInDegrees) {
  // R = Rz(C) Ry(B) Rx(A): turning A alone turns about base X.
  const Matrix3d r = rotation_from_abc_deg(30, 0, 0);
  EXPECT_TRUE(r.isApprox(rot_x(deg_to_rad(30)), 1e-12));
  EXPECT_TRUE(
      rotation_from_abc_deg(10, 20, 30)
          .isApprox(rot_z(deg_to_rad(30)) * rot_y(deg_to_rad(20)) * rot_x(deg_to_rad(10)), 1e-12));
}

TEST(HiwinAbc, TopDownToolIsKnownMatrix) {
  // HIWIN.md: a top-down tool is (180, 0, 90): tool z points down (-Z base).
  const Matrix3d r = rotation_from_abc_deg(180, 0, 90);
  EXPECT_NEAR(r.col(2).z(), -1.0, 1e-12);
  EXPECT_NEAR(r.col(0).y(), 1.0, 1e-12);  // tool x along base +Y
}

TEST(HiwinAbc, RoundTripsOverRandomAngles) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> a(-180, 180), b(-89.9, 89.9);
  for (int i = 0; i < 2000; ++i) {
    const double A = a(rng), B = b(rng), C = a(rng);
    const Vector3d abc = abc_deg_from_rotation(rotation_from_abc_deg(A, B, C));
    EXPECT_NEAR(abc.x(), A, 1e-7);
    EXPECT_NEAR(abc.y(), B, 1e-7);
    EXPECT_NEAR(abc.z(), C, 1e-7);
  }
}

class GimbalLock : public ::testing::TestWithParam<double> {};

TEST_P(GimbalLock, RotationRoundTripsAtBPlusMinus90) {
  const double b = GetParam();
  for (double a : {-170.0, -45.0, 0.0, 33.0, 179.0})
    for (double c : {-120.0, 0.0, 15.0, 90.0}) {
      const Matrix3d r = rotation_from_abc_deg(a, b, c);
      const Vector3d abc = abc_deg_from_rotation(r);
      EXPECT_NEAR(abc.y(), b, 1e-6);
      EXPECT_TRUE(rotation_from_abc_deg(abc.x(), abc.y(), abc.z()).isApprox(r, 1e-9))
          << a << " " << b << " " << c;
    }
}

INSTANTIATE_TEST_SUITE_P(B, GimbalLock, ::testing::Values(90.0, -90.0, 89.9999999, -89.9999999));

TEST(HiwinAbc, PoseRoundTrip) {
  const XyzAbc p{412.5, -33.25, 208.0, 179.5, -2.0, 91.0};
  const XyzAbc q = xyzabc_from_pose(pose_from_xyzabc(p));
  EXPECT_NEAR(q.x_mm, p.x_mm, 1e-9);
  EXPECT_NEAR(q.y_mm, p.y_mm, 1e-9);
  EXPECT_NEAR(q.z_mm, p.z_mm, 1e-9);
  EXPECT_NEAR(q.a_deg, p.a_deg, 1e-9);
  EXPECT_NEAR(q.b_deg, p.b_deg, 1e-9);
  EXPECT_NEAR(q.c_deg, p.c_deg, 1e-9);
}

TEST(Pose, FrameNamesComposeLeftToRight) {
  const Pose base_T_tool = make_pose(rot_z(0.3), {400, 0, 300});
  const Pose tool_T_cam = make_pose(rot_x(0.1), {0, 50, 20});
  const Pose cam_T_marker = make_pose(rot_y(-0.2), {5, -3, 250});
  const Pose base_T_marker = base_T_tool * tool_T_cam * cam_T_marker;
  const Vector3d p_marker(10, 20, 0);
  const Vector3d step = base_T_tool * (tool_T_cam * (cam_T_marker * p_marker));
  EXPECT_TRUE((base_T_marker * p_marker).isApprox(step, 1e-12));
}

TEST(Pose, NearestRotationIsARotationAndFixesNoise) {
  Matrix3d m = rot_z(0.4) * rot_x(-0.2);
  m(0, 1) += 0.01;
  m(2, 2) *= 1.02;
  const Matrix3d r = nearest_rotation(m);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
  EXPECT_LT(rotation_angle_between(r, rot_z(0.4) * rot_x(-0.2)), 0.02);
}

TEST(Pose, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(std::numbers::pi), std::numbers::pi, 1e-12);  // (-pi, pi]
  EXPECT_NEAR(wrap_angle(deg_to_rad(100), deg_to_rad(180)), deg_to_rad(-80), 1e-12);
  EXPECT_NEAR(wrap_angle(deg_to_rad(50), deg_to_rad(90)), deg_to_rad(-40), 1e-12);
  EXPECT_NEAR(wrap_angle(deg_to_rad(-45), deg_to_rad(90)), deg_to_rad(45), 1e-12);
}

TEST(Pose, LookAtPointsTheOpticalAxis) {
  const Pose world_T_cam = look_at({0, 0, 300}, {0, 0, 0}, {0, -1, 0});
  EXPECT_TRUE(world_T_cam.linear().col(2).isApprox(Vector3d(0, 0, -1), 1e-12));
  EXPECT_TRUE(world_T_cam.linear().col(1).isApprox(Vector3d(0, -1, 0), 1e-12));
  EXPECT_THROW(look_at({0, 0, 1}, {0, 0, 1}, {0, 1, 0}), std::invalid_argument);
  EXPECT_THROW(look_at({0, 0, 1}, {0, 0, 0}, {0, 0, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace parapick::geometry
