// Whole jobs against the simulated cell: convergence from the paper's starts, and every failure
// outcome provoked with its recovery.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "lib/cell/job_report_json.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/sim_run.hpp"

namespace parapick::cell {
namespace {

using config::CellConfig;
using config::JobConfig;
using config::load_cell_file;
using config::load_job_file;
using config::load_job_text;
using config::LookSpec;
using config::Outcome;
using config::RecoveryAction;
using testing::SimRun;
using testing::source_path;

CellConfig shipped_cell(control::Strategy s) {
  CellConfig c = load_cell_file(source_path("config/cell.yaml"));
  c.alignment.strategy = s;
  return c;
}

// For tests of what the sequencer does rather than how precisely: one frame per stop instead of
// the shipped cell's average over several, which only makes each look less noisy (and these
// tests two to three times slower).
CellConfig behaviour_cell(control::Strategy s) {
  CellConfig c = shipped_cell(s);
  c.frames_per_look = 1;
  return c;
}

struct Start {
  const char* scenario;
  control::Strategy strategy;
};

class PaperStarts : public ::testing::TestWithParam<Start> {};

TEST_P(PaperStarts, ConvergeAndPlace) {
  const auto [scenario, strategy] = GetParam();
  CellConfig cell = shipped_cell(strategy);
  if (strategy == control::Strategy::paper) {
    // It releases as if the marker were at its goal, within its thresholds: 0.4-0.7 mm off, over
    // the shipped tolerance. The paper's own figures are 1.2 mm and 1 degree.
    cell.placement.tolerance_mm = 1.2;
    cell.placement.tolerance_deg = 1.0;
  }
  SimRun run(cell, load_job_file(source_path(scenario)));
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 1u);
  const auto& op = r.operations[0];
  ASSERT_EQ(op.outcome, Outcome::ok) << op.detail;
  for (const AlignmentReport* a : {static_cast<const AlignmentReport*>(&op.pick),
                                   static_cast<const AlignmentReport*>(&op.place)}) {
    ASSERT_TRUE(a->done);
    ASSERT_TRUE(a->truth);
    EXPECT_EQ(a->moves_coarse, 1);
    if (strategy == control::Strategy::fast) {
      // The targets: at most 3 moves in all to 0.1 mm lateral, 0.2 mm depth, 0.1 degrees.
      EXPECT_LE(a->moves_coarse + a->moves_fine, 3);
      EXPECT_LT(a->truth->lateral_mm, 0.1);
      EXPECT_LT(std::abs(a->truth->depth_mm), 0.2);
      EXPECT_LT(a->truth->tilt_deg, 0.1);
      EXPECT_LT(std::abs(a->truth->yaw_deg), 0.1);
    } else {
      // As published: within its thresholds (4 px of centring is about 1 mm at 200-300 mm).
      EXPECT_LT(a->truth->lateral_mm, 1.5);
      EXPECT_LT(std::abs(a->truth->depth_mm), 1.0);
      EXPECT_LT(a->truth->tilt_deg, 1.0);
      EXPECT_LT(std::abs(a->truth->yaw_deg), 1.0);
    }
  }
  ASSERT_TRUE(op.place.placed_error_mm);
  EXPECT_LT(*op.place.placed_error_mm,
            2.0);  // mostly the hand-eye error, which no camera move can see
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, PaperStarts,
    ::testing::Values(Start{"config/scenarios/paper-exp1.yaml", control::Strategy::paper},
                      Start{"config/scenarios/paper-exp1.yaml", control::Strategy::fast},
                      Start{"config/scenarios/paper-exp2.yaml", control::Strategy::paper},
                      Start{"config/scenarios/paper-exp2.yaml", control::Strategy::fast}),
    [](const auto& param_info) {
      const std::string s = param_info.param.scenario;
      return std::string(s.find("exp1") != std::string::npos ? "exp1_" : "exp2_") +
             std::string(control::to_string(param_info.param.strategy));
    });

TEST(DemoJob, AllThreeOperationsSucceedAndThePartsEndUpOnTheirTargets) {
  CellConfig cell = shipped_cell(control::Strategy::fast);
  cell.cell_name = "cell-07";
  SimRun run(cell, load_job_file(source_path("config/jobs/demo.yaml")));
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 3u);
  EXPECT_FALSE(r.stopped);
  for (const auto& op : r.operations) {
    EXPECT_EQ(op.outcome, Outcome::ok) << op.part << ": " << op.detail;
    ASSERT_TRUE(op.place.placed_error_mm);
    EXPECT_LT(*op.place.placed_error_mm, 2.0);
    // The truth itself: the part is in the world where the target is.
    const auto part = run.world->object(op.part);
    const auto target = run.world->object(op.target);
    ASSERT_TRUE(part && target);
    EXPECT_LT(
        (part->base_T_marker.translation() - target->base_T_marker.translation()).head<2>().norm(),
        2.0);
    EXPECT_FALSE(part->held);
  }
  EXPECT_FALSE(run.world->gripper_closed());
  // Events: one start and one end per operation, every step with errors.
  EXPECT_EQ(run.sink.count(EventKind::operation_start), 3);
  EXPECT_EQ(run.sink.count(EventKind::operation_end, "ok"), 3);
  EXPECT_EQ(run.sink.count(EventKind::aligned), 6);
  EXPECT_EQ(run.sink.count(EventKind::job_end, "done"), 1);
  const auto summary = to_json(r, "fast", 1).dump();
  EXPECT_NE(summary.find("\"succeeded\":3"), std::string::npos);
  // Every event names its cell in the log; what replay compares does not, so that a recording
  // replays the same on another cell.
  ASSERT_FALSE(run.sink.events.empty());
  for (const auto& e : run.sink.events) {
    EXPECT_EQ(e.cell, "cell-07") << to_string(e.kind);
    EXPECT_NE(to_json(e).dump().find(R"("cell":"cell-07")"), std::string::npos);
    EXPECT_EQ(canonical_event_line(e).find("cell-07"), std::string::npos);
  }
}

// --- Restocking between cycles (issue 18, item 0) ---------------------------------------------

// Printed labels (a band around content) on parts and targets, one with its key in the content:
// the job runs as the demo does, every part within a millimetre of its place, the right way round.
TEST(LabelledJob, PartsAndTargetsWithPrintedLabelsArePickedAndPlaced) {
  SimRun run(shipped_cell(control::Strategy::fast),
             load_job_file(source_path("config/jobs/labelled.yaml")));
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 2u);
  for (const auto& op : r.operations) {
    EXPECT_EQ(op.outcome, Outcome::ok) << op.part << ": " << op.detail;
    ASSERT_TRUE(op.place.placed_error_mm);
    EXPECT_LT(*op.place.placed_error_mm, 1.0) << op.part;
    ASSERT_TRUE(op.place.placed_yaw_deg);
    EXPECT_LT(std::abs(*op.place.placed_yaw_deg), 0.5) << op.part;
  }
  // The keyed label went down at its target's turn (-20 degrees), not a quarter turn off.
  const auto housing = run.world->object("housing");
  const auto tray = run.world->object("tray_b");
  ASSERT_TRUE(housing && tray);
  const Eigen::Matrix3d rel =
      tray->base_T_marker.linear().transpose() * housing->base_T_marker.linear();
  EXPECT_LT(std::abs(geometry::rad_to_deg(std::atan2(rel(1, 0), rel(0, 0)))), 0.5);
}

TEST(Resupply, EachCycleHasANewScatterOfPartsAndTheSameTargets) {
  const CellConfig cell = behaviour_cell(control::Strategy::fast);
  const JobConfig job = load_job_file(source_path("config/jobs/demo.yaml"));
  const auto world = make_sim_world(cell, job);
  const auto c0 = supply_poses(cell, job, 0);
  ASSERT_EQ(c0.size(), job.parts.size() + job.targets.size());
  for (const auto& [name, pose] : c0) {  // cycle 0 is the world as built
    ASSERT_TRUE(world->object(name)) << name;
    EXPECT_LT((world->object(name)->base_T_marker.translation() - pose.translation()).norm(), 1e-9)
        << name;
  }
  const auto c1 = supply_poses(cell, job, 1);
  const auto c2 = supply_poses(cell, job, 2);
  for (const auto& part : job.parts) {
    const double d01 = (c1.at(part.name).translation() - c0.at(part.name).translation()).norm();
    const double d12 = (c2.at(part.name).translation() - c1.at(part.name).translation()).norm();
    EXPECT_GT(d01, 0.01) << part.name;
    EXPECT_GT(d12, 0.01) << part.name;
    // Within the scatter of the job's nominal position, as in cycle 0.
    EXPECT_LE((c1.at(part.name).translation() - part.base_T_marker.translation()).norm(),
              cell.sim.scatter_mm + 1e-9);
  }
  for (const auto& target : job.targets)  // fixtures: where they were
    EXPECT_LT((c1.at(target.name).translation() - c0.at(target.name).translation()).norm(), 1e-12)
        << target.name;
  EXPECT_EQ(supply_poses(cell, job, 1).at("red_block").translation(),
            c1.at("red_block").translation());  // deterministic
}

TEST(Resupply, ASecondCycleFindsItsPartsOnlyWhenTheCellIsRestocked) {
  JobConfig job = load_job_file(source_path("config/jobs/demo.yaml"));
  job.cycles = 2;
  // Without restocking the parts still lie on the targets where cycle 0 put them.
  SimRun bare(behaviour_cell(control::Strategy::fast), job);
  const JobReport without = bare.run();
  ASSERT_FALSE(without.operations.empty());
  EXPECT_NE(without.operations.back().outcome, Outcome::ok);

  SimRun run(behaviour_cell(control::Strategy::fast), job);
  int restocked = 0;
  const JobReport r = run.run([&](Sequencer& s) {
    s.set_before_cycle([&](int c) { restocked += resupply(*run.world, run.cell, run.job, c); });
  });
  ASSERT_EQ(r.operations.size(), 6u);
  for (const auto& op : r.operations)
    EXPECT_EQ(op.outcome, Outcome::ok) << op.cycle << " " << op.part << ": " << op.detail;
  EXPECT_EQ(restocked, static_cast<int>(job.parts.size()));  // once, before cycle 1
  for (const auto& part : job.parts)  // the world's parts lie where the job placed them in cycle 1
    EXPECT_TRUE(run.world->object(part.name));
}

TEST(Resupply, APartInTheGripperStaysThere) {
  const CellConfig cell = behaviour_cell(control::Strategy::fast);
  const JobConfig job = load_job_file(source_path("config/jobs/demo.yaml"));
  SimRun run(cell, job);
  const auto part = run.world->object("red_block");
  ASSERT_TRUE(part);
  // The tool over the part's marker, at grasp height: the gripper takes it.
  geometry::Pose over = run.world->true_base_T_tool();
  over.translation() = part->base_T_marker.translation();
  run.world->command_move(over);
  ASSERT_EQ(run.world->close_gripper(), std::optional<std::string>("red_block"));
  const int moved = resupply(*run.world, cell, job, 1);
  EXPECT_EQ(moved, static_cast<int>(job.parts.size()) - 1);
  EXPECT_TRUE(run.world->object("red_block")->held);
}

// --- Equal-view geometry (issue 18, item 1) -----------------------------------------------------

TEST(EqualView, ThePlaceGoalIsThePickGoalDeeperByThePartsHeight) {
  vision::AlignmentGoal pick;
  pick.depth_mm = 200;
  pick.angle_rad = geometry::deg_to_rad(30);
  const auto g =
      equal_view_goal(pick, geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, -20}));
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->depth_mm, 220, 1e-9);
  EXPECT_NEAR(g->angle_rad, pick.angle_rad, 1e-12);
  // A part placed turned by 90 degrees: the view turns with it.
  const auto turned = equal_view_goal(
      pick, geometry::make_pose(geometry::rot_z(geometry::deg_to_rad(90)), {0, 0, -20}));
  ASSERT_TRUE(turned);
  EXPECT_NEAR(geometry::rad_to_deg(turned->angle_rad), 30 - 90, 1e-9);
  // A lateral offset or a tilt has no such view.
  EXPECT_FALSE(
      equal_view_goal(pick, geometry::make_pose(Eigen::Matrix3d::Identity(), {5, 0, -20})));
  EXPECT_FALSE(equal_view_goal(
      pick, geometry::make_pose(geometry::rot_x(geometry::deg_to_rad(3)), {0, 0, -20})));
  EXPECT_FALSE(equal_view_goal(
      pick, geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, 195})));  // 5 mm deep
}

TEST(EqualView, AHandEyeRotationErrorCancelsBetweenPickAndPlace) {
  // A cell whose camera is mounted 1.7 degrees and 3.5 mm off its calibration.
  auto placed = [](bool equal_view) {
    CellConfig cell = shipped_cell(control::Strategy::fast);
    cell.sim.hand_eye_error = geometry::pose_from_xyzabc({2.0, -2.0, 2.0, 1.0, -1.0, 1.0});
    cell.placement.equal_view = equal_view;
    cell.placement.verify = false;  // what equal view alone does (a placed_off retry would mend it)
    cell.placement.learn.enabled = false;
    SimRun run(cell, load_job_file(source_path("config/jobs/demo.yaml")));
    const JobReport r = run.run();
    double worst = 0;
    for (const auto& op : r.operations) {
      EXPECT_EQ(op.outcome, Outcome::ok) << op.detail;
      if (op.place.placed_error_mm) worst = std::max(worst, *op.place.placed_error_mm);
    }
    EXPECT_EQ(r.operations.size(), 3u);
    return worst;
  };
  const double with = placed(true), without = placed(false);
  EXPECT_LT(with, 0.3) << "without: " << without;
  EXPECT_GT(without, 0.6);  // the demo's targets are aligned at 250 mm, its parts at 200 mm
}

// --- The learned first-move correction (issue 15, item 5) ------------------------------------

// Six cycles of the demo job as the daemon runs them: a freshly stocked cell each cycle (new
// noise), one correction table kept across them.
struct LearnedCycles {
  std::vector<std::vector<const AlignmentReport*>> alignments;  // per cycle
  std::vector<JobReport> reports;
  std::vector<std::vector<Event>> aligned_events;
};

LearnedCycles run_cycles(control::CorrectionTable& table, int cycles, const CellConfig& cell) {
  LearnedCycles out;
  out.reports.reserve(static_cast<std::size_t>(cycles));
  for (int c = 0; c < cycles; ++c) {
    CellConfig cc = cell;
    cc.sim.seed = 500 + static_cast<std::uint64_t>(c);
    cc.sim.effects.noise_seed = 900 + static_cast<std::uint64_t>(c);
    SimRun run(cc, load_job_file(source_path("config/jobs/demo.yaml")));
    out.reports.push_back(run.run([&](Sequencer& s) { s.set_corrections(&table); }));
    std::vector<Event> aligned;
    for (const auto& e : run.sink.events)
      if (e.kind == EventKind::aligned) aligned.push_back(e);
    out.aligned_events.push_back(aligned);
  }
  for (const auto& r : out.reports) {
    std::vector<const AlignmentReport*> a;
    for (const auto& op : r.operations) {
      a.push_back(&op.pick);
      a.push_back(&op.place);
    }
    out.alignments.push_back(a);
  }
  return out;
}

CellConfig learning_cell(control::Strategy strategy = control::Strategy::fast) {
  CellConfig c = behaviour_cell(strategy);
  c.learn.enabled = true;  // as shipped (the next test checks that), whatever the file says
  return c;
}

TEST(LearnedCorrection, TheSecondCycleAppliesWhatTheFirstLearnedAndSaysSo) {
  const CellConfig cell = learning_cell();
  control::CorrectionTable table(cell.learn);
  const auto r = run_cycles(table, 2, cell);
  EXPECT_EQ(table.entries().size(), 6u);  // pick and place at each of the three stations
  for (const auto& e : r.aligned_events[0]) EXPECT_FALSE(e.correction) << "nothing learned yet";
  ASSERT_EQ(r.aligned_events[1].size(), 6u);
  for (const auto& e : r.aligned_events[1]) {
    ASSERT_TRUE(e.correction) << e.part << " " << to_string(e.phase.value());
    EXPECT_EQ(e.correction_samples, 1);
    EXPECT_NE(to_json(e).dump().find("\"correction\":{\"t_mm\""), std::string::npos);
  }
  // Every alignment still ends within the fast strategy's targets (true error).
  for (const auto& cycle : r.alignments)
    for (const auto* a : cycle) {
      ASSERT_TRUE(a->done && a->truth);
      EXPECT_LE(a->truth->lateral_mm, 0.1);
      EXPECT_LE(std::abs(a->truth->depth_mm), 0.2);
      EXPECT_LE(a->truth->tilt_deg, 0.15);
    }
}

// Two parts placed at one target on different jobs: with equal view their place goals differ
// (blue's pick goal is deeper), so one key per target made each job drop the other's entry, and
// nothing learned at the target was ever applied. The key names the part.
TEST(LearnedCorrection, TwoPartsPlacedAtOneTargetKeepTheirOwnCorrections) {
  std::ifstream in(source_path("config/jobs/demo.yaml"));
  std::string demo((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t blue = demo.find("name: blue_block");
  ASSERT_NE(blue, std::string::npos);
  const std::string goal = "goal: {depth_mm: 200}";
  const std::size_t blue_goal = demo.find(goal, blue);
  ASSERT_NE(blue_goal, std::string::npos);
  demo.replace(blue_goal, goal.size(), "goal: {depth_mm: 220}");
  const std::string head = demo.substr(0, demo.find("sequence:"));
  auto job = [&](const std::string& part) {
    return load_job_text(
        part, head + "sequence:\n  - {part: " + part + ", target: slot_red}\ncycles: 1\n");
  };
  const CellConfig cell = learning_cell();
  control::CorrectionTable table(cell.learn);
  std::vector<Event> places;
  int k = 0;
  for (const std::string part : {"red_block", "blue_block", "red_block", "blue_block"}) {
    CellConfig cc = cell;
    cc.sim.seed = 700 + static_cast<std::uint64_t>(k);
    cc.sim.effects.noise_seed = 1100 + static_cast<std::uint64_t>(k++);
    SimRun run(cc, job(part));
    const JobReport r = run.run([&](Sequencer& s) { s.set_corrections(&table); });
    ASSERT_EQ(r.operations.size(), 1u);
    EXPECT_EQ(r.operations[0].outcome, Outcome::ok) << part << ": " << r.operations[0].detail;
    for (const auto& e : run.sink.events)
      if (e.kind == EventKind::aligned && e.phase == OperationPhase::place) places.push_back(e);
  }
  ASSERT_EQ(places.size(), 4u);
  EXPECT_FALSE(places[0].correction);
  EXPECT_FALSE(places[1].correction);
  for (int i : {2, 3}) {
    ASSERT_TRUE(places[i].correction)
        << places[i].part << ": what its first job learned at slot_red was dropped";
    EXPECT_EQ(places[i].correction_samples, 1);
  }
  EXPECT_EQ(table.entries().count("place/slot_red/red_block"), 1u);
  EXPECT_EQ(table.entries().count("place/slot_red/blue_block"), 1u);
}

TEST(LearnedCorrection, IsDroppedWhenTheCalibrationChangesAndNeverUsedByPaper) {
  const CellConfig cell = learning_cell();
  control::CorrectionTable table(cell.learn);
  run_cycles(table, 2, cell);
  ASSERT_EQ(table.entries().size(), 6u);
  // A new hand-eye calibration (0.2 mm): what was learned under the old one is not applied.
  CellConfig recalibrated = cell;
  recalibrated.tool_T_cam.translation().x() += 0.2;
  const auto r = run_cycles(table, 1, recalibrated);
  for (const auto& e : r.aligned_events[0])
    EXPECT_FALSE(e.correction) << e.part << " " << to_string(e.phase.value());
  for (const auto& [key, c] : table.entries())
    EXPECT_EQ(c.samples.size(), 1u) << key << ": relearned from scratch";
  // paper neither applies nor learns.
  const control::CorrectionTable before = table;
  const auto p = run_cycles(table, 1, learning_cell(control::Strategy::paper));
  for (const auto& e : p.aligned_events[0]) EXPECT_FALSE(e.correction);
  for (const auto& [key, c] : table.entries())
    EXPECT_EQ(c.samples.size(), before.entries().at(key).samples.size()) << key;
}

TEST(LearnedCorrection, OnInTheShippedCellAndOffWhenTheCellSaysSo) {
  CellConfig cell = behaviour_cell(control::Strategy::fast);
  EXPECT_TRUE(cell.learn.enabled);
  cell.learn.enabled = false;
  control::CorrectionTable table(cell.learn);
  const auto r = run_cycles(table, 2, cell);
  EXPECT_TRUE(table.entries().empty());
  for (const auto& e : r.aligned_events[1]) EXPECT_FALSE(e.correction);
}

// Issue 15's target: the demo job, six cycles, the parts scattered anew each cycle (a few mm and
// up to 10 degrees). The first move's error follows the move (the arm's error where the tool goes,
// the hand-eye error's conjugation), so only a fit over the moves can cancel it; with it most
// alignments from cycle 4 on take one move. Not all: the arm's repeatability (0.01 mm, 0.005 deg
// at each of two poses) and the tilt the look after the move measures leave some outside the
// stop tolerances (bench/RESULTS.md, "Learned first-move correction").
TEST(LearnedCorrection, FromCycleFourMostAlignmentsTakeOneMoveAndFewerMovesInAll) {
  const CellConfig on = learning_cell();
  CellConfig off = on;
  off.learn.enabled = false;
  control::CorrectionTable learned(on.learn), none(off.learn);
  const auto with = run_cycles(learned, 6, on);
  const auto without = run_cycles(none, 6, off);
  int ones = 0, ones_without = 0, moves_with = 0, moves_without = 0;
  for (int cycle = 0; cycle < 6; ++cycle)
    for (std::size_t i = 0; i < 6; ++i) {
      const AlignmentReport& a = *with.alignments[cycle][i];
      const AlignmentReport& b = *without.alignments[cycle][i];
      ASSERT_TRUE(a.done && a.truth && b.done);
      const int m = a.moves_coarse + a.moves_fine;
      moves_with += m;
      moves_without += b.moves_coarse + b.moves_fine;
      if (cycle >= 3) ones += m == 1, ones_without += b.moves_coarse + b.moves_fine == 1;
      EXPECT_LE(a.truth->lateral_mm, 0.1) << "cycle " << cycle + 1 << " alignment " << i;
      EXPECT_LE(std::abs(a.truth->depth_mm), 0.2) << "cycle " << cycle + 1 << " alignment " << i;
    }
  EXPECT_GE(ones, 10) << "of 18 alignments in cycles 4-6 took one move";
  EXPECT_EQ(ones_without, 0) << "the first move alone never lands within the tolerances";
  EXPECT_LT(moves_with, moves_without - 18);
}

// --- Failure outcomes, each with its recovery ----------------------------------------------

JobConfig demo_job() {
  return load_job_file(source_path("config/jobs/demo.yaml"));
}

// A streaming camera (drivers/camera/frame_grabber) answers frame_after(t) with its newest frame
// as soon as that one is new enough, without waiting for another. This one does the same around
// the simulated camera, so a stop that asks three times with the same `t` gets one frame thrice.
class NewestFrameCamera final : public ports::Camera {
 public:
  explicit NewestFrameCamera(ports::Camera& inner) : inner_(inner) {}
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override {
    ++asked;
    if (newest_ && newest_->exposed_at >= after) return *newest_;
    newest_ = inner_.frame_after(after, deadline);
    ++distinct;
    return *newest_;
  }
  int asked = 0, distinct = 0;

 private:
  ports::Camera& inner_;
  std::optional<ports::Frame> newest_;
};

// frames_per_look averages frames to average their noise: every frame of a stop must be a new one.
TEST(Observation, EveryFrameAveragedAtAStopIsANewOne) {
  CellConfig cell = shipped_cell(control::Strategy::fast);
  ASSERT_EQ(cell.frames_per_look, 3);
  SimRun run(cell, demo_job());
  NewestFrameCamera camera(run.camera);
  cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
  const JobReport r = s.run();
  ASSERT_EQ(r.operations.size(), 3u);
  EXPECT_GT(camera.asked, 3 * 6);
  EXPECT_EQ(camera.distinct, camera.asked);
}

// Warps the frames of another camera by the affine map `warp` gives for the n-th frame (1-based)
// and the frame's size, or leaves it as it is for an empty map.
class WarpingCamera final : public ports::Camera {
 public:
  using Warp = std::function<cv::Mat(int n, cv::Size size)>;
  WarpingCamera(ports::Camera& inner, Warp warp) : inner_(inner), warp_(std::move(warp)) {}
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override {
    ports::Frame f = inner_.frame_after(after, deadline);
    const cv::Mat map = warp_(++taken, f.bgr.size());
    if (!map.empty()) {
      cv::Mat moved;
      cv::warpAffine(f.bgr, moved, map, f.bgr.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      f.bgr = moved;
      ++warped;
    }
    return f;
  }
  int taken = 0, warped = 0;

 private:
  ports::Camera& inner_;
  Warp warp_;
};

// Every third frame shifted by 1.5 px, as if the camera had been jolted or the detector had found
// another quadrilateral in it: one frame in three of every stop disagrees with the others.
cv::Mat jolt_every_third(int n, cv::Size) {
  if (n % 3 != 2) return {};
  return cv::Mat_<double>(2, 3) << 1, 0, 1.5, 0, 1, 0;
}

// Every frame sheared by 1 % across its rows, as a rolling shutter shears frames exposed while the
// arm still moves: the four corners found are not a view of the square marker, and a pose from
// them would be off by a degree or more.
cv::Mat shear_all(int, cv::Size size) {
  return cv::Mat_<double>(2, 3) << 1, 0.01, -0.005 * size.height, 0, 1, 0;
}

// A frame whose corners are not where the stop's other frames put them is left out, and another
// taken in its place: averaged in, a third of its 1.5 px would be measured as 0.1 mm of lateral
// error at 250 mm and commanded. The look's event says so.
TEST(Observation, AFrameThatDisagreesWithTheStopsOthersIsLeftOut) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  SimRun run(shipped_cell(control::Strategy::fast), job);
  ASSERT_EQ(run.cell.frames_per_look, 3);
  WarpingCamera camera(run.camera, jolt_every_third);
  cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
  const JobReport r = s.run();
  ASSERT_EQ(r.operations.size(), 1u);
  ASSERT_EQ(r.operations[0].outcome, Outcome::ok) << r.operations[0].detail;
  EXPECT_GT(camera.warped, 4);
  for (const AlignmentReport* a : {static_cast<const AlignmentReport*>(&r.operations[0].pick),
                                   static_cast<const AlignmentReport*>(&r.operations[0].place)}) {
    ASSERT_TRUE(a->truth);
    EXPECT_LT(a->truth->lateral_mm, 0.03) << "the measured pose the grasp is computed from";
  }
  int said = 0;
  for (const auto& e : run.sink.events)
    said += e.message.find("left out") != std::string::npos &&
            e.message.find("limit 0.25 px") != std::string::npos;
  EXPECT_GT(said, 2);
}

// Frames whose corners are not a view of the marker are not aligned on. One such frame is left
// out and the next taken in its place, even at one frame a stop; when no frame of a stop is a
// view, the marker counts as not found, with why, and nothing moves on it. With
// detector.max_reprojection_px raised, the same frames are used.
TEST(Observation, FramesWhoseCornersAreNoViewOfTheMarkerAreNotAlignedOn) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  auto says = [](const testing::CollectingSink& sink) {
    int n = 0;
    for (const auto& e : sink.events)
      n += e.message.find(
               "from a view of the marker (limit 0.20 px, "
               "detector.max_reprojection_px)") != std::string::npos;
    return n;
  };
  {
    SimRun run(behaviour_cell(control::Strategy::fast), job);  // one frame a stop
    WarpingCamera camera(run.camera, [](int n, cv::Size size) {
      return n % 2 == 1 ? shear_all(n, size) : cv::Mat();
    });
    cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
    const JobReport r = s.run();
    ASSERT_EQ(r.operations.size(), 1u);
    EXPECT_EQ(r.operations[0].outcome, Outcome::ok) << r.operations[0].detail;
    EXPECT_GT(says(run.sink), 2) << "every other frame was left out";
    for (const AlignmentReport* a : {static_cast<const AlignmentReport*>(&r.operations[0].pick),
                                     static_cast<const AlignmentReport*>(&r.operations[0].place)}) {
      ASSERT_TRUE(a->truth);
      EXPECT_LT(a->truth->tilt_deg, 0.3) << "aligned on the unsheared frames";
    }
  }
  {
    SimRun run(shipped_cell(control::Strategy::fast), job);
    WarpingCamera camera(run.camera, shear_all);
    cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
    const JobReport r = s.run();
    ASSERT_EQ(r.operations.size(), 1u);
    EXPECT_EQ(r.operations[0].outcome, Outcome::marker_not_found) << r.operations[0].detail;
    EXPECT_NE(r.operations[0].detail.find("from a view of the marker (limit 0.20 px, "
                                          "detector.max_reprojection_px)"),
              std::string::npos)
        << r.operations[0].detail;
    EXPECT_EQ(r.operations[0].pick.moves_coarse + r.operations[0].pick.moves_fine, 0);
  }
  CellConfig tolerant = behaviour_cell(control::Strategy::fast);
  tolerant.detector.max_reprojection_px = 5.0;
  SimRun run(tolerant, job);
  WarpingCamera camera(run.camera, shear_all);
  cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
  const JobReport r = s.run();
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_GT(r.operations[0].pick.moves_coarse, 0) << r.operations[0].detail;
  EXPECT_EQ(says(run.sink), 0);
}

// strategy.frames_near_tolerance: a stop whose residual is near the tolerances takes more frames
// where it stands, rather than a move; each of them a new frame.
TEST(Observation, AStopNearToleranceTakesMoreFramesNotAMove) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  CellConfig cell = behaviour_cell(control::Strategy::fast);  // one frame a stop
  cell.alignment.frames_near_tolerance = 6;
  cell.alignment.near_tolerance_band = 1e9;  // every stop outside the tolerances is "near"
  SimRun run(cell, job);
  NewestFrameCamera camera(run.camera);
  std::vector<int> asked_before_move;
  run.robot.on_move([&](int) { asked_before_move.push_back(camera.asked); });
  cell::Sequencer s(run.cell, run.job, run.guard, camera, run.sink, &run.truth);
  const JobReport r = s.run();
  ASSERT_EQ(r.operations.size(), 1u);
  ASSERT_EQ(r.operations[0].outcome, Outcome::ok) << r.operations[0].detail;
  // Moves: the look pose, the coarse move (after one frame), then the first fine move. The stop
  // between them is outside the tolerances (the coarse move leaves about a millimetre): one
  // frame, then five more at the same stop.
  ASSERT_GE(asked_before_move.size(), 3u);
  EXPECT_EQ(asked_before_move[1] - asked_before_move[0], 1);
  EXPECT_EQ(asked_before_move[2] - asked_before_move[1], 6);
  EXPECT_EQ(camera.distinct, camera.asked);
  // A second look is no move and no extra step.
  EXPECT_EQ(run.sink.count(EventKind::step),
            r.operations[0].pick.moves_fine + r.operations[0].place.moves_fine);
}

TEST(Failures, MarkerNotInViewIsRetriedThenSkipped) {
  JobConfig job = demo_job();
  // Look at an empty corner of the table: nothing of the marker's colour in view.
  job.parts[0].look.kind = LookSpec::Kind::tool_pose;
  job.parts[0].look.base_T_tool =
      geometry::make_pose(geometry::rot_x(std::numbers::pi), {700, -420, 300});
  SimRun run(behaviour_cell(control::Strategy::fast), job);
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 3u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::marker_not_found);
  EXPECT_EQ(r.operations[0].pick.attempts, 3);  // recovery: retry twice, then skip
  EXPECT_EQ(run.sink.count(EventKind::step, "marker_not_found"), 2);
  EXPECT_EQ(r.operations[1].outcome, Outcome::ok);  // the job went on
  EXPECT_EQ(r.operations[2].outcome, Outcome::ok);
  EXPECT_FALSE(r.stopped);
}

TEST(Failures, MarkerRemovedMidAlignmentIsLost) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  CellConfig cell = behaviour_cell(control::Strategy::fast);
  cell.recovery[Outcome::marker_left_image] = {RecoveryAction::skip, 0};
  SimRun run(cell, job);
  // Move 1 is to the look pose, move 2 the coarse move: take the part away after it.
  run.robot.on_move([&](int n) {
    if (n == 2) run.world->remove_object("red_block");
  });
  const JobReport r = run.run();
  EXPECT_EQ(r.operations[0].outcome, Outcome::marker_left_image) << r.operations[0].detail;
  EXPECT_EQ(run.sink.count(EventKind::operation_end, "marker_left_image"), 1);
}

TEST(Failures, AStepOverTheCapIsNotSent) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  CellConfig cell = behaviour_cell(control::Strategy::fast);
  cell.limits.max_coarse_step_mm = 5.0;  // every coarse move here is tens of mm
  SimRun run(cell, job);
  const JobReport r = run.run();
  EXPECT_EQ(r.operations[0].outcome, Outcome::step_too_large);
  EXPECT_NE(r.operations[0].detail.find("exceeds the cap of 5.0 mm"), std::string::npos);
  EXPECT_EQ(run.robot.moves(),
            2);  // the look pose and the way home; the capped move never went out
}

TEST(Failures, APoseOutsideTheWorkspaceIsNotSent) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  CellConfig cell = behaviour_cell(control::Strategy::fast);
  cell.limits.workspace_min_mm.z() = 60;  // the grasp (at z ~ 15 mm) is below the box
  SimRun run(cell, job);
  const JobReport r = run.run();
  EXPECT_EQ(r.operations[0].outcome, Outcome::outside_workspace);
  EXPECT_TRUE(r.operations[0].pick.done);
  EXPECT_FALSE(run.world->gripper_closed());
  const auto part = run.world->object("red_block");
  EXPECT_FALSE(part->held);
}

TEST(Failures, NoConvergenceIsRetriedThenSkipped) {
  JobConfig job = demo_job();
  job.sequence.resize(1);
  CellConfig cell = behaviour_cell(control::Strategy::fast);
  cell.alignment.max_moves = 1;  // the coarse move alone never reaches the tolerances
  SimRun run(cell, job);
  const JobReport r = run.run();
  EXPECT_EQ(r.operations[0].outcome, Outcome::not_converged);
  EXPECT_EQ(r.operations[0].pick.attempts, 2);  // retry once, then skip
  EXPECT_FALSE(r.stopped);
}

TEST(Failures, ARobotFaultStopsTheJob) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  run.robot.on_move([&](int n) {
    if (n == 3) run.robot.fail_next_move(ports::RobotError::Kind::fault);
  });
  const JobReport r = run.run();
  EXPECT_TRUE(r.stopped);
  ASSERT_EQ(r.operations.size(), 1u);  // nothing after the fault
  EXPECT_EQ(r.operations[0].outcome, Outcome::robot_fault);
  EXPECT_EQ(run.sink.count(EventKind::job_end, "stopped"), 1);
}

TEST(Failures, AFailureWithAPartInTheGripperStopsInsteadOfSkipping) {
  JobConfig job = demo_job();
  SimRun run(behaviour_cell(control::Strategy::fast), job);
  // The first target vanishes before the place: marker_not_found, whose recovery is skip.
  run.robot.on_move([&](int n) {
    if (n == 6) run.world->remove_object("slot_red");
  });
  const JobReport r = run.run();
  EXPECT_TRUE(r.stopped);
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::marker_not_found);
  EXPECT_NE(r.stop_reason.find("in the gripper"), std::string::npos) << r.stop_reason;
  EXPECT_TRUE(run.world->object("red_block")->held);  // still holding it: nothing dropped
}

// --- Stopping: stop parks, abort commands nothing more, the state is a precondition -------

geometry::Pose tool_pose(const SimRun& run) {
  return run.world->nominal_base_T_tool();
}

TEST(Stopping, AnAbortDuringAMoveCommandsNothingMoreNotEvenHome) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  run.robot.on_move([&](int n) {
    if (n == 2) {  // the coarse move of the first pick, as `ctl abort` would from another thread
      run.guard.abort("test abort");
      run.sequencer->request_abort();
    }
  });
  const JobReport r = run.run();
  EXPECT_EQ(run.robot.moves(), 2);  // the move under way, then nothing: no next step, no home
  EXPECT_EQ(r.end, JobEnd::aborted);
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::aborted);
  EXPECT_FALSE(r.part_maybe_held);
  EXPECT_TRUE(run.guard.latched());
  EXPECT_FALSE(run.world->gripper_closed());
}

TEST(Stopping, AStopFinishesTheOperationThenParksAtHome) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  run.robot.on_move([&](int n) {
    if (n == 4) run.sequencer->request_stop();
  });
  const JobReport r = run.run();
  EXPECT_EQ(r.end, JobEnd::stopped);
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::ok);  // finished, part placed
  EXPECT_FALSE(run.guard.latched());
  const geometry::Pose home = run.cell.robot.base_T_tool_home;
  EXPECT_LT((tool_pose(run).translation() - home.translation()).norm(), 1e-6);
}

TEST(Stopping, TheHomeMoveIsCappedLikeEveryTransfer) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  int moves_at_last_place = 0;
  run.robot.on_move([&](int n) {
    // Once the last part is placed and the tool has retreated, no transfer may exceed 1 mm.
    if (run.sink.count(EventKind::place) == 3 && !moves_at_last_place) {
      moves_at_last_place = n;
      run.cell.limits.max_transfer_step_mm = 1.0;
    }
  });
  const JobReport r = run.run();
  // After the retreat only the move back to look at the placed part (placement.verify): the home
  // move was not sent.
  EXPECT_EQ(run.robot.moves(), moves_at_last_place + 1);
  EXPECT_NE(r.stop_reason.find("returning home"), std::string::npos) << r.stop_reason;
  EXPECT_NE(r.stop_reason.find("exceeds the cap"), std::string::npos) << r.stop_reason;
  EXPECT_EQ(r.end, JobEnd::failed);
}

struct FailingCheckpoint final : Checkpoint {
  EventKind fail_at{};
  std::vector<EventKind> committed;
  void commit(const Event& e) override {
    if (e.kind == fail_at)
      throw std::runtime_error("state.json: cannot write: No space left on device");
    committed.push_back(e.kind);
  }
};

TEST(Stopping, AStateThatCannotBeRecordedBeforeGrippingCommandsNoGripper) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  FailingCheckpoint cp;
  cp.fail_at = EventKind::gripping;
  const JobReport r = run.run([&](Sequencer& s) { s.set_checkpoint(&cp); });
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::state_not_saved);
  EXPECT_NE(r.operations[0].detail.find("No space left"), std::string::npos)
      << r.operations[0].detail;
  EXPECT_FALSE(run.world->gripper_closed());  // never told to close
  EXPECT_FALSE(run.world->object("red_block")->held);
  EXPECT_FALSE(r.part_maybe_held);
  EXPECT_TRUE(run.guard.latched());  // STOP went out, and nothing moved after it (no home)
  EXPECT_EQ(r.end, JobEnd::failed);
  EXPECT_EQ(cp.committed, std::vector<EventKind>{EventKind::operation_start});
}

TEST(Stopping, AStateThatCannotBeRecordedAtTheStartMovesNothing) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  FailingCheckpoint cp;
  cp.fail_at = EventKind::operation_start;
  const JobReport r = run.run([&](Sequencer& s) { s.set_checkpoint(&cp); });
  EXPECT_EQ(run.robot.moves(), 0);
  EXPECT_EQ(r.operations.at(0).outcome, Outcome::state_not_saved);
}

TEST(Stopping, AnUnexpectedErrorInAMoveHaltsAndLatches) {
  SimRun run(behaviour_cell(control::Strategy::fast), demo_job());
  run.robot.on_move([&](int n) {
    if (n == 2) run.robot.throw_next_move();
  });
  const JobReport r = run.run();
  EXPECT_EQ(run.robot.moves(), 2);
  EXPECT_EQ(r.end, JobEnd::aborted);
  EXPECT_EQ(r.operations.at(0).outcome, Outcome::aborted);
  EXPECT_NE(r.operations[0].detail.find("unexpected error"), std::string::npos)
      << r.operations[0].detail;
  EXPECT_TRUE(run.guard.latched());
}

TEST(Stopping, APartIsMaybeHeldFromTheCloseCommandOn) {
  JobConfig job = demo_job();
  SimRun run(behaviour_cell(control::Strategy::fast), job);
  bool fired = false;
  run.robot.on_move([&](int) {
    if (run.world->gripper_closed() && !fired) {  // the first move with the part: abort
      fired = true;
      run.guard.abort("test abort");
      run.sequencer->request_abort();
    }
  });
  const JobReport r = run.run();
  EXPECT_EQ(r.end, JobEnd::aborted);
  EXPECT_TRUE(r.part_maybe_held);
  EXPECT_TRUE(run.world->object("red_block")->held);
}

}  // namespace
}  // namespace parapick::cell
