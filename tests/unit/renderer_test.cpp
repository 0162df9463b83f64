// The synthetic camera: its truth and its anti-aliasing are what every accuracy figure rests on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "lib/sim/renderer.hpp"
#include "tests/support/views.hpp"

namespace parapick::sim {
namespace {

using geometry::make_pose;

// An even grey table filling the view: no texture, no patches.
Scene plain_table(double level) {
  Scene scene;
  scene.table.texture_amplitude = 0;
  scene.table.colour_bgr = {level, level, level};
  return scene;
}

TEST(Renderer, TruthIsTheProjectionOfTheMarkersCorners) {
  const auto cam = testing::paper_camera();
  const Renderer r(cam, 4);
  const auto spec = testing::skewed_spec();
  testing::ViewParams v;
  v.tilt_deg = 30;
  v.yaw_deg = 50;
  const auto world_T_cam = testing::view_pose(v, cam);
  const Rendered out = r.render(testing::single_marker_scene(spec), world_T_cam, ImageEffects{});
  ASSERT_EQ(out.markers.size(), 1u);
  const auto& t = out.markers[0];
  EXPECT_EQ(t.name, "skewed");
  EXPECT_TRUE(t.in_view);
  EXPECT_TRUE(t.cam_T_marker.isApprox(world_T_cam.inverse(), 1e-12));
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p =
        t.cam_T_marker * Eigen::Vector3d(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0);
    EXPECT_LT((t.corners_px[i] - cam.project(p)).norm(), 1e-9);
  }
  EXPECT_EQ(out.bgr.type(), CV_8UC3);
  EXPECT_EQ(out.bgr.cols, 720);
  EXPECT_EQ(out.bgr.rows, 1280);
}

TEST(Renderer, EdgesAreAntiAliasedWithoutBias) {
  // A black square on a white table, no lens, blur or noise: every pixel is the covered area, so
  // the sum across an edge gives its sub-pixel position.
  // In light: through the camera's response, decoded, the grey levels are the covered area again.
  for (const auto response : {vision::Response::linear(), vision::Response::srgb()}) {
    SCOPED_TRACE(response.describe());
    auto cam = testing::paper_camera(false);
    cam.response = response;
    const Renderer r(cam, 16);
    Scene scene;
    scene.table.colour_bgr = {250, 250, 250};
    scene.table.texture_amplitude = 0;
    Patch p;
    p.is_marker = true;
    p.name = "m";
    p.polygon_mm = {{-30, -30}, {30, -30}, {30, 30}, {-30, 30}};
    p.colour_bgr = {0, 0, 0};
    scene.patches.push_back(p);
    for (double shift_px : {0.0, 0.137, 0.5, 0.81}) {
      // Slide the marker sideways by a fraction of a pixel at 300 mm.
      const double dx = shift_px * 300.0 / cam.ku;
      const auto world_T_cam = make_pose(Eigen::Matrix3d::Identity(), {-dx, 0, -300});
      const Rendered out = r.render(scene, world_T_cam, ImageEffects{});
      const double left_edge = out.markers[0].corners_px[0].x();
      cv::Mat grey;
      cv::cvtColor(out.bgr, grey, cv::COLOR_BGR2GRAY);
      double mean_err = 0;
      int rows = 0;
      for (int row = 560; row < 680; row += 7) {
        const int c0 = static_cast<int>(left_edge) - 6;
        double dark = 0;  // covered area from column c0 - 0.5 to c0 + 12.5
        const double white = response.to_linear(250.0);
        for (int c = c0; c <= c0 + 12; ++c)
          dark += (white - response.to_linear(grey.at<uchar>(row, c))) / white;
        const double edge = (c0 + 12.5) - dark;
        mean_err += edge - left_edge;
        ++rows;
      }
      // 8-bit rounding limits each pixel to 1/500 of its area (sRGB: 1/250 near white); the mean
      // over rows is unbiased.
      EXPECT_NEAR(mean_err / rows, 0.0, 0.01) << "shift " << shift_px;
    }
  }
}

TEST(Renderer, NearerPatchesCoverFartherOnes) {
  const auto cam = testing::paper_camera(false);
  const Renderer r(cam, 2);
  Scene scene;
  Patch far_patch;
  far_patch.polygon_mm = {{-40, -40}, {40, -40}, {40, 40}, {-40, 40}};
  far_patch.colour_bgr = {0, 0, 255};
  Patch near_patch = far_patch;
  near_patch.polygon_mm = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  near_patch.colour_bgr = {255, 0, 0};
  near_patch.world_T_patch = make_pose(Eigen::Matrix3d::Identity(), {0, 0, -50});
  scene.patches = {near_patch, far_patch};  // listed in the wrong order on purpose
  const Rendered out =
      r.render(scene, make_pose(Eigen::Matrix3d::Identity(), {0, 0, -300}), ImageEffects{});
  const cv::Vec3b centre =
      out.bgr.at<cv::Vec3b>(static_cast<int>(cam.v0), static_cast<int>(cam.u0));
  EXPECT_EQ(centre, cv::Vec3b(255, 0, 0));
  const cv::Vec3b side =
      out.bgr.at<cv::Vec3b>(static_cast<int>(cam.v0), static_cast<int>(cam.u0) + 80);
  EXPECT_EQ(side, cv::Vec3b(0, 0, 255));
}

TEST(Renderer, NoiseHasTheAskedSigmaAndIsSeeded) {
  auto cam = testing::paper_camera(false);
  cam.response = vision::Response::linear();
  const Renderer r(cam, 1);
  const Scene scene = plain_table(128);
  const auto pose = make_pose(Eigen::Matrix3d::Identity(), {0, 0, -300});
  ImageEffects fx;
  fx.noise_sigma = 4.0;
  fx.noise_seed = 9;
  const Rendered a = r.render(scene, pose, fx);
  const Rendered b = r.render(scene, pose, fx);
  fx.noise_seed = 10;
  const Rendered c = r.render(scene, pose, fx);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(a.bgr, mean, sd);
  EXPECT_NEAR(mean[0], 128, 0.2);
  EXPECT_NEAR(sd[0], 4.0, 0.2);
}

// The sensor's noise is in light; the tone curve then scales it by its slope: at mid grey sRGB
// encodes 1 level of light as 1.075 levels, and keeps the level itself where it was.
TEST(Renderer, NoiseIsAddedInLightThenEncoded) {
  auto cam = testing::paper_camera(false);
  cam.response = vision::Response::srgb();
  const Renderer r(cam, 1);
  ImageEffects fx;
  fx.noise_sigma = 4.0;
  const Rendered a =
      r.render(plain_table(128), make_pose(Eigen::Matrix3d::Identity(), {0, 0, -300}), fx);
  cv::Scalar mean, sd;
  cv::meanStdDev(a.bgr, mean, sd);
  EXPECT_NEAR(mean[0], 128, 0.3);
  EXPECT_NEAR(sd[0], 4.0 * 1.075, 0.25);
  // Shot noise grows with the light: brighter is noisier in light (before the curve).
  fx.noise_sigma = 0;
  fx.shot_noise = 0.2;
  cam.response = vision::Response::linear();
  const Renderer lin(cam, 1);
  double sds[2];
  for (int k = 0; k < 2; ++k) {
    cv::meanStdDev(lin.render(plain_table(k == 0 ? 50 : 200),
                              make_pose(Eigen::Matrix3d::Identity(), {0, 0, -300}), fx)
                       .bgr,
                   mean, sd);
    sds[k] = sd[0];
  }
  EXPECT_NEAR(sds[0], std::sqrt(0.2 * 50), 0.25);
  EXPECT_NEAR(sds[1], std::sqrt(0.2 * 200), 0.4);
}

// A thin lens focused at 250 mm: sharp there, and not equally blurred at 200 and 300 mm.
TEST(Renderer, DefocusGrowsAwayFromTheFocusDistance) {
  ImageEffects fx;
  EXPECT_EQ(defocus_sigma_px(fx, 985, 200), 0.0);  // no focus distance: no defocus
  fx.focus_mm = 250, fx.f_number = 2.0, fx.focal_length_mm = 4.0;
  EXPECT_NEAR(defocus_sigma_px(fx, 985, 250), 0.0, 1e-12);
  const double near = defocus_sigma_px(fx, 985, 200), far = defocus_sigma_px(fx, 985, 300);
  // ku * (f / N) * |Z - Zf| / (Z (Zf - f)) / 4
  EXPECT_NEAR(near, 985 * 2.0 * 50 / (200 * 246.0) / 4, 1e-9);
  EXPECT_NEAR(far, 985 * 2.0 * 50 / (300 * 246.0) / 4, 1e-9);
  EXPECT_GT(near, far);
  fx.f_number = 4.0;
  EXPECT_NEAR(defocus_sigma_px(fx, 985, 200), near / 2, 1e-12);
  // No surface nearer than the lens is imaged, and the blur of a degenerate view stays bounded.
  EXPECT_EQ(defocus_sigma_px(fx, 985, 3.0), 0.0);
  EXPECT_LE(defocus_sigma_px(fx, 985, 4.001), 30.0);
}

// A degenerate pose fills the frame with NaN light: it must come out black, not read past the
// tone curve's table.
TEST(Renderer, ANanViewEncodesAsBlack) {
  auto cam = testing::paper_camera(false);
  cam.response = vision::Response::srgb();
  const Renderer r(cam, 1);
  Scene scene;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Rendered out =
      r.render(scene, make_pose(Eigen::Matrix3d::Identity(), {nan, 0, -300}), ImageEffects{});
  EXPECT_EQ(cv::countNonZero(out.bgr.reshape(1)), 0);
}

TEST(Renderer, LensBendsStraightEdges) {
  // With barrel distortion a straight marker edge away from the centre bows; the truth corners
  // follow the true lens, so the detector is measured against where the corners really are.
  auto cam = testing::paper_camera();
  cam.distortion = {-0.2, 0.0, 0, 0, 0};
  const Renderer r(cam, 4);
  const auto spec = testing::square_spec(120);
  testing::ViewParams v;
  v.offset_v_px = 300;
  const Rendered out =
      r.render(testing::single_marker_scene(spec), testing::view_pose(v, cam), ImageEffects{});
  const auto& c = out.markers[0].corners_px;
  const Eigen::Vector3d mid3 =
      out.markers[0].cam_T_marker * Eigen::Vector3d(0, 60, 0);  // middle of p3-p4
  const Eigen::Vector2d mid = cam.project(mid3);
  const double chord_v = 0.5 * (c[2].y() + c[3].y());
  EXPECT_GT(std::abs(mid.y() - chord_v), 1.0);
}

TEST(Renderer, RejectsBadSettings) {
  auto cam = testing::paper_camera();
  EXPECT_THROW(Renderer(cam, 0), std::invalid_argument);
  cam.ku = 0;
  EXPECT_THROW(Renderer(cam, 4), std::invalid_argument);
}

}  // namespace
}  // namespace parapick::sim
