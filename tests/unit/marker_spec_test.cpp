#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lib/vision/marker_spec.hpp"
#include "tests/support/views.hpp"

namespace parapick::vision {
namespace {

using ::testing::HasSubstr;

std::string first_problem(const MarkerSpec& s) {
  const auto p = validate(s);
  return p.empty() ? "" : p.front().key + ": " + p.front().message;
}

TEST(MarkerSpec, ShippedShapesAreValid) {
  for (const auto& s : {testing::square_spec(), testing::rectangle_spec(), testing::skewed_spec(),
                        testing::keyed_spec()})
    EXPECT_EQ(first_problem(s), "") << s.name;
}

TEST(MarkerSpec, CornersFromSizeFollowTheDesignOrder) {
  const auto c = MarkerSpec::corners_from_size(60, 40, 0);
  EXPECT_EQ(c[0], Eigen::Vector2d(-30, -20));  // p1 top-left
  EXPECT_EQ(c[1], Eigen::Vector2d(30, -20));   // p2 top-right
  EXPECT_EQ(c[2], Eigen::Vector2d(30, 20));    // p3 bottom-right
  EXPECT_EQ(c[3], Eigen::Vector2d(-30, 20));   // p4 bottom-left
  MarkerSpec s = testing::rectangle_spec();
  EXPECT_NEAR(s.area_mm2(), 70 * 45, 1e-9);
  s.corners_mm = MarkerSpec::corners_from_size(60, 40, 20);
  EXPECT_NEAR(s.area_mm2(), 60 * 40, 1e-9);  // skew keeps the area
}

TEST(MarkerSpec, RejectsANonParallelogram) {
  MarkerSpec s = testing::square_spec();
  s.corners_mm[2] += Eigen::Vector2d(3, 0);
  s.corners_mm[0] -= Eigen::Vector2d(0, 0);
  EXPECT_THAT(first_problem(s), HasSubstr("not a parallelogram"));
  EXPECT_THAT(first_problem(s), HasSubstr("x1-x2+x3-x4 = 3"));
}

TEST(MarkerSpec, RejectsZeroAndNegativeAreaAndWrongOrder) {
  MarkerSpec s = testing::rectangle_spec();
  s.corners_mm = MarkerSpec::corners_from_size(0, 40, 0);
  EXPECT_THAT(first_problem(s), HasSubstr("area 0"));
  s.corners_mm = testing::rectangle_spec().corners_mm;
  std::swap(s.corners_mm[1], s.corners_mm[3]);  // counter-clockwise as seen by the camera
  EXPECT_THAT(first_problem(s), HasSubstr("wrong way round"));
}

TEST(MarkerSpec, RejectsOffCentreCorners) {
  MarkerSpec s = testing::rectangle_spec();
  for (auto& c : s.corners_mm) c += Eigen::Vector2d(5, 0);
  EXPECT_THAT(first_problem(s), HasSubstr("centred on [5, 0]"));
}

TEST(MarkerSpec, RejectsAnEmptyColourRange) {
  MarkerSpec s = testing::square_spec();
  s.colour.hue_lo_deg = s.colour.hue_hi_deg = 30;
  EXPECT_THAT(first_problem(s), HasSubstr("empty range"));
  s = testing::square_spec();
  s.colour.saturation_lo = 0.8;
  s.colour.saturation_hi = 0.2;
  EXPECT_THAT(first_problem(s), HasSubstr("appearance.colour.saturation"));
}

TEST(MarkerSpec, SymmetryMustMatchTheShape) {
  MarkerSpec s = testing::rectangle_spec();
  s.symmetry_deg = 90;
  EXPECT_THAT(first_problem(s), HasSubstr("only for a square"));
  s.symmetry_deg = 360;
  EXPECT_THAT(first_problem(s), HasSubstr("needs an orientation key"));
  s.symmetry_deg = 45;
  EXPECT_THAT(first_problem(s), HasSubstr("45 is not allowed"));
  s = testing::keyed_spec();
  s.symmetry_deg = 180;
  EXPECT_THAT(first_problem(s), HasSubstr("not allowed with a key"));
}

TEST(MarkerSpec, KeyMustSitWellInside) {
  MarkerSpec s = testing::keyed_spec();
  s.key->centre_mm = {-22, -22};
  EXPECT_THAT(first_problem(s), HasSubstr("key.centre_mm"));
}

}  // namespace
}  // namespace parapick::vision
