// The detector on rendered frames whose truth is known.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "lib/vision/detector.hpp"
#include "lib/vision/detector_stages.hpp"
#include "lib/vision/marker_pose.hpp"
#include "tests/support/corner_match.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

using geometry::deg_to_rad;
using geometry::rad_to_deg;
using testing::ViewParams;

// Rendering needs a per-camera table of rays; build it once for the whole suite.
const sim::Renderer& renderer() {
  static const sim::Renderer r(testing::paper_camera());
  return r;
}
const Detector& detector() {
  static const Detector d(testing::paper_camera());
  return d;
}

// Edges on all three colour channels: the better choice where chroma is at full resolution, as in
// these rendered frames (no JPEG); the default measures on luma, as a webcam's frames need.
const Detector& colour_detector() {
  static const Detector d(testing::paper_camera(), [] {
    DetectorOptions o;
    o.edge_channel = EdgeChannel::colour;
    return o;
  }());
  return d;
}

// Luma carries more of the noise than the colour difference does (for the red marker on grey,
// 0.028 against 0.014 px RMS at 200-300 mm, bench/RESULTS.md "Camera response"): its bounds are
// this much wider (the measured ratio is 1.6-2: these views and seeds pass at 1.6).
constexpr double kLumaNoiseFactor = 1.6;

using testing::corner_rms;

struct Frame {
  sim::Rendered image;
  geometry::Pose cam_T_marker;
};

Frame render(const MarkerSpec& spec, const ViewParams& v, double noise, double blur,
             std::uint64_t seed, const cv::Vec3d& colour = {40, 40, 200}) {
  const auto scene = testing::single_marker_scene(spec, colour);
  Frame f;
  f.image = renderer().render(scene, testing::view_pose(v, renderer().camera()),
                              testing::effects(noise, blur, seed));
  f.cam_T_marker = f.image.markers.at(0).cam_T_marker;
  return f;
}

struct GridCase {
  double distance, tilt;
};

class DetectorGrid : public ::testing::TestWithParam<GridCase> {};

// Distance 150-600 mm, tilt up to 45 degrees, yaw all round, noise up to 4 grey levels, blur.
TEST_P(DetectorGrid, CornersAndPoseMatchTheTruth) {
  const auto [distance, tilt] = GetParam();
  const MarkerSpec spec = testing::square_spec();
  const double noises[] = {0.0, 2.0, 4.0};
  const double blurs[] = {0.7, 1.2};
  for (int k = 0; k < 6; ++k) {
    ViewParams v;
    v.distance_mm = distance;
    v.tilt_deg = tilt;
    v.tilt_axis_deg = 35.0 + 61.0 * k;
    v.yaw_deg = -170.0 + 67.0 * k;
    v.offset_u_px = 40.0 * std::sin(k);
    v.offset_v_px = 60.0 * std::cos(k);
    const double noise = noises[k % 3];
    const double blur = blurs[k % 2];
    const Frame f = render(spec, v, noise, blur, 100 + k);
    SCOPED_TRACE(::testing::Message() << "distance " << distance << " tilt " << tilt << " yaw "
                                      << v.yaw_deg << " noise " << noise << " blur " << blur);
    ASSERT_TRUE(f.image.markers[0].in_view);
    for (const bool luma : {false, true}) {
      SCOPED_TRACE(luma ? "edges on luma" : "edges on colour");
      const double widen = luma ? kLumaNoiseFactor : 1.0;
      const DetectionResult r = (luma ? detector() : colour_detector()).detect(f.image.bgr, spec);
      ASSERT_TRUE(r.found()) << to_string(r.failure) << ": " << r.detail;
      const auto& d = r.markers.front();
      // Corner accuracy: a few hundredths of a pixel; the bound leaves room for sigma = 4 at 600
      // mm.
      EXPECT_LT(corner_rms(d.corners_px, f.image.markers[0].corners_px, spec.symmetry_deg),
                0.08 * widen);
      // Pose from the better estimator, compared modulo the square's symmetry.
      int shift = 0;
      corner_rms(d.corners_px, f.image.markers[0].corners_px, spec.symmetry_deg, &shift);
      const geometry::Pose truth = testing::matched_truth_pose(f.cam_T_marker, shift);
      const geometry::Pose est =
          estimate_pose(d.corners_undistorted_px, spec, detector().camera(), PoseMethod::ippe);
      EXPECT_LT(rad_to_deg(geometry::z_axis_angle_between(est.linear(), truth.linear())),
                testing::tilt_bound_deg(distance) * widen);
      EXPECT_LT(std::abs(est.translation().z() - truth.translation().z()), 0.002 * distance);
      EXPECT_LT((est.translation() - truth.translation()).norm(), 0.003 * distance);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(DistanceTilt, DetectorGrid,
                         ::testing::Values(GridCase{150, 0}, GridCase{150, 25}, GridCase{150, 45},
                                           GridCase{250, 0}, GridCase{250, 25}, GridCase{250, 45},
                                           GridCase{400, 0}, GridCase{400, 25}, GridCase{400, 45},
                                           GridCase{600, 0}, GridCase{600, 25}, GridCase{600, 45}),
                         [](const auto& param_info) {
                           return "d" +
                                  std::to_string(static_cast<int>(param_info.param.distance)) +
                                  "_tilt" + std::to_string(static_cast<int>(param_info.param.tilt));
                         });

// Every yaw for every shape: tests/unit/detector_yaw_long_test.cpp (label "long").

MarkerSpec square60() {
  return testing::square_spec();
}

// The decimated hull (cells) of a clean, frontal frame of the demo's skewed marker, recorded from
// the frame the detector refused with "side p3-p4 has too few clean edge points" (a dry run,
// bench/RESULTS.md, "The look pose off the pixel grid"). Douglas-Peucker's four vertices there cut
// the bottom-left corner and kept (78, 176), a point along the bottom side: its quadrilateral
// covered 90 % of the hull, and the side between its wrong corners found 18 edge points of 200.
TEST(DetectorCoarse, TheCoarseQuadrilateralKeepsTheBlobsFourCorners) {
  const std::vector<cv::Point> hull = {{104, 132}, {119, 133}, {120, 134}, {123, 142}, {130, 162},
                                       {134, 174}, {134, 176}, {78, 176},  {69, 175},  {68, 174},
                                       {64, 163},  {57, 143},  {54, 134},  {54, 132}};
  const auto q = detail::quad_of_hull(hull);
  ASSERT_TRUE(q);
  std::vector<cv::Point2f> quad(q->begin(), q->end());
  EXPECT_GT(cv::contourArea(quad), detail::kQuadOfHullArea * cv::contourArea(hull));
  for (const cv::Point2f corner : {cv::Point2f(54, 133), cv::Point2f(119.5, 133.5),
                                   cv::Point2f(134, 175), cv::Point2f(68.5, 174.5)}) {
    double nearest = 1e9;
    for (const auto& v : quad)
      nearest = std::min(nearest, std::hypot(double{v.x} - corner.x, double{v.y} - corner.y));
    EXPECT_LT(nearest, 2.0) << corner;
  }
  // A hull that is its own quadrilateral comes back as it is.
  const std::vector<cv::Point> square = {{0, 0}, {40, 0}, {40, 40}, {0, 40}};
  const auto sq = detail::quad_of_hull(square);
  ASSERT_TRUE(sq);
  EXPECT_DOUBLE_EQ(cv::contourArea(std::vector<cv::Point2f>(sq->begin(), sq->end())), 1600.0);
}

// Frames of one stop: a frame whose corner lies away from the others' is left out; the noise of
// a noisy cell is not; with two frames there is no majority and both are kept.
MarkerDetection frame_at(double du, double dv, int corner = -1, double noise = 0.0, int seed = 0) {
  MarkerDetection d;
  const Corners square{Eigen::Vector2d(500, 300), Eigen::Vector2d(740, 300),
                       Eigen::Vector2d(740, 540), Eigen::Vector2d(500, 540)};
  for (int i = 0; i < 4; ++i) {
    const double wiggle = noise * std::sin(12.9898 * (seed * 4 + i + 1));
    d.corners_undistorted_px[i] = square[i] + Eigen::Vector2d(wiggle, -wiggle);
    if (corner < 0 || corner == i) d.corners_undistorted_px[i] += Eigen::Vector2d(du, dv);
  }
  return d;
}

TEST(FrameAgreement, AFrameWithACornerAwayFromTheOthersIsLeftOut) {
  const std::vector<MarkerDetection> stop{frame_at(0.01, 0), frame_at(0.6, -0.3, 2),
                                          frame_at(-0.01, 0.005)};
  const FrameAgreement a = frames_that_agree(stop, 0.25);
  EXPECT_EQ(a.kept, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(a.worst_frame, 1u);
  EXPECT_EQ(a.worst_corner, 2);
  EXPECT_NEAR(a.worst_px, std::hypot(0.59, 0.3), 0.01);
  EXPECT_DOUBLE_EQ(a.limit_px, 0.25) << "the floor: five times the frames' median is less";
  // The whole frame moved (a jolt) counts the same.
  EXPECT_EQ(frames_that_agree({frame_at(0, 0), frame_at(0, 0.01), frame_at(1.5, 0)}, 0.25).kept,
            (std::vector<std::size_t>{0, 1}));
}

TEST(FrameAgreement, ANoisyCellsFramesAreAllKept) {
  // Twelve frames whose corners scatter by up to 0.24 px, as in a cell with noise 4 and blur 1.2.
  std::vector<MarkerDetection> stop(12);
  for (int f = 0; f < 12; ++f) stop[f] = frame_at(0, 0, -1, 0.17, f);
  const FrameAgreement a = frames_that_agree(stop, 0.25);
  EXPECT_EQ(a.kept.size(), 12u);
  EXPECT_GT(a.limit_px, 0.25) << "five times the frames' own median distance";
  // One far frame among them is still found.
  stop[5] = frame_at(2.0, 0, 0, 0.17, 5);
  EXPECT_EQ(frames_that_agree(stop, 0.25).kept.size(), 11u);
}

TEST(FrameAgreement, WithoutAMajorityEveryFrameIsKept) {
  EXPECT_EQ(frames_that_agree({frame_at(0, 0), frame_at(3, 0)}, 0.25).kept.size(), 2u);
  EXPECT_EQ(frames_that_agree({frame_at(3, 0)}, 0.25).kept.size(), 1u);
  EXPECT_TRUE(frames_that_agree({}, 0.25).kept.empty());
}

TEST(DetectorOrder, NeverFlipsBetweenFramesWithThePreviousDetection) {
  // A square turned by 45 degrees sits exactly between two equivalent orderings: without memory
  // the choice would follow the noise. With the previous detection it must not move.
  const MarkerSpec spec = testing::square_spec();
  int first_index = -1;
  MarkerDetection previous;
  bool have_previous = false;
  for (int k = 0; k < 12; ++k) {
    ViewParams v;
    v.distance_mm = 250 + 0.3 * std::sin(k);
    v.yaw_deg = 45.0 + ((k % 2) ? 0.4 : -0.4);
    v.tilt_deg = 3;
    const Frame f = render(spec, v, 2.0, 0.7, 900 + k);
    DetectionHints hints;
    if (have_previous) hints.previous = &previous;
    const DetectionResult r = detector().detect(f.image.bgr, spec, hints);
    ASSERT_TRUE(r.found());
    const int idx =
        testing::truth_index_of_p1(r.markers.front().corners_px, f.image.markers[0].corners_px);
    if (first_index < 0) first_index = idx;
    EXPECT_EQ(idx, first_index) << "frame " << k;
    previous = r.markers.front();
    have_previous = true;
  }
}

TEST(DetectorOrder, IsTheSameOnRepeatedFramesWithoutMemory) {
  const MarkerSpec spec = testing::rectangle_spec();
  int first_index = -1;
  for (int k = 0; k < 10; ++k) {
    ViewParams v;
    v.yaw_deg = 30 + 0.2 * k;
    v.tilt_deg = 20;
    const Frame f = render(spec, v, 4.0, 1.0, 50 + k, {200, 95, 30});
    const DetectionResult r = detector().detect(f.image.bgr, spec);
    ASSERT_TRUE(r.found());
    const int idx =
        testing::truth_index_of_p1(r.markers.front().corners_px, f.image.markers[0].corners_px);
    if (first_index < 0) first_index = idx;
    EXPECT_EQ(idx, first_index);
  }
}

sim::Scene two_squares(double x1, double x2) {
  const MarkerSpec spec = testing::square_spec(40);
  sim::Scene scene;
  scene.patches.push_back(sim::marker_patch(
      spec, geometry::make_pose(Eigen::Matrix3d::Identity(), {x1, 0, 0}), {40, 40, 200}));
  scene.patches.push_back(sim::marker_patch(
      spec, geometry::make_pose(Eigen::Matrix3d::Identity(), {x2, 0, 0}), {40, 40, 200}));
  return scene;
}

TEST(DetectorSeveral, ReturnsAllRankedNearestTheCentreFirst) {
  const auto& cam = renderer().camera();
  const auto scene = two_squares(-25, 60);
  // Camera straight above the principal point's ray through the world origin.
  const auto img = renderer().render(scene, testing::view_pose({}, cam), testing::effects(2, 0.7));
  const DetectionResult r = detector().detect(img.bgr, testing::square_spec(40));
  ASSERT_TRUE(r.found()) << to_string(r.failure);
  ASSERT_EQ(r.markers.size(), 2u);
  EXPECT_LT(r.markers[0].centre_offset_px, r.markers[1].centre_offset_px);
  EXPECT_LT(corner_rms(r.markers[0].corners_px, img.markers[0].corners_px, 90), 0.05);
  EXPECT_LT(corner_rms(r.markers[1].corners_px, img.markers[1].corners_px, 90), 0.05);
}

TEST(DetectorSeveral, TwoEquallyNearAreAmbiguous) {
  const auto& cam = renderer().camera();
  const auto img = renderer().render(two_squares(-45, 45), testing::view_pose({}, cam),
                                     testing::effects(2, 0.7));
  const DetectionResult r = detector().detect(img.bgr, testing::square_spec(40));
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::ambiguous);
  EXPECT_EQ(r.markers.size(), 2u);
}

Frame render_with_occluder(const std::vector<Eigen::Vector2d>& polygon) {
  const MarkerSpec spec = testing::square_spec();
  sim::Scene scene = testing::single_marker_scene(spec);
  sim::Patch occ;
  occ.name = "hand";
  occ.polygon_mm = polygon;
  occ.colour_bgr = {120, 140, 150};
  occ.world_T_patch =
      geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, -20});  // 20 mm nearer the camera
  scene.patches.push_back(occ);
  Frame f;
  ViewParams v;
  v.yaw_deg = 10;
  v.tilt_deg = 10;
  f.image = renderer().render(scene, testing::view_pose(v, renderer().camera()),
                              testing::effects(2, 0.7));
  return f;
}

TEST(DetectorFailures, ACoveredCornerIsNotAParallelogram) {
  const Frame f = render_with_occluder({{5, 5}, {60, 5}, {60, 60}, {5, 60}});
  const DetectionResult r = detector().detect(f.image.bgr, testing::square_spec());
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::not_a_parallelogram) << r.detail;
}

TEST(DetectorFailures, ABarAcrossTheMarkerIsNotAParallelogram) {
  const Frame f = render_with_occluder({{-60, -6}, {60, -6}, {60, 6}, {-60, 6}});
  const DetectionResult r = detector().detect(f.image.bgr, testing::square_spec());
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::not_a_parallelogram) << r.detail;
}

TEST(DetectorFailures, ABiteOutOfOneSideIsRejectedOrHarmless) {
  // A small bite in the middle of a side: either rejected, or the robust line fit ignores it and
  // the corners are still right. Never a wrong pose.
  const Frame f = render_with_occluder({{-8, -40}, {8, -40}, {8, -27}, {-8, -27}});
  const DetectionResult r = detector().detect(f.image.bgr, testing::square_spec());
  if (r.found()) {
    EXPECT_LT(corner_rms(r.markers[0].corners_px, f.image.markers[0].corners_px, 90), 0.1);
  }
}

TEST(DetectorFailures, CutByTheBorderIsTouchingBorder) {
  ViewParams v;
  v.offset_u_px = -300;  // the marker's centre 80 px from the left edge: its left part is cut off
  const Frame f = render(testing::square_spec(), v, 2, 0.7, 3);
  EXPECT_FALSE(f.image.markers[0].in_view);
  const DetectionResult r = detector().detect(f.image.bgr, testing::square_spec());
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::touching_border) << r.detail;
}

TEST(DetectorFailures, FarAndTinyIsTooSmall) {
  ViewParams v;
  v.distance_mm = 600;
  const Frame f = render(testing::square_spec(12), v, 2, 0.7, 4);
  const DetectionResult r = detector().detect(f.image.bgr, testing::square_spec(12));
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::too_small) << r.detail;
}

TEST(DetectorFailures, NothingInViewIsNoMarker) {
  const auto img = renderer().render(sim::Scene{}, testing::view_pose({}, renderer().camera()),
                                     testing::effects(4, 0.7));
  for (const auto& spec : {testing::square_spec(), testing::keyed_spec()}) {
    const DetectionResult r = detector().detect(img.bgr, spec);
    EXPECT_FALSE(r.found());
    EXPECT_EQ(r.failure, DetectionFailure::no_marker) << spec.name << ": " << r.detail;
  }
}

TEST(DetectorFailures, AnotherMarkersColourIsNotThisMarker) {
  const Frame f = render(testing::square_spec(), {}, 2, 0.7, 5);
  const DetectionResult r = detector().detect(f.image.bgr, testing::rectangle_spec());
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::no_marker);
}

TEST(DetectorFailures, ASquareIsNotTheRectangle) {
  // Right colour, wrong shape: the rigid-view check rejects it.
  MarkerSpec red_rectangle = testing::rectangle_spec();
  red_rectangle.colour = testing::square_spec().colour;
  const Frame f = render(testing::square_spec(), {}, 2, 0.7, 6);
  const DetectionResult r = detector().detect(f.image.bgr, red_rectangle);
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.failure, DetectionFailure::not_a_parallelogram) << r.detail;
}

TEST(DetectorHints, ARegionHintGivesTheSameCornersAndAWrongOneFallsBack) {
  ViewParams v;
  v.offset_u_px = 120;
  v.offset_v_px = -200;
  const Frame f = render(testing::square_spec(), v, 2, 0.7, 7);
  const DetectionResult full = detector().detect(f.image.bgr, testing::square_spec());
  ASSERT_TRUE(full.found());
  const auto& c = full.markers[0].corners_px;
  cv::Rect box(static_cast<int>(c[0].x()), static_cast<int>(c[0].y()), 1, 1);
  for (const auto& p : c) box |= cv::Rect(static_cast<int>(p.x()), static_cast<int>(p.y()), 1, 1);
  DetectionHints hint;
  hint.region_px = box;
  const DetectionResult hinted = detector().detect(f.image.bgr, testing::square_spec(), hint);
  ASSERT_TRUE(hinted.found());
  EXPECT_TRUE(hinted.used_region_hint);
  EXPECT_LT(corner_rms(hinted.markers[0].corners_px, c, 360), 0.01);
  hint.region_px = cv::Rect(10, 1100, 80, 80);  // nowhere near it
  const DetectionResult fallback = detector().detect(f.image.bgr, testing::square_spec(), hint);
  ASSERT_TRUE(fallback.found());
  EXPECT_FALSE(fallback.used_region_hint);
}

TEST(DetectorInput, RejectsAFrameOfTheWrongSizeOrType) {
  EXPECT_THROW(
      detector().detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), testing::square_spec()),
      std::invalid_argument);
  EXPECT_THROW(
      detector().detect(cv::Mat(1280, 720, CV_8UC1, cv::Scalar::all(0)), testing::square_spec()),
      std::invalid_argument);
}

TEST(DetectorInput, WorksWithoutLensDistortion) {
  const sim::Renderer flat(testing::paper_camera(false));
  const Detector det(testing::paper_camera(false));
  ViewParams v;
  v.tilt_deg = 30;
  v.yaw_deg = 20;
  const auto img = flat.render(testing::single_marker_scene(testing::skewed_spec(), {60, 170, 40}),
                               testing::view_pose(v, flat.camera()), testing::effects(2, 0.7));
  const DetectionResult r = det.detect(img.bgr, testing::skewed_spec());
  ASSERT_TRUE(r.found());
  EXPECT_LT(corner_rms(r.markers[0].corners_px, img.markers[0].corners_px, 180), 0.05);
}

// detector.method: paper, the paper's pipeline: contour vertices, so integer corners about a
// pixel from the truth, then the same ordering (the key included) as ours.
TEST(PaperMethod, FindsEveryShapeWithIntegerVerticesNearTheTruth) {
  DetectorOptions o;
  o.method = DetectionMethod::paper;
  const Detector paper(testing::paper_camera(), o);
  const std::pair<MarkerSpec, cv::Vec3d> shapes[] = {{square60(), {40, 40, 200}},
                                                     {testing::rectangle_spec(), {200, 95, 30}},
                                                     {testing::skewed_spec(), {60, 170, 40}},
                                                     {testing::keyed_spec(), {45, 45, 45}}};
  for (const auto& [spec, colour] : shapes) {
    for (const double yaw : {-120.0, 15.0, 100.0}) {
      ViewParams v;
      v.distance_mm = 280;
      v.tilt_deg = 15;
      v.tilt_axis_deg = yaw * 0.7;
      v.yaw_deg = yaw;
      const Frame f = render(spec, v, 2.0, 0.7, 77, colour);
      SCOPED_TRACE(::testing::Message() << spec.name << " yaw " << yaw);
      const DetectionResult r = paper.detect(f.image.bgr, spec);
      ASSERT_TRUE(r.found()) << to_string(r.failure) << ": " << r.detail;
      const auto& d = r.markers.front();
      for (const auto& c : d.corners_px) {
        EXPECT_EQ(c.x(), std::round(c.x()));
        EXPECT_EQ(c.y(), std::round(c.y()));
      }
      const double rms = corner_rms(d.corners_px, f.image.markers[0].corners_px, spec.symmetry_deg);
      EXPECT_LT(rms, 2.5);
      EXPECT_GT(rms, 0.05) << "integer vertices cannot be as close as the sub-pixel corners";
      if (spec.key) {
        EXPECT_EQ(testing::truth_index_of_p1(d.corners_px, f.image.markers[0].corners_px), 0);
      }
    }
  }
}

TEST(PaperMethod, NamesTheSameFailures) {
  DetectorOptions o;
  o.method = DetectionMethod::paper;
  const Detector paper(testing::paper_camera(), o);
  const MarkerSpec spec = square60();
  const cv::Mat empty(1280, 720, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_EQ(paper.detect(empty, spec).failure, DetectionFailure::no_marker);
  ViewParams v;
  v.distance_mm = 250;
  v.offset_u_px = -300;  // the marker's centre 80 px from the left edge: cut
  const Frame f = render(spec, v, 2.0, 0.7, 3);
  EXPECT_EQ(paper.detect(f.image.bgr, spec).failure, DetectionFailure::touching_border);
}

bool same_corners(const MarkerDetection& a, const MarkerDetection& b) {
  for (int i = 0; i < 4; ++i)
    if (a.corners_px[i] != b.corners_px[i]) return false;
  return true;
}

// A marker whose luma is about the table's (this pink: Y' 167 against 171) has no luma edge to
// measure: its edges are measured on colour, exactly as the colour channel would.
TEST(EdgeChannel, AMarkerAsBrightAsTheTableIsMeasuredOnColour) {
  const MarkerSpec spec = testing::square_spec();
  ViewParams v;
  v.tilt_deg = 15;
  v.yaw_deg = 20;
  const Frame f = render(spec, v, 2.0, 0.7, 41, {130, 130, 255});
  const auto on_luma = detector().detect(f.image.bgr, spec);
  const auto on_colour = colour_detector().detect(f.image.bgr, spec);
  ASSERT_TRUE(on_luma.found()) << on_luma.detail;
  ASSERT_TRUE(on_colour.found()) << on_colour.detail;
  EXPECT_TRUE(same_corners(on_luma.markers[0], on_colour.markers[0]));
  // The red marker (Y' 88) is measured on luma: other corners from the same kind of frame.
  const Frame red = render(spec, v, 2.0, 0.7, 41);
  const auto red_luma = detector().detect(red.image.bgr, spec);
  const auto red_colour = colour_detector().detect(red.image.bgr, spec);
  ASSERT_TRUE(red_luma.found() && red_colour.found());
  EXPECT_FALSE(same_corners(red_luma.markers[0], red_colour.markers[0]));
}

// A light marker on a dark table: luma rises into the marker (the other slope of the table).
TEST(EdgeChannel, ALightMarkerOnADarkTableIsMeasuredOnLuma) {
  MarkerSpec spec = testing::square_spec();
  spec.appearance = Appearance::light_on_dark;
  auto scene = testing::single_marker_scene(spec, {215, 220, 225});
  scene.table.colour_bgr = {50, 48, 46};
  scene.patches.back().key_colour_bgr = scene.table.colour_bgr;
  for (int k = 0; k < 4; ++k) {
    ViewParams v;
    v.distance_mm = 220 + 25 * k;
    v.tilt_deg = 10 * k;
    v.tilt_axis_deg = 70 * k;
    v.yaw_deg = -40 + 33 * k;
    const auto out = renderer().render(scene, testing::view_pose(v, renderer().camera()),
                                       testing::effects(2.0, 0.7, 60 + k));
    SCOPED_TRACE(::testing::Message() << "view " << k);
    const auto on_luma = detector().detect(out.bgr, spec);
    const auto on_colour = colour_detector().detect(out.bgr, spec);
    ASSERT_TRUE(on_luma.found()) << on_luma.detail;
    ASSERT_TRUE(on_colour.found()) << on_colour.detail;
    EXPECT_FALSE(same_corners(on_luma.markers[0], on_colour.markers[0]));
    EXPECT_LT(
        corner_rms(on_luma.markers[0].corners_px, out.markers[0].corners_px, spec.symmetry_deg),
        0.05);
  }
}

}  // namespace
}  // namespace parapick::vision
