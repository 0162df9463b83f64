// The learned placement offset: the table's arithmetic on a known systematic error with noise and
// a knock, its limits, and the file it is kept in.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "lib/config/config_error.hpp"
#include "lib/config/corrections_file.hpp"
#include "lib/control/placement_offset.hpp"
#include "lib/geometry/pose.hpp"

namespace parapick::control {
namespace {

using geometry::deg_to_rad;

// What the look after release sees when a release commanded with C lands E further on.
PlanarOffset seen_after(const PlanarOffset& c, const PlanarOffset& e) {
  return compose(c, e);
}

const PlanarOffset kPlacementError{0.18, -0.12, deg_to_rad(0.05)};

TEST(PlanarOffset, ComposesAndInvertsAsRigidMotionsInAPlane) {
  const PlanarOffset a{1.0, 2.0, deg_to_rad(90)}, b{3.0, 0.0, deg_to_rad(10)};
  const PlanarOffset ab = compose(a, b);
  EXPECT_NEAR(ab.x_mm, 1.0, 1e-12);  // b's x turned by a's quarter turn is +y
  EXPECT_NEAR(ab.y_mm, 5.0, 1e-12);
  EXPECT_NEAR(geometry::rad_to_deg(ab.yaw_rad), 100.0, 1e-12);
  const PlanarOffset none = compose(a, inverse(a));
  EXPECT_NEAR(none.mm(), 0.0, 1e-12);
  EXPECT_NEAR(none.deg(), 0.0, 1e-12);
}

TEST(PlacementTable, TheNextReleaseCancelsTheErrorAndAKnockDoesNotMoveTheMedian) {
  PlacementTable t;
  EXPECT_FALSE(t.correction("place/t/a", 7));
  // Noise of +-0.03 mm around the error, and one knock of 0.8 mm (under the learn limit).
  const double noise[] = {0.03, -0.02, 0.0, 0.01, -0.03, 0.02};
  for (int i = 0; i < 6; ++i) {
    const PlanarOffset c = t.correction("place/t/a", 7).value_or(PlanarOffset{});
    PlanarOffset e = kPlacementError;
    e.x_mm += noise[i];
    if (i == 3) e.y_mm += 0.8;
    ASSERT_TRUE(t.learn("place/t/a", 7, c, seen_after(c, e))) << i;
  }
  const PlanarOffset c = *t.correction("place/t/a", 7);
  const PlanarOffset left = seen_after(c, kPlacementError);
  EXPECT_LT(left.mm(), 0.02);  // the median's noise, not the knock's 0.8 / 6
  EXPECT_LT(left.deg(), 1e-6);
  EXPECT_EQ(t.entries().at("place/t/a").errors.size(), 6u);
  // The window: the oldest go first.
  for (int i = 0; i < 10; ++i) t.learn("place/t/a", 7, c, seen_after(c, kPlacementError));
  EXPECT_EQ(t.entries().at("place/t/a").errors.size(), static_cast<std::size_t>(t.config().window));
}

TEST(PlacementTable, ASlipIsNotLearnedTheCorrectionIsCappedAndAnotherContextStartsAfresh) {
  PlacementTable t;
  EXPECT_FALSE(t.learn("k", 1, {}, {1.2, 0.0, 0.0}));              // 1.2 mm > 1 mm: a slip
  EXPECT_FALSE(t.learn("k", 1, {}, {0.0, 0.0, deg_to_rad(1.5)}));  // 1.5 degrees > 1
  EXPECT_TRUE(t.entries().empty());
  // Learned with a correction already applied, a measured 0.3 mm is an error of 1.2 mm: a slip.
  EXPECT_FALSE(t.learn("k", 1, {-0.9, 0.0, 0.0}, {0.3, 0.0, 0.0}));
  {  // the cap
    PlacementTable capped(PlacementLearnConfig{.cap_mm = 0.5, .cap_deg = 0.2});
    ASSERT_TRUE(capped.learn("k", 1, {}, {0.9, 0.0, deg_to_rad(0.6)}));
    const PlanarOffset c = *capped.correction("k", 1);
    EXPECT_NEAR(c.mm(), 0.5, 1e-12);
    EXPECT_NEAR(c.deg(), 0.2, 1e-12);
  }
  ASSERT_TRUE(t.learn("k", 1, {}, kPlacementError));
  EXPECT_FALSE(t.correction("k", 2));  // another calibration or station: not used, and dropped
  EXPECT_TRUE(t.entries().empty());
  PlacementTable off(PlacementLearnConfig{.enabled = false});
  EXPECT_FALSE(off.learn("k", 1, {}, kPlacementError));
  EXPECT_FALSE(off.correction("k", 1));
}

TEST(PlacementsFile, RoundTripsAndADamagedFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("parapick-placements-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "placements.json").string();
  PlacementTable t;
  t.learn("place/slot_red/red_block", 0xabcdef0123456789ull, {}, kPlacementError);
  t.learn("place/slot_red/red_block", 0xabcdef0123456789ull, {}, inverse(kPlacementError));
  t.learn("place/slot_blue/blue_block", 42, {}, kPlacementError);
  config::write_placements(path, t);
  PlacementTable back;
  ASSERT_TRUE(config::read_placements(path, back));
  ASSERT_EQ(back.entries().size(), 2u);
  for (const auto& [key, p] : t.entries()) {
    const auto& b = back.entries().at(key);
    EXPECT_EQ(b.context, p.context) << key;
    ASSERT_EQ(b.errors.size(), p.errors.size()) << key;
    for (std::size_t i = 0; i < p.errors.size(); ++i) {
      EXPECT_NEAR(b.errors[i].x_mm, p.errors[i].x_mm, 1e-12);
      EXPECT_NEAR(b.errors[i].y_mm, p.errors[i].y_mm, 1e-12);
      EXPECT_NEAR(b.errors[i].yaw_rad, p.errors[i].yaw_rad, 1e-12);
    }
  }
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::none);
  PlacementTable none;
  EXPECT_FALSE(config::read_placements((dir / "absent.json").string(), none));
  std::ofstream(path) << "{\"schema\": \"parapick.placements/1\", \"placements\": {\"place/t/a\": "
                         "{\"context\": \"2a\", "
                         "\"errors\": [[0.1, 0.0, 1e9]]}}}\n";
  try {
    config::read_placements(path, none);
    ADD_FAILURE() << "an absurd offset was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placements.place/t/a"));
  }
  std::ofstream(path) << "{\"schema\": \"parapick.corrections/1\", \"corrections\": {}}\n";
  EXPECT_THROW(config::read_placements(path, none), config::ConfigError);  // the other file
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace parapick::control
