// The camera's tone response: the curves themselves, and the detector on frames encoded with one.
// A blurred edge is a linear mix of its two sides only in light; frames encoded with a tone curve
// and measured as if linear put every edge off by a fraction of the blur, so the marker looks
// bigger or smaller and its depth is biased.
#include <gtest/gtest.h>

#include <cmath>

#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/response.hpp"
#include "tests/support/corner_match.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

TEST(Response, SrgbFollowsTheStandard) {
  const Response r = Response::srgb();
  // IEC 61966-2-1: 50 % encoded is 21.4 % of the light; the toe is linear below 0.04045 encoded.
  EXPECT_NEAR(r.to_linear(127.5) / 255.0, 0.2140, 2e-4);
  EXPECT_NEAR(r.to_linear(0.04045 * 255.0) / 255.0, 0.04045 / 12.92, 1e-7);
  EXPECT_DOUBLE_EQ(r.to_linear(0), 0.0);
  EXPECT_NEAR(r.to_linear(255), 255.0, 1e-9);
}

TEST(Response, EveryCurveRoundTripsAndIsMonotonic) {
  for (const Response r : {Response::linear(), Response::srgb(), Response::power(1.0),
                           Response::power(2.2), Response::power(3.0)}) {
    SCOPED_TRACE(r.describe());
    double last = -1;
    for (int v = 0; v <= 255; ++v) {
      const double l = r.to_linear(v);
      EXPECT_GT(l, last);
      last = l;
      EXPECT_NEAR(r.to_encoded(l), v, 1e-9);
    }
    const auto table = r.linear_table();
    for (int v = 0; v <= 255; ++v)
      EXPECT_FLOAT_EQ(table[static_cast<std::size_t>(v)], static_cast<float>(r.to_linear(v)));
  }
  EXPECT_EQ(Response::power(2.2).describe(), "gamma 2.20");
  EXPECT_NEAR(Response::power(2.0).to_linear(127.5), 255.0 * 0.25, 1e-9);
}

TEST(Response, AGammaOutsideOneToThreeMakesTheCameraUnusable) {
  CameraModel cam = testing::paper_camera();
  cam.response = Response::power(0.0);
  ASSERT_FALSE(cam.problems().empty());
  EXPECT_EQ(cam.problems().front(), "response.gamma: 0 is not allowed: 1.0 to 3.0");
  EXPECT_THROW(Detector{cam}, std::invalid_argument);
  cam.response = Response::power(2.4);
  EXPECT_TRUE(cam.problems().empty());
}

struct Accuracy {
  double corner_rms_px = 0;  // over all corners of all views
  double depth_bias_mm = 0;  // mean signed error of the marker's distance
  int found = 0;
};

// 12 views of the 60 mm square at 200-300 mm, tilts to 20 degrees, noise 2 and blur 0.8 px,
// rendered through a camera whose true response is `truth`, measured by a detector configured with
// `configured`.
Accuracy measure(const Response& truth, const Response& configured, int jpeg_quality,
                 EdgeChannel channel = EdgeChannel::luma, bool yuyv = false) {
  CameraModel true_camera = testing::paper_camera();
  true_camera.response = truth;
  CameraModel model = testing::paper_camera();
  model.response = configured;
  const sim::Renderer renderer(true_camera, 8);
  DetectorOptions options;
  options.edge_channel = channel;
  const Detector detector(model, options);
  const MarkerSpec spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  Accuracy a;
  double sq = 0, depth = 0;
  constexpr int kViews = 12;
  for (int k = 0; k < kViews; ++k) {
    testing::ViewParams v;
    v.distance_mm = 200.0 + 100.0 * k / (kViews - 1);
    v.tilt_deg = 20.0 * ((k * 7) % kViews) / kViews;
    v.tilt_axis_deg = 40.0 * k;
    v.yaw_deg = -150.0 + 29.0 * k;
    v.offset_u_px = 50.0 * std::sin(k);
    v.offset_v_px = 70.0 * std::cos(k);
    sim::ImageEffects fx = testing::effects(2.0, 0.8, 300 + static_cast<std::uint64_t>(k));
    fx.jpeg_quality = jpeg_quality;
    fx.yuyv_chroma = yuyv;
    const auto image = renderer.render(scene, testing::view_pose(v, true_camera), fx);
    const auto r = detector.detect(image.bgr, spec);
    if (!r.found()) continue;
    ++a.found;
    sq += std::pow(testing::corner_rms(r.markers[0].corners_px, image.markers[0].corners_px,
                                       spec.symmetry_deg),
                   2);
    const auto pose =
        estimate_pose(r.markers[0].corners_undistorted_px, spec, model, PoseMethod::ippe);
    depth += pose.translation().z() - image.markers[0].cam_T_marker.translation().z();
  }
  if (a.found > 0) {
    a.corner_rms_px = std::sqrt(sq / a.found);
    a.depth_bias_mm = depth / a.found;
  }
  return a;
}

// Every view found, corners and depth bias within the bounds.
void expect_within(const Accuracy& a, double corner_rms_px, double depth_bias_mm) {
  EXPECT_EQ(a.found, 12);
  EXPECT_LE(a.corner_rms_px, corner_rms_px);
  EXPECT_LE(std::abs(a.depth_bias_mm), depth_bias_mm);
}

TEST(ResponseInTheDetector, SrgbFramesMeasuredAsSrgbAreAsAccurateAsLinearOnes) {
  expect_within(measure(Response::srgb(), Response::srgb(), 0), 0.05, 0.05);
}

TEST(ResponseInTheDetector, AGammaCurveStatedInTheCellFileIsUndone) {
  expect_within(measure(Response::power(1.8), Response::power(1.8), 0), 0.05, 0.05);
}

// What the detector did before it knew the response (edges on colour then): a bias that noise does
// not explain.
TEST(ResponseInTheDetector, SrgbFramesMeasuredAsLinearAreBiased) {
  const Accuracy a = measure(Response::srgb(), Response::linear(), 0, EdgeChannel::colour);
  EXPECT_EQ(a.found, 12);
  EXPECT_GT(a.corner_rms_px, 0.1);
  EXPECT_GT(std::abs(a.depth_bias_mm), 0.15);
}

// MJPG: OpenCV's JPEG halves the chroma (4:2:0) and quantises it coarsely, in encoded values. On
// luma the JPEG target holds (<= 0.08 px at quality 90), and so does the depth bias it asks
// of uncompressed frames (<= 0.05 mm); at the 85 the simulated camera sends by default as well.
TEST(ResponseInTheDetector, MjpgAtQuality90MeasuredOnLumaMeetsTheTarget) {
  expect_within(measure(Response::srgb(), Response::srgb(), 90), 0.08, 0.05);
}

TEST(ResponseInTheDetector, MjpgAtQuality85MeasuredOnLumaMeetsTheTarget) {
  expect_within(measure(Response::srgb(), Response::srgb(), 85), 0.08, 0.05);
}

// The cause, pinned: on colour (the chroma's blur and quantisation mixing both sides of each edge)
// the same frames miss the target by far, and the marker looks larger (depth too short).
TEST(ResponseInTheDetector, MjpgMeasuredOnColourIsBiasedByTheChroma) {
  const Accuracy a = measure(Response::srgb(), Response::srgb(), 85, EdgeChannel::colour);
  EXPECT_EQ(a.found, 12);
  EXPECT_GT(a.corner_rms_px, 0.1);
  EXPECT_LT(a.depth_bias_mm, -0.1);
}

// YUYV halves the chroma across each row: on luma the edges hold the target; on colour they move
// (about twice the corner error of the same frames with full chroma; less than MJPG's, since YUYV's
// chroma is not quantised).
TEST(ResponseInTheDetector, YuyvFramesMeasuredOnLumaMeetTheTarget) {
  expect_within(measure(Response::srgb(), Response::srgb(), 0, EdgeChannel::luma, true), 0.05,
                0.05);
  const Accuracy on_colour =
      measure(Response::srgb(), Response::srgb(), 0, EdgeChannel::colour, true);
  const Accuracy full_chroma =
      measure(Response::srgb(), Response::srgb(), 0, EdgeChannel::colour, false);
  EXPECT_GT(on_colour.corner_rms_px, 1.5 * full_chroma.corner_rms_px);
}

// Frames with full-resolution chroma (a PNG, a raw sensor): both channels hold the target.
TEST(ResponseInTheDetector, UncompressedFramesHoldTheTargetOnEitherChannel) {
  expect_within(measure(Response::srgb(), Response::srgb(), 0, EdgeChannel::colour), 0.05, 0.05);
  expect_within(measure(Response::srgb(), Response::srgb(), 0, EdgeChannel::luma), 0.05, 0.05);
}

}  // namespace
}  // namespace parapick::vision
