// The corner ordering at every yaw, for every shape (label "long": with the release build only;
// under AddressSanitizer these 144 rendered frames took 72 s, and the detector's other tests run
// there). The fast suite checks the ordering at a few yaws (DetectorOrder).
#include <gtest/gtest.h>

#include <cmath>

#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "tests/support/corner_match.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

using geometry::deg_to_rad;
using geometry::rad_to_deg;
using testing::corner_rms;
using testing::ViewParams;

// As detector_test.cpp's bound: luma carries 1.6-2x the colour difference's noise.
constexpr double kLumaNoiseFactor = 1.6;

struct SpecCase {
  const char* name;
  MarkerSpec (*make)();
  cv::Vec3d colour;
};

MarkerSpec square60() {
  return testing::square_spec();
}

class EveryYaw : public ::testing::TestWithParam<SpecCase> {};

// At every yaw the order is the one DESIGN.md asks for: the equivalent ordering with the smallest
// |e5| (and for a keyed marker, the one true ordering), so e5 equals the true yaw wrapped by the
// symmetry.
TEST_P(EveryYaw, OrderFollowsTheSymmetry) {
  static const vision::CameraModel camera = testing::paper_camera();
  static const sim::Renderer renderer(camera);
  static const Detector detector(camera);
  const MarkerSpec spec = GetParam().make();
  for (int yaw = -175; yaw <= 180; yaw += 10) {
    ViewParams v;
    v.distance_mm = 260;
    v.tilt_deg = 12;
    v.tilt_axis_deg = yaw * 1.7;
    v.yaw_deg = yaw + 1.0;  // never exactly on a symmetry boundary
    const auto image = renderer.render(
        testing::single_marker_scene(spec, GetParam().colour), testing::view_pose(v, camera),
        testing::effects(2.0, 0.7, static_cast<std::uint64_t>(500 + yaw)));
    const auto& truth = image.markers.at(0);
    SCOPED_TRACE(::testing::Message() << spec.name << " yaw " << v.yaw_deg);
    const DetectionResult r = detector.detect(image.bgr, spec);
    ASSERT_TRUE(r.found()) << to_string(r.failure) << ": " << r.detail;
    const auto& d = r.markers.front();
    EXPECT_LT(corner_rms(d.corners_px, truth.corners_px, spec.symmetry_deg),
              0.05 * kLumaNoiseFactor);
    // Of the orderings the symmetry makes equivalent, the chosen one turns p1->p2 least from
    // theta_g = 0 (under perspective adjacent sides are not exactly 90 degrees apart, so this is
    // not the same as |angle| <= symmetry / 2) ...
    const auto& u = d.corners_undistorted_px;
    auto side_angle = [&](int k) {
      const auto& a = u[k % 4];
      const auto& b = u[(k + 1) % 4];
      return std::abs(std::atan2(b.y() - a.y(), b.x() - a.x()));
    };
    for (int k = spec.symmetry_deg / 90; k < 4; k += spec.symmetry_deg / 90)
      EXPECT_LE(side_angle(0), side_angle(k));
    // ... and e5 is the true turn modulo the symmetry (the tilt bends the apparent angle a little).
    const ImageErrors e = image_errors(u, spec, camera, {0.0, 260});
    EXPECT_NEAR(rad_to_deg(geometry::wrap_angle(e.e5 - deg_to_rad(v.yaw_deg), spec.symmetry_rad())),
                0.0, 4.0);
    if (spec.key) {
      EXPECT_EQ(testing::truth_index_of_p1(d.corners_px, truth.corners_px), 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, EveryYaw,
    ::testing::Values(SpecCase{"square", &square60, {40, 40, 200}},
                      SpecCase{"rectangle", &testing::rectangle_spec, {200, 95, 30}},
                      SpecCase{"skewed", &testing::skewed_spec, {60, 170, 40}},
                      SpecCase{"keyed", &testing::keyed_spec, {45, 45, 45}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace parapick::vision
