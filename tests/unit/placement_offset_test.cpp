// The learned placement offset: the table's arithmetic on a known systematic error with noise and
// a knock, its limits, and the file it is kept in.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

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

TEST(PlacementTable, TheNextReleaseCancelsTheErrorAndAKnockIsLeftOut) {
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
  EXPECT_LT(left.mm(), 0.02);  // the noise, not the knock's 0.8 / 6
  EXPECT_LT(left.deg(), 1e-6);
  EXPECT_EQ(t.entries().at("place/t/a").samples.size(), 6u);
  // The window: the oldest go first.
  for (int i = 0; i < 10; ++i) t.learn("place/t/a", 7, c, seen_after(c, kPlacementError));
  EXPECT_EQ(t.entries().at("place/t/a").samples.size(),
            static_cast<std::size_t>(t.config().window));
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

// The error as the simulated cell makes it: a constant, and a part that turns with the tool's
// turn at the grasp (0.3 mm per radian, about 0.05 mm over the parts' +-10 degrees); and, as where
// the targets turn too, one with the turn at the release.
PlanarOffset error_at(const ReleaseYaws& at) {
  PlanarOffset e = kPlacementError;
  e.x_mm += 0.3 * at.pick_rad;
  e.y_mm += -0.2 * at.pick_rad + 0.25 * at.place_rad;
  e.yaw_rad += 0.004 * at.place_rad;
  return e;
}

TEST(PlacementTable, TheErrorThatTurnsWithTheToolIsPredictedAtTheNextTurn) {
  PlacementTable t;
  PlacementTable mean_only;  // the same samples learned without their turns
  // The two turns vary apart (a fit that swapped them would fail).
  const double pick_deg[] = {-8, 3, 9, -2, 6, -9};
  const double place_deg[] = {5, -7, 2, 8, -4, -1};
  const double noise[] = {0.004, -0.003, 0.0, 0.003, -0.004, 0.002};
  for (int i = 0; i < 6; ++i) {
    const ReleaseYaws at{deg_to_rad(pick_deg[i]), deg_to_rad(place_deg[i])};
    PlanarOffset e = error_at(at);
    e.x_mm += noise[i];
    ASSERT_TRUE(t.learn("k", 1, {}, e, at));
    ASSERT_TRUE(mean_only.learn("k", 1, {}, e));
  }
  for (const auto& [next, next_place] : {std::pair{-8.5, 6.0}, {0.5, -6.5}, {8.5, 1.0}}) {
    const ReleaseYaws at{deg_to_rad(next), deg_to_rad(next_place)};
    const PlanarOffset left = compose(*t.correction("k", 1, at), error_at(at));
    const PlanarOffset left_mean = compose(*mean_only.correction("k", 1, at), error_at(at));
    EXPECT_LT(left.mm(), 0.012) << next;  // the ridge shrinks the slope a little, and the noise
    EXPECT_LT(left.deg(), 0.01) << next;  // a constant would leave 0.02-0.03
    if (std::abs(next) > 5) {
      EXPECT_GT(left_mean.mm(), 0.04) << next;  // what a constant leaves
    }
  }
  // Turns that do not vary say nothing of a slope: the mean, wherever the next release is.
  PlacementTable same;
  for (int i = 0; i < 4; ++i) same.learn("k", 1, {}, error_at({0.1, 0.0}), ReleaseYaws{0.1, 0.0});
  EXPECT_LT(compose(*same.correction("k", 1, ReleaseYaws{-0.1, 0.0}), error_at({0.1, 0.0})).mm(),
            1e-9);
  // Turns through +-180 degrees are continuous: samples at 179 and -179 degrees are 2 apart.
  // (No ridge here, so that the slope is the data's.)
  PlacementTable round(PlacementLearnConfig{.yaw_ridge_rad2 = 1e-12});
  auto across = [](double d) {
    return 0.5 * geometry::wrap_angle(deg_to_rad(d) - std::numbers::pi);
  };
  for (const double d : {176.0, 179.0, -179.0, -176.0})
    round.learn("k", 1, {}, {across(d), 0, 0}, ReleaseYaws{deg_to_rad(d), 0.0});
  EXPECT_NEAR(round.correction("k", 1, ReleaseYaws{deg_to_rad(178.0), 0.0})->x_mm, -across(178.0),
              1e-6);
  // Beyond the turns sampled, the slope is not followed further.
  EXPECT_NEAR(round.correction("k", 1, ReleaseYaws{deg_to_rad(150.0), 0.0})->x_mm, -across(176.0),
              1e-6);
}

TEST(PlacementTable, AKnockAtTheEdgeOfTheTurnsDoesNotTiltTheSlope) {
  PlacementTable t, without;  // `without` never saw the knock
  const double pick_deg[] = {-6, 4, -1, 7, 10};
  for (int i = 0; i < 5; ++i) {
    const ReleaseYaws at{deg_to_rad(pick_deg[i]), 0.0};
    PlanarOffset e = error_at(at);
    if (i == 4) e.x_mm += 0.6;  // knocked, at the widest turn: a slope would lean on it most
    ASSERT_TRUE(t.learn("k", 1, {}, e, at));
    if (i != 4) {
      ASSERT_TRUE(without.learn("k", 1, {}, e, at));
    }
  }
  const ReleaseYaws at{deg_to_rad(-5.0), 0.0};
  const PlanarOffset c = *t.correction("k", 1, at), c_without = *without.correction("k", 1, at);
  EXPECT_NEAR(c.x_mm, c_without.x_mm, 1e-12);
  EXPECT_NEAR(c.y_mm, c_without.y_mm, 1e-12);
  EXPECT_LT(compose(c, error_at(at)).mm(), 0.02);  // 4 samples over 13 degrees: the ridge's share
}

TEST(PlacementsFile, RoundTripsAndADamagedFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("parapick-placements-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "placements.json").string();
  PlacementTable t;
  t.learn("place/slot_red/red_block", 0xabcdef0123456789ull, {}, kPlacementError);
  t.learn("place/slot_red/red_block", 0xabcdef0123456789ull, {}, inverse(kPlacementError),
          ReleaseYaws{deg_to_rad(-171.5), deg_to_rad(93.25)});
  t.learn("place/slot_blue/blue_block", 42, {}, kPlacementError);
  config::write_placements(path, t);
  PlacementTable back;
  ASSERT_TRUE(config::read_placements(path, back));
  ASSERT_EQ(back.entries().size(), 2u);
  for (const auto& [key, p] : t.entries()) {
    const auto& b = back.entries().at(key);
    EXPECT_EQ(b.context, p.context) << key;
    ASSERT_EQ(b.samples.size(), p.samples.size()) << key;
    for (std::size_t i = 0; i < p.samples.size(); ++i) {
      EXPECT_NEAR(b.samples[i].error.x_mm, p.samples[i].error.x_mm, 1e-12);
      EXPECT_NEAR(b.samples[i].error.y_mm, p.samples[i].error.y_mm, 1e-12);
      EXPECT_NEAR(b.samples[i].error.yaw_rad, p.samples[i].error.yaw_rad, 1e-12);
      ASSERT_EQ(b.samples[i].yaws.has_value(), p.samples[i].yaws.has_value()) << key << i;
      if (p.samples[i].yaws) {
        EXPECT_NEAR(b.samples[i].yaws->pick_rad, p.samples[i].yaws->pick_rad, 1e-12);
        EXPECT_NEAR(b.samples[i].yaws->place_rad, p.samples[i].yaws->place_rad, 1e-12);
      }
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
  // A context that is not a digest is damage, not the digest of its first hex digits.
  std::ofstream(path) << "{\"schema\": \"parapick.placements/1\", \"placements\": {\"place/t/a\": "
                         "{\"context\": \"2azz\", \"errors\": [[0.1, -0.2, 0.05]]}}}\n";
  try {
    config::read_placements(path, none);
    ADD_FAILURE() << "a context of '2azz' was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placements.place/t/a.context"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'2azz' is not a digest"));
  }
  // A file written before the turns were kept: read, its samples without turns.
  std::ofstream(path) << "{\"schema\": \"parapick.placements/1\", \"placements\": {\"place/t/a\": "
                         "{\"context\": \"2a\", \"errors\": [[0.1, -0.2, 0.05]]}}}\n";
  PlacementTable old;
  ASSERT_TRUE(config::read_placements(path, old));
  ASSERT_EQ(old.entries().at("place/t/a").samples.size(), 1u);
  EXPECT_FALSE(old.entries().at("place/t/a").samples[0].yaws);
  EXPECT_NEAR(old.correction("place/t/a", 0x2a, ReleaseYaws{0.3, 0.1})->x_mm, -0.1, 1e-3);
  // Four numbers is neither form.
  std::ofstream(path) << "{\"schema\": \"parapick.placements/1\", \"placements\": {\"place/t/a\": "
                         "{\"context\": \"2a\", \"errors\": [[0.1, -0.2, 0.05, 3]]}}}\n";
  try {
    config::read_placements(path, none);
    ADD_FAILURE() << "a sample of four numbers was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placements.place/t/a"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("pick turn deg"));
  }
  std::ofstream(path) << "{\"schema\": \"parapick.corrections/1\", \"corrections\": {}}\n";
  EXPECT_THROW(config::read_placements(path, none), config::ConfigError);  // the other file
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace parapick::control
