#include <gtest/gtest.h>

#include <random>

#include "lib/vision/marker_pose.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

using geometry::deg_to_rad;
using geometry::Pose;

// Exact undistorted image corners of a spec seen from cam_T_marker.
Corners project_exact(const MarkerSpec& spec, const Pose& cam_T_marker, const CameraModel& cam) {
  Corners c;
  const Eigen::Matrix3d a = cam.intrinsic_matrix();
  for (int i = 0; i < 4; ++i)
    c[i] = (a * (cam_T_marker * Eigen::Vector3d(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0)))
               .hnormalized();
  return c;
}

Pose view(double tilt_deg, double yaw_deg, double depth) {
  return geometry::make_pose(
      geometry::rot_z(deg_to_rad(yaw_deg)) * geometry::rot_x(deg_to_rad(tilt_deg)),
      {12, -7, depth});
}

TEST(Homography, MapsTheFourCornersExactly) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::skewed_spec();
  const Corners img = project_exact(s, view(30, 40, 300), cam);
  const Eigen::Matrix3d h = homography_from_corners(s.corners_mm, img);
  for (int i = 0; i < 4; ++i)
    EXPECT_LT(((h * s.corners_mm[i].homogeneous()).hnormalized() - img[i]).norm(), 1e-9);
  EXPECT_LT(shape_residual(h, cam.intrinsic_matrix()), 1e-9);
}

TEST(Homography, ShapeResidualRejectsAWrongCyclicOrder) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::rectangle_spec();
  const Corners img = project_exact(s, view(20, 10, 250), cam);
  const Corners shifted{img[1], img[2], img[3], img[0]};
  EXPECT_GT(shape_residual(homography_from_corners(s.corners_mm, shifted), cam.intrinsic_matrix()),
            0.5);
  const Corners half_turn{img[2], img[3], img[0],
                          img[1]};  // 180 degrees: equivalent for a rectangle
  EXPECT_LT(
      shape_residual(homography_from_corners(s.corners_mm, half_turn), cam.intrinsic_matrix()),
      1e-9);
}

class PoseMethods : public ::testing::TestWithParam<PoseMethod> {};

TEST_P(PoseMethods, RecoverExactPoseFromExactCorners) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::square_spec();
  for (double tilt : {0.0, 15.0, 45.0})
    for (double yaw : {-170.0, 0.0, 33.0}) {
      const Pose truth = view(tilt, yaw, 280);
      const Pose est = estimate_pose(project_exact(s, truth, cam), s, cam, GetParam());
      EXPECT_LT(geometry::rotation_angle_between(est.linear(), truth.linear()), 1e-6)
          << tilt << " " << yaw;
      EXPECT_LT((est.translation() - truth.translation()).norm(), 1e-6);
    }
}

INSTANTIATE_TEST_SUITE_P(All, PoseMethods,
                         ::testing::Values(PoseMethod::paper, PoseMethod::svd, PoseMethod::ippe),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

// Exact corners are a view of the marker; one corner moved by a pixel is not, by tenths of one.
TEST(Reprojection, IsNilForAViewOfTheMarkerAndTenthsOfAPixelForACornerMovedByOne) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::square_spec();
  for (double tilt : {0.0, 30.0}) {
    Corners c = project_exact(s, view(tilt, 20.0, 250), cam);
    EXPECT_LT(reprojection_rms_px(c, s, cam), 1e-6) << tilt;
    c[2] += Eigen::Vector2d(0.8, -0.6);
    EXPECT_GT(reprojection_rms_px(c, s, cam), 0.2) << tilt;
    EXPECT_LT(reprojection_rms_px(c, s, cam), 1.0) << tilt;
  }
}

TEST(PoseMethods, IppeIsNoWorseThanThePaperUnderNoise) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::square_spec();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  double paper = 0, ippe = 0;
  for (int i = 0; i < 300; ++i) {
    const Pose truth = view(10 + (i % 30), i * 7.0, 250);
    Corners c = project_exact(s, truth, cam);
    for (auto& p : c) p += Eigen::Vector2d(noise(rng), noise(rng));
    paper += geometry::rotation_angle_between(estimate_pose(c, s, cam, PoseMethod::paper).linear(),
                                              truth.linear());
    ippe += geometry::rotation_angle_between(estimate_pose(c, s, cam, PoseMethod::ippe).linear(),
                                             truth.linear());
  }
  EXPECT_LT(ippe, paper);
}

TEST(DepthFromArea, IsExactForAnAffineView) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::skewed_spec();
  // Parallel to the image plane: exact at any position in the image (eq. 3).
  for (double depth : {150.0, 200.0, 437.5}) {
    const Pose p = geometry::make_pose(geometry::rot_z(0.7), {30, -20, depth});
    EXPECT_NEAR(depth_from_area_mm(project_exact(s, p, cam), s, cam), depth, 1e-3 * depth * 0.01);
  }
  // Tilted: no longer exact, which is why the paper only trusts it after e3 = e4 = 0.
  EXPECT_GT(std::abs(depth_from_area_mm(project_exact(s, view(40, 0, 250), cam), s, cam) - 250),
            1.0);
}

TEST(ImageErrors, AreZeroInTheGoalView) {
  CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::rectangle_spec();
  const AlignmentGoal goal{deg_to_rad(0), 200};
  // Goal view: the marker centred on the principal point, upright, at h_g.
  const Corners c =
      project_exact(s, geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, 200}), cam);
  const ImageErrors e = image_errors(c, s, cam, goal);
  EXPECT_NEAR(e.e1, 0, 1e-9);
  EXPECT_NEAR(e.e2, 0, 1e-9);
  EXPECT_NEAR(e.e3, 0, 1e-9);
  EXPECT_NEAR(e.e4, 0, 1e-9);
  EXPECT_NEAR(e.e5, 0, 1e-12);
  EXPECT_NEAR(e.e6, 0, 1e-9);
}

TEST(ImageErrors, FollowTheirDefinitions) {
  const CameraModel cam = testing::paper_camera(false);
  const MarkerSpec s = testing::rectangle_spec();
  const Corners c{Eigen::Vector2d(100, 200), Eigen::Vector2d(300, 210), Eigen::Vector2d(310, 330),
                  Eigen::Vector2d(95, 300)};
  const ImageErrors e = image_errors(c, s, cam, {0.0, 250});
  EXPECT_NEAR(e.e1, (100 + 300 + 310 + 95) / 4.0 - cam.u0, 1e-12);
  EXPECT_NEAR(e.e2, (200 + 210 + 330 + 300) / 4.0 - cam.v0, 1e-12);
  EXPECT_NEAR(e.e3, 100 - 300 + 310 - 95, 1e-12);
  EXPECT_NEAR(e.e4, 200 - 210 + 330 - 300, 1e-12);
  EXPECT_NEAR(e.e5, std::atan2(10.0, 200.0), 1e-12);
}

TEST(ImageErrors, E5WrapsBySymmetry) {
  const CameraModel cam = testing::paper_camera(false);
  auto e5_for = [&](const MarkerSpec& s, double yaw_deg) {
    const Corners c = project_exact(
        s, geometry::make_pose(geometry::rot_z(deg_to_rad(yaw_deg)), {0, 0, 250}), cam);
    return geometry::rad_to_deg(image_errors(c, s, cam, {0.0, 250}).e5);
  };
  // ku != kv makes the image angle differ from the turn by a few thousandths of a degree.
  EXPECT_NEAR(e5_for(testing::square_spec(), 80), -10, 0.01);      // 90 degree symmetry
  EXPECT_NEAR(e5_for(testing::rectangle_spec(), 170), -10, 0.01);  // 180
  EXPECT_NEAR(e5_for(testing::keyed_spec(), 170), 170, 0.01);      // 360
}

}  // namespace
}  // namespace parapick::vision
