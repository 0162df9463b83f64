// The seeded Monte Carlo (label "long"): 200 random starts per strategy, each aligned in the
// simulated cell with the shipped cell file's errors (hand-eye 1 mm / 0.5 degrees, kinematics
// 0.5 %, noise 2 grey levels), the success rate asserted.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "lib/config/cell_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/closed_loop.hpp"
#include "tests/support/views.hpp"

namespace parapick::control {
namespace {

using geometry::deg_to_rad;

testing::LoopSetup setup(Strategy strategy) {
  const auto cell = config::load_cell_file(PARAPICK_SOURCE_DIR "/config/cell.yaml");
  testing::LoopSetup s = testing::setup_from_cell(cell);
  s.spec = testing::square_spec();
  s.base_T_marker = geometry::pose_from_xyzabc({450, -150, 20, 180, 0, 0});
  s.goal = {0.0, 250.0};
  s.config.strategy = strategy;
  return s;
}

// A random first view: 200-450 mm away, tilted up to 35 degrees about any axis, any yaw, the
// marker's centre anywhere within the middle of the image.
geometry::Pose random_start(std::mt19937_64& rng, const vision::CameraModel& cam) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dist = 200 + 250 * u(rng);
  const double tilt = deg_to_rad(35 * u(rng));
  const double axis = 2 * std::numbers::pi * u(rng);
  const double yaw = 2 * std::numbers::pi * u(rng) - std::numbers::pi;
  const double du = (u(rng) - 0.5) * 240, dv = (u(rng) - 0.5) * 400;
  const Eigen::Matrix3d r =
      geometry::rot_z(yaw) *
      Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)).matrix();
  return geometry::make_pose(r, {du / cam.ku * dist, dv / cam.kv * dist, dist});
}

struct Tally {
  int runs = 0, aligned = 0, within = 0, moves = 0;
};

Tally monte_carlo(Strategy strategy, int runs, double lateral, double depth, double angle) {
  auto s = setup(strategy);
  const vision::Detector detector(s.camera);
  std::mt19937_64 rng(20181806);
  Tally t;
  for (int i = 0; i < runs; ++i) {
    s.sim.seed = 1000 + static_cast<std::uint64_t>(i);
    s.sim.effects.noise_seed = 5000 + static_cast<std::uint64_t>(i);
    const auto r = testing::run_alignment(s, random_start(rng, s.camera), detector);
    ++t.runs;
    if (!r.aligned) continue;
    ++t.aligned;
    t.moves += r.moves;
    const auto& e = r.truth.back();
    t.within += e.lateral_mm <= lateral && std::abs(e.depth_mm) <= depth && e.tilt_deg <= angle &&
                std::abs(e.yaw_deg) <= angle;
  }
  return t;
}

TEST(MonteCarlo, FastAlignsFrom200RandomStarts) {
  const Tally t = monte_carlo(Strategy::fast, 200, 0.1, 0.2, 0.1);
  RecordProperty("aligned", t.aligned);
  RecordProperty("within_0.1mm_0.1deg", t.within);
  RecordProperty("mean_moves",
                 std::to_string(static_cast<double>(t.moves) / std::max(t.aligned, 1)));
  std::printf(
      "fast: %d of %d aligned, %d within 0.1 mm / 0.2 mm / 0.1 deg, %.2f moves on average\n",
      t.aligned, t.runs, t.within, static_cast<double>(t.moves) / std::max(t.aligned, 1));
  EXPECT_GE(t.aligned, 198) << "of " << t.runs;
  EXPECT_GE(t.within, 190) << "of " << t.aligned << " aligned";
  EXPECT_LE(static_cast<double>(t.moves) / t.aligned, 3.0);
}

TEST(MonteCarlo, PaperAlignsFrom200RandomStarts) {
  // As published: to within its own thresholds, which leave about 1 mm and 1 degree.
  const Tally t = monte_carlo(Strategy::paper, 200, 1.5, 1.5, 1.0);
  RecordProperty("aligned", t.aligned);
  RecordProperty("within_1.5mm_1deg", t.within);
  std::printf("paper: %d of %d aligned, %d within 1.5 mm / 1.5 mm / 1 deg, %.2f moves on average\n",
              t.aligned, t.runs, t.within, static_cast<double>(t.moves) / std::max(t.aligned, 1));
  EXPECT_GE(t.aligned, 190) << "of " << t.runs;
  EXPECT_GE(t.within, 180) << "of " << t.aligned << " aligned";
}

// Step 2.2 at any goal angle (issue 15): the paper's pipeline (contour vertices, eq. 4-6 pose)
// with a 1 degree mounting error leaves the coarse move tilted beyond delta, so the rotations run;
// a rectangle, so that 45 degrees is not a symmetry of the marker.
class PaperAtGoalAngle : public ::testing::TestWithParam<double> {};

TEST_P(PaperAtGoalAngle, ConvergesWithStep22FromThePapersPipeline) {
  const double goal_deg = GetParam();
  auto s = setup(Strategy::paper);
  s.spec = testing::rectangle_spec();
  s.marker_colour_bgr = {200, 95, 30};
  s.goal = {deg_to_rad(goal_deg), 250.0};
  vision::DetectorOptions options;
  options.method = vision::DetectionMethod::paper;
  const vision::Detector detector(s.camera, options);
  std::mt19937_64 rng(15);
  std::normal_distribution<double> n(0.0, 1.0);
  int rotated = 0;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    s.sim.tool_T_cam_true =
        s.tool_T_cam *
        geometry::make_pose(Eigen::AngleAxisd(deg_to_rad(1.5), axis).matrix(), {0, 0, 0});
    s.sim.seed = 40 + static_cast<std::uint64_t>(i);
    s.sim.effects.noise_seed = 80 + static_cast<std::uint64_t>(i);
    // Seen from 400 mm, tilted 25 degrees, turned well away from the goal.
    const geometry::Pose start =
        geometry::make_pose(geometry::rot_z(deg_to_rad(goal_deg + 70.0 * (i % 2 ? 1 : -1))) *
                                geometry::rot_x(deg_to_rad(25.0)),
                            {20, -30, 400});
    const auto r = testing::run_alignment(s, start, detector);
    ASSERT_TRUE(r.aligned) << "goal " << goal_deg << " seed " << i << ": " << r.failure << " after "
                           << r.moves << " moves";
    EXPECT_LE(r.moves, 20);
    rotated += r.moves_rotate > 0;
    const auto& e = r.truth.back();
    // As published it stops once max(|e3|, |e4|) <= delta = 2 px, which is 2-3 degrees of tilt for
    // this marker at 250 mm, and contour vertices are up to a pixel off.
    EXPECT_LE(e.tilt_deg, 3.5) << "goal " << goal_deg << " seed " << i;
  }
  EXPECT_GE(rotated, 3) << "of 6: the starts should need Step 2.2";
}

INSTANTIATE_TEST_SUITE_P(GoalAngles, PaperAtGoalAngle,
                         ::testing::Values(0.0, 30.0, 45.0, 60.0, 90.0));

}  // namespace
}  // namespace parapick::control
