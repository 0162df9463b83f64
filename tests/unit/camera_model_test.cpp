#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "lib/vision/camera_model.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

TEST(CameraModel, DefaultsAreThePapersTable1) {
  const CameraModel c;
  EXPECT_EQ(c.width_px, 720);
  EXPECT_EQ(c.height_px, 1280);
  EXPECT_DOUBLE_EQ(c.ku, 985.03);
  EXPECT_DOUBLE_EQ(c.kv, 984.62);
  EXPECT_DOUBLE_EQ(c.u0, 378.33);
  EXPECT_DOUBLE_EQ(c.v0, 619.76);
  EXPECT_TRUE(c.problems().empty());
}

TEST(CameraModel, ProjectsLikeOpenCV) {
  CameraModel c = testing::paper_camera();
  c.distortion = {-0.08, 0.11, 0.0012, -0.0008, -0.02};  // skew stays 0: projectPoints ignores it
  const cv::Matx33d k(c.ku, c.gamma, c.u0, 0, c.kv, c.v0, 0, 0, 1);
  std::vector<cv::Point3d> pts;
  for (double x = -150; x <= 150; x += 50)
    for (double y = -250; y <= 250; y += 50) pts.emplace_back(x, y, 300);
  std::vector<cv::Point2d> cvpx;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, c.distortion, cvpx);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d p = c.project({pts[i].x, pts[i].y, pts[i].z});
    EXPECT_NEAR(p.x(), cvpx[i].x, 1e-9);
    EXPECT_NEAR(p.y(), cvpx[i].y, 1e-9);
  }
}

TEST(CameraModel, SkewFollowsThePapersIntrinsicMatrix) {
  CameraModel c = testing::paper_camera(false);
  c.gamma = 2.5;
  const Eigen::Vector3d p(30, -40, 250);
  const Eigen::Vector3d h = c.intrinsic_matrix() * p;
  EXPECT_LT((c.project(p) - h.hnormalized()).norm(), 1e-12);
  EXPECT_NEAR(c.project(p).x(), c.ku * 30 / 250 + 2.5 * -40 / 250 + c.u0, 1e-12);
  c.distortion = {-0.06, 0.09, 0.001, 0.0, 0.0};
  const Eigen::Vector2d raw(100.25, 1000.75);
  EXPECT_LT((c.distort(c.undistort(raw)) - raw).norm(), 1e-8);
}

TEST(CameraModel, UndistortInvertsDistortEverywhereInTheImage) {
  const CameraModel c = testing::paper_camera();
  double worst = 0;
  for (double u = 0; u <= c.width_px; u += 30)
    for (double v = 0; v <= c.height_px; v += 30) {
      const Eigen::Vector2d raw(u, v);
      worst = std::max(worst, (c.distort(c.undistort(raw)) - raw).norm());
    }
  EXPECT_LT(worst, 1e-8);
}

TEST(CameraModel, NoDistortionIsIdentity) {
  const CameraModel c = testing::paper_camera(false);
  EXPECT_FALSE(c.has_distortion());
  EXPECT_EQ(c.undistort({12.25, 700.5}), Eigen::Vector2d(12.25, 700.5));
}

TEST(CameraModel, ReportsProblems) {
  CameraModel c;
  c.ku = -3;
  c.distortion = {0.1, 0.2, 0.3};
  const auto p = c.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("intrinsics.ku: -3"), std::string::npos);
  EXPECT_NE(p[1].find("3 coefficients"), std::string::npos);
}

}  // namespace
}  // namespace parapick::vision
