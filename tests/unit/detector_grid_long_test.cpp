// The exhaustive grid (label "long"): every combination of distance 150-600 mm, tilt 0-45 degrees,
// eight yaws, noise 0/2/4 and blur 0.7/1.5 — 576 rendered frames. The fast suite samples the same
// space; this one leaves no corner of it out.
#include <gtest/gtest.h>

#include "lib/vision/detector.hpp"
#include "tests/support/corner_match.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

using geometry::rad_to_deg;

struct Case {
  double distance;
  double noise;
};

class LongGrid : public ::testing::TestWithParam<Case> {};

TEST_P(LongGrid, EveryTiltYawAndBlur) {
  static const sim::Renderer renderer(testing::paper_camera());
  // Both edge channels on the same frames (full-resolution chroma: no JPEG here). Colour holds the
  // original bounds; luma, the default for webcams, carries 1.6-2x the noise for this red marker on
  // grey (bench/RESULTS.md, "Camera response"), so its bounds are 1.6x wider, up to noise 2. At
  // noise 4 (4 grey levels of light, on a marker side whose green and blue sit near 5) luma loses
  // sides to "not straight" now and then: only colour is held to the grid there.
  static const Detector luma_detector(testing::paper_camera());
  static const Detector colour_detector(testing::paper_camera(), [] {
    DetectorOptions o;
    o.edge_channel = EdgeChannel::colour;
    return o;
  }());
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  const auto [distance, noise] = GetParam();
  double worst = 0;
  for (double tilt : {0.0, 25.0, 45.0})
    for (int yaw = 0; yaw < 360; yaw += 45)
      for (double blur : {0.7, 1.5}) {
        testing::ViewParams v;
        v.distance_mm = distance;
        v.tilt_deg = tilt;
        v.tilt_axis_deg = yaw * 0.7 + 10;
        v.yaw_deg = yaw + 7;
        v.offset_u_px = 0.2 * yaw - 30;
        v.offset_v_px = 100 - 0.5 * yaw;
        const auto out = renderer.render(
            scene, testing::view_pose(v, renderer.camera()),
            testing::effects(noise, blur, static_cast<std::uint64_t>(yaw * 7 + tilt)));
        SCOPED_TRACE(::testing::Message()
                     << "tilt " << tilt << " yaw " << v.yaw_deg << " blur " << blur);
        for (const bool luma : {false, true}) {
          if (luma && noise > 2) continue;
          SCOPED_TRACE(luma ? "edges on luma" : "edges on colour");
          const double widen = luma ? 1.6 : 1.0;
          const Detector& detector = luma ? luma_detector : colour_detector;
          const auto r = detector.detect(out.bgr, spec);
          ASSERT_TRUE(r.found()) << to_string(r.failure) << ": " << r.detail;
          int shift = 0;
          const double rms =
              testing::corner_rms(r.markers[0].corners_px, out.markers[0].corners_px, 90, &shift);
          if (!luma) worst = std::max(worst, rms);
          // A few hundredths of a pixel in the working range; the far, steep, soft corner of the
          // grid (600 mm, 45 degrees, blur 1.5, noise 4: a 70 x 50 px quadrilateral) reaches about
          // 0.2 px.
          EXPECT_LT(rms, (0.05 + 0.05 * (distance / 200.0) * blur) * widen);
          const auto truth = testing::matched_truth_pose(out.markers[0].cam_T_marker, shift);
          const auto est = estimate_pose(r.markers[0].corners_undistorted_px, spec,
                                         detector.camera(), PoseMethod::ippe);
          EXPECT_LT(rad_to_deg(geometry::z_axis_angle_between(est.linear(), truth.linear())),
                    testing::tilt_bound_deg(distance) * widen);
          EXPECT_LT(std::abs(est.translation().z() - truth.translation().z()), 0.002 * distance);
        }
      }
  RecordProperty("worst_corner_rms_px", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(DistanceNoise, LongGrid,
                         ::testing::Values(Case{150, 0}, Case{150, 2}, Case{150, 4}, Case{250, 0},
                                           Case{250, 2}, Case{250, 4}, Case{400, 0}, Case{400, 2},
                                           Case{400, 4}, Case{600, 0}, Case{600, 2}, Case{600, 4}),
                         [](const auto& param_info) {
                           return "d" +
                                  std::to_string(static_cast<int>(param_info.param.distance)) +
                                  "_noise" +
                                  std::to_string(static_cast<int>(param_info.param.noise));
                         });

}  // namespace
}  // namespace parapick::vision
