// Printed markers: a band along the outline around content (a label, a code) that the detector
// ignores (MarkerSpec::border_mm). The frames are the realistic camera's: sRGB, JPEG 85, sensor
// noise, blur.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/overlay.hpp"
#include "lib/vision/report.hpp"
#include "tests/support/corner_match.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

double distance_to_line(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  return std::abs(d.x() * (p - a).y() - d.y() * (p - a).x());
}

MarkerSpec bordered(MarkerSpec spec, double border_mm) {
  spec.border_mm = border_mm;
  return spec;
}

// A 50 mm marker printed black on white with a 5 mm band, as the target states it.
MarkerSpec printed_label() {
  MarkerSpec s;
  s.name = "label";
  s.corners_mm = MarkerSpec::corners_from_size(50, 50, 0);
  s.appearance = Appearance::dark_on_light;
  s.symmetry_deg = 90;
  s.border_mm = 5;
  return s;
}

TEST(BorderedSpec, TheContentIsTheBandsWidthInsideEverySide) {
  for (MarkerSpec spec :
       {testing::square_spec(50), testing::skewed_spec(), testing::rectangle_spec()}) {
    SCOPED_TRACE(spec.name);
    spec.border_mm = 4;
    ASSERT_TRUE(validate(spec).empty()) << validate(spec).front().message;
    const auto inner = content_corners_mm(spec);
    const auto& p = spec.corners_mm;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(distance_to_line(inner[i], p[i], p[(i + 1) % 4]), 4.0, 1e-9);
      EXPECT_NEAR(distance_to_line(inner[i], p[(i + 3) % 4], p[i]), 4.0, 1e-9);
    }
    // Still a parallelogram, the same way round.
    EXPECT_NEAR((inner[0] - inner[1] + inner[2] - inner[3]).norm(), 0.0, 1e-9);
  }
  EXPECT_EQ(content_corners_mm(testing::square_spec(50))[0],
            testing::square_spec(50).corners_mm[0]);
}

TEST(BorderedSpec, ABandOfHalfTheWidthOrMoreOrAKeyInTheBandIsRefused) {
  auto spec = bordered(testing::square_spec(50), 25);
  ASSERT_FALSE(validate(spec).empty());
  EXPECT_EQ(validate(spec).front().key, "border_mm");
  EXPECT_NE(validate(spec).front().message.find("25 is not allowed: 0 < border_mm < 25 mm"),
            std::string::npos)
      << validate(spec).front().message;
  spec.border_mm = -1;
  EXPECT_EQ(validate(spec).front().key, "border_mm");
  spec.border_mm = 24.9;
  EXPECT_TRUE(validate(spec).empty());

  auto keyed = testing::keyed_spec();  // 50 mm, key at (-12, -12) r 5: 13 mm from two sides
  keyed.border_mm = 5;
  EXPECT_TRUE(validate(keyed).empty());
  keyed.border_mm = 7;  // the key must clear the band by 1.5 radii: 7 + 7.5 > 13
  ASSERT_FALSE(validate(keyed).empty());
  EXPECT_EQ(validate(keyed).front().key, "key.centre_mm");
  EXPECT_NE(validate(keyed).front().message.find("the border plus 1.5 times its radius"),
            std::string::npos);
}

// On a rectangle the key's other places are not its turns: the detector compares the key's place
// under each corner naming, and a place in the band would read as a second key.
TEST(BorderedSpec, OnARectangleEveryPlaceTheKeyIsComparedAtMustClearTheBand) {
  MarkerSpec spec = printed_label();  // its 5 mm band, on a 60 x 30 mm rectangle with a key
  spec.corners_mm = MarkerSpec::corners_from_size(60, 30, 0);
  spec.symmetry_deg = 360;
  spec.key =
      OrientationKey{{-20.5, 0}, 3};  // 9.5 mm from the short side: its own place clears 5 + 4.5
  EXPECT_NEAR(key_place_mm(spec, 1).y(), -10.25, 1e-9);  // 4.75 mm from a long side: in the band
  ASSERT_FALSE(validate(spec).empty());
  EXPECT_EQ(validate(spec).front().key, "key.centre_mm");
  EXPECT_NE(validate(spec).front().message.find("at its nearest place in any orientation"),
            std::string::npos)
      << validate(spec).front().message;
  spec.key = OrientationKey{{-12, -4}, 2};
  EXPECT_TRUE(validate(spec).empty()) << validate(spec).front().message;
}

TEST(BorderedSpec, TheKeysOtherPlacesAreItsTurnsOnASquare) {
  const auto spec = testing::keyed_spec();
  EXPECT_TRUE(key_place_mm(spec, 0).isApprox(Eigen::Vector2d(-12, -12)));
  EXPECT_TRUE(key_place_mm(spec, 2).isApprox(Eigen::Vector2d(12, 12)));
  const Eigen::Vector2d q1 = key_place_mm(spec, 1), q3 = key_place_mm(spec, 3);
  EXPECT_NEAR(q1.norm(), std::sqrt(288.0), 1e-9);
  EXPECT_NEAR(q3.norm(), std::sqrt(288.0), 1e-9);
  EXPECT_NEAR((q1 + q3).norm(), 0.0, 1e-9);
}

struct Tally {
  int found = 0, views = 0;
  double corner_rms_px = 0;
  std::string last_failure;
};

// 12 views at 200-300 mm, tilts to 20 degrees, any yaw, through an sRGB camera with MJPG 85,
// noise 2 and blur 0.8 px: the realistic camera of the shipped cell.
Tally measure(const MarkerSpec& rendered, const MarkerSpec& detected,
              cv::Vec3d colour = {45, 45, 45}) {
  CameraModel camera = testing::paper_camera();
  camera.response = Response::srgb();
  const sim::Renderer renderer(camera, 8);
  const Detector detector(camera);
  const auto scene = testing::single_marker_scene(rendered, colour);
  Tally t;
  double sq = 0;
  for (int k = 0; k < 12; ++k) {
    testing::ViewParams v;
    v.distance_mm = 200.0 + 100.0 * k / 11;
    v.tilt_deg = 20.0 * ((k * 7) % 12) / 12;
    v.tilt_axis_deg = 40.0 * k;
    v.yaw_deg = -150.0 + 29.0 * k;
    v.offset_u_px = 50.0 * std::sin(k);
    v.offset_v_px = 70.0 * std::cos(k);
    sim::ImageEffects fx = testing::effects(2.0, 0.8, 700 + static_cast<std::uint64_t>(k));
    fx.jpeg_quality = 85;
    const auto image = renderer.render(scene, testing::view_pose(v, camera), fx);
    ++t.views;
    const auto r = detector.detect(image.bgr, detected);
    if (!r.found()) {
      t.last_failure = r.rejected.empty() ? r.detail : r.rejected.front().detail;
      continue;
    }
    ++t.found;
    sq += std::pow(testing::corner_rms(r.markers[0].corners_px, image.markers[0].corners_px,
                                       detected.symmetry_deg),
                   2);
  }
  if (t.found > 0) t.corner_rms_px = std::sqrt(sq / t.found);
  return t;
}

TEST(BorderedMarker, APrintedLabelIsMeasuredOnItsBandWithinPointOnePixel) {
  const Tally t = measure(printed_label(), printed_label());
  EXPECT_EQ(t.found, t.views) << t.last_failure;
  EXPECT_LE(t.corner_rms_px, 0.1);
  std::printf("printed label, 5 mm band on 50 mm, 200-300 mm: %d of %d found, corner RMS %.3f px\n",
              t.found, t.views, t.corner_rms_px);
}

TEST(BorderedMarker, AColouredBandAroundDarkContentToo) {
  const auto spec = bordered(testing::square_spec(50), 5);
  const Tally t = measure(spec, spec, {40, 40, 200});
  EXPECT_EQ(t.found, t.views) << t.last_failure;
  EXPECT_LE(t.corner_rms_px, 0.1);
}

TEST(BorderedMarker, AKeyInTheContentNamesTheFirstCornerAtEveryYaw) {
  auto spec = testing::keyed_spec();
  spec.border_mm = 5;
  // measure() matches corners modulo the spec's symmetry: 360, so a wrong p1 is a large error.
  const Tally t = measure(spec, spec);
  EXPECT_EQ(t.found, t.views) << t.last_failure;
  EXPECT_LE(t.corner_rms_px, 0.1);
}

TEST(BorderedMarker, TheOverlayShowsTheBandsInnerEdge) {
  const auto spec = printed_label();
  CameraModel camera = testing::paper_camera();
  camera.response = Response::srgb();
  const sim::Renderer renderer(camera, 8);
  testing::ViewParams v;
  const auto image = renderer.render(testing::single_marker_scene(spec),
                                     testing::view_pose(v, camera), testing::effects(2.0, 0.8));
  const Detector detector(camera);
  const auto report = analyse_frame(detector, image.bgr, spec, {});
  ASSERT_TRUE(report.result.found());
  const cv::Mat overlay = draw_overlay(image.bgr, report, camera, spec);
  // A quarter along each inner edge (the axes cross their middles): the overlay's light blue within
  // a pixel.
  const Eigen::Matrix3d h =
      homography_from_corners(spec.corners_mm, report.result.markers[0].corners_undistorted_px);
  const auto inner = content_corners_mm(spec);
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d mid = camera.distort(
        (h * (0.75 * inner[s] + 0.25 * inner[(s + 1) % 4]).homogeneous()).hnormalized());
    bool blue = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const auto& px = overlay.at<cv::Vec3b>(static_cast<int>(std::lround(mid.y())) + dy,
                                               static_cast<int>(std::lround(mid.x())) + dx);
        blue = blue || (px[0] > 180 && px[2] < 110 && px[0] - px[2] > 100);
      }
    EXPECT_TRUE(blue) << "side " << s << " at " << mid.transpose() << ": "
                      << overlay.at<cv::Vec3b>(static_cast<int>(std::lround(mid.y())),
                                               static_cast<int>(std::lround(mid.x())));
  }
}

}  // namespace
}  // namespace parapick::vision
