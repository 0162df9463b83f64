// The learned first-move correction: the table's fit on a known hand-eye error (one that changes
// with the move, as a real cell's does), its refinement of the look's tilt, and the file it is
// kept in.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "lib/config/config_error.hpp"
#include "lib/config/corrections_file.hpp"
#include "lib/control/alignment.hpp"
#include "lib/control/learned_correction.hpp"

namespace parapick::control {
namespace {

using geometry::deg_to_rad;
using geometry::Pose;

const LearnConfig kOn{.enabled = true};

PoseResidual residual_of(const Pose& cam_T_marker, const Pose& cam_T_goal) {
  return residual(cam_T_marker, cam_T_goal, 2.0 * 3.141592653589793);
}

// A cell whose hand-eye calibration is off by E: a camera move commanded as X is made as
// E^-1 X E (the tool is moved through the calibrated hand-eye, the camera rides on the true one),
// so its error changes with the move. The look after the first move, aimed at the goal G from a
// marker seen at M (the ideal move C = M G^-1), sees R = (E^-1 C L E)^-1 C.
const Pose kHandEye = geometry::make_pose(
    geometry::rot_x(deg_to_rad(0.3)) * geometry::rot_z(deg_to_rad(-0.25)), {0.6, -0.5, 0.6});

Pose made(const Pose& commanded) {
  return kHandEye.inverse() * commanded * kHandEye;
}

struct Station {
  std::string key;
  Pose goal;
  Pose look_at;  ///< where the look pose sees the marker before the scatter
};

// A station's i-th alignment: the marker scattered a few mm and degrees on its plane (times
// `spread`).
Pose scattered(const Station& s, int i, double spread = 1.0) {
  const double yaw = deg_to_rad(std::sin(1.7 * i + s.key.size()) * 9.0 * spread);
  const Eigen::Vector3d shift(6.0 * std::cos(2.3 * i), 5.0 * std::sin(1.1 * i + 0.5), 0.0);
  return s.look_at * geometry::make_pose(geometry::rot_z(yaw), spread * shift);
}

const std::vector<Station>& stations() {
  static const std::vector<Station> all = [] {
    std::vector<Station> v;
    const Pose tilted =
        geometry::make_pose(geometry::rot_x(deg_to_rad(0.3)), Eigen::Vector3d::Zero());
    for (auto [key, depth] : {std::pair{"pick/a", 200.0}, {"pick/b", 200.0}, {"place/t/a", 250.0}})
      v.push_back(
          {key, geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, depth}),
           geometry::make_pose(Eigen::Matrix3d::Identity(), {8.0, -5.0, depth + 60.0}) * tilted});
    return v;
  }();
  return all;
}

// One alignment at `s` through the table: its first move's residual as the marker sees it.
PoseResidual align(CorrectionTable& t, const Station& s, int i, bool learn = true,
                   double spread = 1.0) {
  const Pose seen = scattered(s, i, spread);
  const Pose aim_from = t.refine_look(s.key, 1, seen);
  const Pose c = aim_from * s.goal.inverse();
  const auto l = t.correction(s.key, 1, 9, c, s.goal);
  const Pose commanded = c * l.value_or(Pose::Identity());
  const Pose after = made(commanded).inverse() * seen;  // the marker seen after the move
  const Pose residual = after * s.goal.inverse();
  if (learn) t.learn(s.key, 1, 9, seen, commanded, l.value_or(Pose::Identity()), residual);
  return residual_of(after, s.goal);
}

TEST(CorrectionTable, FollowsAnErrorThatChangesWithTheMoveAndPoolsTheSlopesOverStations) {
  CorrectionTable t(kOn);
  // A station's first alignment has nothing to go by; its second has its own mean.
  const PoseResidual first = align(t, stations()[0], 0);
  EXPECT_GT(first.lateral_mm, 0.3) << "the error this table is for";
  for (int i = 0; i < 4; ++i)
    for (const auto& s : stations()) align(t, s, i + (s.key == "pick/a" ? 1 : 0));
  // From there on, at new places and turns: within a few um where the marker lands, and the
  // tilt no worse than the error's own (half of the predicted rotation is corrected).
  CorrectionTable mean_only(LearnConfig{.enabled = true, .ridge = 1e9});  // slopes held at 0
  for (int i = 0; i < 4; ++i)
    for (const auto& s : stations()) align(mean_only, s, i);
  double worst = 0, worst_mean_only = 0;
  for (int i = 5; i < 11; ++i)
    for (const auto& s : stations()) {
      const PoseResidual r = align(t, s, i, false);
      worst = std::max(worst, r.lateral_mm);
      EXPECT_LT(std::abs(r.depth_mm), 0.01) << s.key << " " << i;
      EXPECT_LT(r.tilt_deg, 0.1) << s.key << " " << i;
      worst_mean_only = std::max(worst_mean_only, align(mean_only, s, i, false).lateral_mm);
    }
  // What is left is the error's second order in the turn (9 degrees of scatter on 1 mm of
  // hand-eye offset: about 0.01 mm), which an affine fit cannot follow.
  EXPECT_LT(worst, 0.03) << "mean only: " << worst_mean_only;
  EXPECT_GT(worst_mean_only, 0.1) << "the slopes are what makes the difference";
  EXPECT_EQ(t.entries().at("pick/a").samples.size(), 5u);
}

TEST(CorrectionTable, KeepsTheWindow) {
  CorrectionTable t(LearnConfig{.enabled = true, .window = 3});
  for (int i = 0; i < 6; ++i)
    for (const auto& s : stations()) align(t, s, i);
  for (const auto& [key, e] : t.entries()) EXPECT_EQ(e.samples.size(), 3u) << key;
}

// Parts that lie further turned and shifted than in any alignment learned from (twice as far):
// the error is nearly affine in the move, and its slope is followed there. (The first form
// stopped at the edge of the moves seen: here that left up to 0.18 mm; in the simulated cell one
// part lying a little further turned than in three earlier cycles was corrected up to 0.1 mm
// short, bench/RESULTS.md.) Far beyond, a move a metre further than any seen, the slope is not
// followed: its correction is that of one two metres further.
TEST(CorrectionTable, FollowsTheSlopeAsFarAgainAsTheMovesItSawAndNoFurther) {
  CorrectionTable t(kOn);
  for (int i = 0; i < 4; ++i)
    for (const auto& s : stations()) align(t, s, i, true, 0.5);
  double worst = 0;
  for (int i = 4; i < 12; ++i)
    for (const auto& s : stations()) worst = std::max(worst, align(t, s, i, false, 1.0).lateral_mm);
  EXPECT_LT(worst, 0.03);
  const Station& s = stations()[0];
  const Pose c = scattered(s, 2) * s.goal.inverse();
  auto further = [&](double mm) {
    return t.correction(
        s.key, 1, 9, geometry::make_pose(c.linear(), c.translation() + Eigen::Vector3d(mm, 0, 0)),
        s.goal);
  };
  ASSERT_TRUE(further(1000) && further(2000));
  EXPECT_TRUE(further(1000)->isApprox(*further(2000), 1e-9));
}

TEST(CorrectionTable, AveragesTheLooksTiltAndTakesALookThatDiffersAsItIs) {
  CorrectionTable t(kOn);
  const Station& s = stations()[0];
  const Pose truth = scattered(s, 0);
  // Looks whose normals scatter by 0.2 degrees about the true one.
  auto noisy = [&](int i) {
    const double a = 2.1 * i;
    return truth *
           geometry::make_pose(
               Eigen::AngleAxisd(deg_to_rad(0.2), Eigen::Vector3d(std::cos(a), std::sin(a), 0))
                   .toRotationMatrix(),
               Eigen::Vector3d::Zero());
  };
  for (int i = 0; i < 6; ++i) {
    const Pose seen = noisy(i);
    ASSERT_TRUE(
        t.learn(s.key, 1, 9, seen, seen * s.goal.inverse(), Pose::Identity(), Pose::Identity()));
  }
  const Pose seen = noisy(7);
  const Pose refined = t.refine_look(s.key, 1, seen);
  auto tilt_from_truth = [&](const Pose& p) {
    return geometry::rad_to_deg(
        std::acos(std::clamp(p.linear().col(2).dot(truth.linear().col(2)), -1.0, 1.0)));
  };
  EXPECT_NEAR(tilt_from_truth(seen), 0.2, 1e-9);
  EXPECT_LT(tilt_from_truth(refined), 0.06);
  EXPECT_TRUE(refined.translation().isApprox(seen.translation()));
  // The marker's turn on its plane is the look's: only the normal moved.
  const Eigen::Vector3d x_seen = seen.linear().col(0), x_refined = refined.linear().col(0);
  EXPECT_LT(geometry::rad_to_deg(std::acos(std::clamp(x_seen.dot(x_refined), -1.0, 1.0))), 0.25);
  // A part that lies 2 degrees otherwise: taken as seen, and not learned from.
  const Pose propped =
      truth * geometry::make_pose(geometry::rot_x(deg_to_rad(2.0)), Eigen::Vector3d::Zero());
  EXPECT_TRUE(t.refine_look(s.key, 1, propped).isApprox(propped));
  EXPECT_FALSE(t.learn(s.key, 1, 9, propped, propped * s.goal.inverse(), Pose::Identity(),
                       Pose::Identity()));
  EXPECT_EQ(t.entries().at(s.key).samples.size(), 6u);
}

// A station whose goal is turned half a turn from its look: its moves turn by 171-189 degrees,
// where a rotation vector jumps from +180 to -180. Measured from the station's first move they
// stay a few degrees apart, and the fit is as good as anywhere. (The hand-eye error turned half a
// turn is a 0.6 degree tilt of the move: part of it corrected leaves the camera-frame
// translation of the correction over 3 mm, which the limit must not refuse.)
TEST(CorrectionTable, MovesThatTurnAboutHalfATurnAreFittedAsWellAsOthers) {
  CorrectionTable t(kOn);
  std::vector<Station> turned = stations();
  for (auto& s : turned) s.goal = s.goal * geometry::make_pose(geometry::rot_z(M_PI), {0, 0, 0});
  for (int i = 0; i < 5; ++i)
    for (const auto& s : turned) align(t, s, i);
  double worst = 0;
  for (int i = 5; i < 11; ++i)
    for (const auto& s : turned) worst = std::max(worst, align(t, s, i, false).lateral_mm);
  EXPECT_LT(worst, 0.03);
}

// A first sample from a part that lay 1.5 degrees otherwise: the looks after it are refused, but
// not for ever: the third in a row starts the station over.
TEST(CorrectionTable, AStationWhoseLooksKeepLyingOtherwiseStartsOver) {
  CorrectionTable t(kOn);
  const Station& s = stations()[0];
  const Pose propped =
      scattered(s, 0) * geometry::make_pose(geometry::rot_x(deg_to_rad(1.5)), {0, 0, 0});
  ASSERT_TRUE(t.learn(s.key, 1, 9, propped, propped * s.goal.inverse(), Pose::Identity(),
                      Pose::Identity()));
  for (int i = 1; i < kRefusalsToStartOver; ++i) {
    const Pose seen = scattered(s, i);
    EXPECT_FALSE(
        t.learn(s.key, 1, 9, seen, seen * s.goal.inverse(), Pose::Identity(), Pose::Identity()));
  }
  const Pose seen = scattered(s, kRefusalsToStartOver);
  EXPECT_TRUE(
      t.learn(s.key, 1, 9, seen, seen * s.goal.inverse(), Pose::Identity(), Pose::Identity()));
  ASSERT_EQ(t.entries().at(s.key).samples.size(), 1u);
  EXPECT_NEAR(t.entries().at(s.key).samples[0].look_normal[2], seen.linear()(2, 2), 1e-12);
}

// What a file gives is kept to the table's window (a file written with a larger one).
TEST(CorrectionTable, AnEntryPutFromAFileKeepsItsNewestWindow) {
  CorrectionTable wide(LearnConfig{.enabled = true, .window = 20});
  for (int i = 0; i < 10; ++i) align(wide, stations()[0], i);
  CorrectionTable narrow(LearnConfig{.enabled = true, .window = 3});
  narrow.set("pick/a", wide.entries().at("pick/a"));
  const auto& kept = narrow.entries().at("pick/a").samples;
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept.back().commanded, wide.entries().at("pick/a").samples.back().commanded);
  EXPECT_EQ(kept.front().commanded, wide.entries().at("pick/a").samples[7].commanded);
}

TEST(CorrectionTable, AnOutlierIsNotLearnedAndAnotherContextStartsAfresh) {
  CorrectionTable t(kOn);
  const Station& s = stations()[0];
  align(t, s, 0);
  const Pose c = scattered(s, 1) * s.goal.inverse();
  const Pose before = *t.correction(s.key, 1, 9, c, s.goal);
  const Pose knocked =
      geometry::make_pose(Eigen::Matrix3d::Identity(), {5.0, 0, 0});  // 5 mm > 3 mm
  EXPECT_FALSE(t.learn(s.key, 1, 9, scattered(s, 1), c, before, knocked));
  const Pose turned =
      geometry::make_pose(geometry::rot_z(deg_to_rad(2.0)), {0, 0, 0});  // 2 deg > 1.5 deg
  EXPECT_FALSE(t.learn(s.key, 1, 9, scattered(s, 1), c, before, turned));
  EXPECT_TRUE(t.correction(s.key, 1, 9, c, s.goal)->isApprox(before));
  // A predicted error over the limits is not applied.
  const double learned_mm = size_of(from_move_vector(t.entries().at(s.key).samples[0].error)).mm;
  CorrectionTable tight(LearnConfig{.enabled = true, .max_residual_mm = learned_mm - 0.01});
  tight.set(s.key, t.entries().at(s.key));
  EXPECT_TRUE(tight.has(s.key, 1));
  EXPECT_FALSE(tight.correction(s.key, 1, 9, c, s.goal)) << learned_mm << " mm, over the limit";
  // Another calibration or station: the old correction is not used, and is dropped.
  EXPECT_FALSE(t.has(s.key, 8));
  EXPECT_FALSE(t.correction(s.key, 8, 9, c, s.goal));
  EXPECT_TRUE(t.entries().empty());
  // Disabled: nothing is applied or learned.
  CorrectionTable off(LearnConfig{.enabled = false});
  EXPECT_FALSE(off.learn(s.key, 1, 9, scattered(s, 0), c, Pose::Identity(), Pose::Identity()));
  EXPECT_FALSE(off.has(s.key, 1));
}

TEST(CorrectionsFile, RoundTripsAndADamagedFileIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("parapick-corrections-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "corrections.json").string();
  CorrectionTable t(kOn);
  for (int i = 0; i < 3; ++i)
    for (const auto& s : stations()) align(t, s, i);
  t.set("place/t1", LearnedCorrection{t.entries().at("pick/a").samples, 0xabcdef0123456789ull, 9});
  config::write_corrections(path, t);
  CorrectionTable back(kOn);
  ASSERT_TRUE(config::read_corrections(path, back));
  ASSERT_EQ(back.entries().size(), 4u);
  for (const auto& [key, c] : t.entries()) {
    const auto& b = back.entries().at(key);
    EXPECT_EQ(b.context, c.context) << key;
    EXPECT_EQ(b.calibration, c.calibration) << key;
    ASSERT_EQ(b.samples.size(), c.samples.size()) << key;
    for (std::size_t i = 0; i < c.samples.size(); ++i)
      for (std::size_t k = 0; k < 6; ++k) {
        EXPECT_NEAR(b.samples[i].commanded[k], c.samples[i].commanded[k], 1e-9) << key;
        EXPECT_NEAR(b.samples[i].error[k], c.samples[i].error[k], 1e-9) << key;
        if (k < 3) {
          EXPECT_NEAR(b.samples[i].look_normal[k], c.samples[i].look_normal[k], 1e-12);
        }
      }
  }
  // What is read back corrects as the table it was written from.
  const Station& s = stations()[2];
  const Pose c = scattered(s, 7) * s.goal.inverse();
  EXPECT_TRUE(back.correction(s.key, 1, 9, c, s.goal)
                  ->isApprox(*t.correction(s.key, 1, 9, c, s.goal), 1e-9));
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::others_read,
            std::filesystem::perms::none);
  CorrectionTable none(kOn);
  EXPECT_FALSE(config::read_corrections((dir / "absent.json").string(), none));
  auto refused = [&](const std::string& text, const std::vector<std::string>& said) {
    std::ofstream(path) << text;
    try {
      config::read_corrections(path, none);
      ADD_FAILURE() << "read: " << text;
    } catch (const config::ConfigError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(path));
      for (const auto& w : said) EXPECT_THAT(e.what(), ::testing::HasSubstr(w)) << text;
    }
  };
  refused(R"({"schema": "parapick.corrections/2", "corrections": {"pick/a": {"context": "zz"}}})",
          {"corrections.pick/a.context", "not a digest"});
  refused(R"({"schema": "parapick.corrections/2", "corrections": {"pick/a": {"context": "2a junk",)"
          R"( "calibration": "9", "samples": []}}})",
          {"corrections.pick/a.context", "not a digest"});
  // The former form's count of samples inside the new schema: not a list of samples.
  refused(R"({"schema": "parapick.corrections/2", "corrections": {"pick/a": {"context": "2a",)"
          R"( "calibration": "9", "samples": 3}}})",
          {"corrections.pick/a.samples", "a list of samples"});
  // Finite but absurd (1e200 degrees would turn into a NaN rotation): damage, named.
  refused(R"({"schema": "parapick.corrections/2", "corrections": {"pick/a": {"context": "2a",)"
          R"( "calibration": "9", "samples": [{"commanded": [0, 0, 60, 0, 0, 1],)"
          R"( "error": [0, 0, 0, 1e200, 0, 0], "look_normal": [0, 0, -1]}]}}})",
          {"corrections.pick/a.samples", "under 100 mm and 30 degrees"});
  refused(
      R"({"schema": "parapick.corrections/2", "corrections": {"pick/a": {"context": "2a",)"
      R"( "calibration": "9", "samples": [{"commanded": [0, 0, 60], "error": [0, 0, 0, 0, 0, 0],)"
      R"( "look_normal": [0, 0, -1]}]}}})",
      {"corrections.pick/a.samples", "'commanded' is 6 numbers"});
  // The former form (one averaged pose per station) holds nothing to fit: refused by its schema,
  // which the daemon logs before it starts with an empty table.
  refused(R"({"schema": "parapick.corrections/1", "corrections": {"pick/a": {"context": "2a",)"
          R"( "samples": 3, "t_mm": [0, 0, 0], "r_deg": [0, 0, 0]}}})",
          {"not parapick.corrections/2"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace parapick::control
