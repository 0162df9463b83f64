// The learned first-move correction: the table's arithmetic on a known systematic error, and the
// file it is kept in.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lib/config/config_error.hpp"
#include "lib/config/corrections_file.hpp"
#include "lib/control/learned_correction.hpp"

namespace parapick::control {
namespace {

using geometry::deg_to_rad;
using geometry::Pose;

// The arm executes the camera move commanded times E; the look after it sees (L E)^-1.
Pose residual_after(const Pose& applied, const Pose& e) {
  return (applied * e).inverse();
}

const LearnConfig kOn{.enabled = true};

const Pose kError = geometry::make_pose(
    geometry::rot_x(deg_to_rad(0.3)) * geometry::rot_z(deg_to_rad(-0.2)), {0.8, -0.5, 0.3});

TEST(CorrectionTable, ConvergesOnAConstantErrorAndThenLeavesNoResidual) {
  CorrectionTable t(kOn);
  EXPECT_FALSE(t.correction("pick/a", 7));
  for (int i = 0; i < 12; ++i) {
    const Pose applied = t.correction("pick/a", 7).value_or(Pose::Identity());
    ASSERT_TRUE(t.learn("pick/a", 7, applied, residual_after(applied, kError)));
  }
  const Pose l = *t.correction("pick/a", 7);
  const MoveSize left = size_of(residual_after(l, kError));
  EXPECT_LT(left.mm, 1e-3);
  EXPECT_LT(left.deg, 1e-3);
  EXPECT_EQ(t.entries().at("pick/a").samples, 12);
  // The first sample is taken whole; later ones move half the way (rate 0.5).
  CorrectionTable one(kOn);
  one.learn("k", 1, Pose::Identity(), residual_after(Pose::Identity(), kError));
  EXPECT_LT(size_of(residual_after(*one.correction("k", 1), kError)).mm, 1e-9);
}

TEST(CorrectionTable, AnOutlierIsNotLearnedAndAnotherContextStartsAfresh) {
  CorrectionTable t(kOn);
  t.learn("pick/a", 7, Pose::Identity(), residual_after(Pose::Identity(), kError));
  const Pose before = *t.correction("pick/a", 7);
  const Pose knocked =
      geometry::make_pose(Eigen::Matrix3d::Identity(), {5.0, 0, 0});  // 5 mm > 3 mm
  EXPECT_FALSE(t.learn("pick/a", 7, before, knocked));
  EXPECT_TRUE(t.correction("pick/a", 7)->isApprox(before));
  const Pose turned =
      geometry::make_pose(geometry::rot_z(deg_to_rad(2.0)), {0, 0, 0});  // 2 deg > 1.5 deg
  EXPECT_FALSE(t.learn("pick/a", 7, before, turned));
  // Another calibration or station: the old correction is not used, and is dropped.
  EXPECT_FALSE(t.correction("pick/a", 8));
  EXPECT_TRUE(t.entries().empty());
  // Disabled: nothing is applied or learned.
  CorrectionTable off(LearnConfig{.enabled = false});
  EXPECT_FALSE(off.learn("pick/a", 7, Pose::Identity(), residual_after(Pose::Identity(), kError)));
  EXPECT_FALSE(off.correction("pick/a", 7));
}

TEST(CorrectionsFile, RoundTripsAndADamagedFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("parapick-corrections-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "corrections.json").string();
  CorrectionTable t(kOn);
  t.learn("place/t1", 0xabcdef0123456789ull, Pose::Identity(),
          residual_after(Pose::Identity(), kError));
  t.learn("pick/a", 42, Pose::Identity(), residual_after(Pose::Identity(), kError.inverse()));
  config::write_corrections(path, t);
  CorrectionTable back(kOn);
  ASSERT_TRUE(config::read_corrections(path, back));
  ASSERT_EQ(back.entries().size(), 2u);
  for (const auto& [key, c] : t.entries()) {
    const auto& b = back.entries().at(key);
    EXPECT_EQ(b.context, c.context) << key;
    EXPECT_EQ(b.samples, c.samples) << key;
    EXPECT_TRUE(b.cam_T_correction.isApprox(c.cam_T_correction, 1e-9)) << key;
  }
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::none);
  CorrectionTable none(kOn);
  EXPECT_FALSE(config::read_corrections((dir / "absent.json").string(), none));
  std::ofstream(path) << "{\"schema\": \"parapick.corrections/1\", \"corrections\": {\"pick/a\": "
                         "{\"context\": \"zz\"}}}\n";
  try {
    config::read_corrections(path, none);
    ADD_FAILURE() << "a damaged file was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("damaged corrections file"));
  }
  // Finite but absurd (1e200 degrees would turn into a NaN rotation): damage, named.
  std::ofstream(path) << "{\"schema\": \"parapick.corrections/1\", \"corrections\": {\"pick/a\": "
                         "{\"context\": \"2a\", "
                         "\"samples\": 3, \"t_mm\": [0, 0, 0], \"r_deg\": [1e200, 0, 0]}}}\n";
  try {
    config::read_corrections(path, none);
    ADD_FAILURE() << "an absurd correction was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("corrections.pick/a"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("under 30 degrees"));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace parapick::control
