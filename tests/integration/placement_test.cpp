// Where the part lands (issue 18, items 2-4): the look after release against the simulation's
// truth, placed_off and part_lost provoked with their recoveries, the learned placement offset.
#include <gtest/gtest.h>

#include <algorithm>

#include "lib/cell/job_report_json.hpp"
#include "tests/support/sim_run.hpp"

namespace parapick::cell {
namespace {

using config::CellConfig;
using config::JobConfig;
using config::load_cell_file;
using config::load_job_file;
using config::Outcome;
using config::RecoveryAction;
using testing::SimRun;
using testing::source_path;

CellConfig placing_cell(int frames_per_look = 1) {
  CellConfig c = load_cell_file(source_path("config/cell.yaml"));
  c.frames_per_look = frames_per_look;
  return c;
}

JobConfig demo(int operations = 3) {
  JobConfig j = load_job_file(source_path("config/jobs/demo.yaml"));
  j.sequence.resize(static_cast<std::size_t>(operations));
  return j;
}

double apart_mm(const control::PlanarOffset& a, const control::PlanarOffset& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}

// The shipped cell (3 frames a look): what the look after release measures is what the truth
// says, to the arm's repeatability (bench/RESULTS.md); the events and the summary carry it.
TEST(LookAfterRelease, MeasuresThePlacedOffsetAsTheTruthDoes) {
  SimRun run(placing_cell(3), demo());
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 3u);
  for (const auto& op : r.operations) {
    ASSERT_EQ(op.outcome, Outcome::ok) << op.part << ": " << op.detail;
    ASSERT_TRUE(op.place.measured_offset && op.place.truth_offset) << op.part;
    EXPECT_LT(apart_mm(*op.place.measured_offset, *op.place.truth_offset), 0.08) << op.part;
    EXPECT_LT(std::abs(op.place.measured_offset->yaw_rad - op.place.truth_offset->yaw_rad),
              geometry::deg_to_rad(0.05));
    EXPECT_EQ(op.place.releases, 1);
  }
  EXPECT_EQ(run.sink.count(EventKind::placed, "ok"), 3);
  const std::string summary = to_json(r, "fast", 1).dump();
  EXPECT_NE(summary.find("\"measured_offset_mm\":"), std::string::npos);
  EXPECT_NE(summary.find("\"measured_offset_deg\":"), std::string::npos);
  EXPECT_NE(summary.find("\"placed_error_mm\":"), std::string::npos);
}

// One more move back to the aligned pose, and one look of frames_per_look frames: nothing else.
TEST(LookAfterRelease, CostsOneMoveAndOneLookPerPlacement) {
  auto cost = [](bool verify) {
    CellConfig c = placing_cell(2);
    c.placement.verify = verify;
    c.placement.learn.enabled = false;
    SimRun run(c, demo(1));
    const JobReport r = run.run();
    EXPECT_EQ(r.operations.at(0).outcome, Outcome::ok);
    EXPECT_EQ(r.operations[0].place.measured_offset.has_value(), verify);
    return std::pair{run.robot.moves(), run.camera.frames()};  // the same alignments: the same seed
  };
  const auto [moves_without, frames_without] = cost(false);
  const auto [moves_with, frames_with] = cost(true);
  EXPECT_EQ(moves_with - moves_without, 1);
  EXPECT_EQ(frames_with - frames_without, 2);
}

// A part that slipped in the fingers lands 1.3 mm off: placed_off, and the default retry picks it
// up from where it lies and places it again, within the tolerance by the truth.
TEST(LookAfterRelease, APartThatSlippedIsPlacedOffAndTheRetryPlacesItAgain) {
  JobConfig job = demo(1);
  job.sim_slips.push_back({"red_block", 1.2, -0.5, 0.8});
  SimRun run(placing_cell(), job);
  control::PlacementTable table(run.cell.placement.learn);
  const JobReport r = run.run([&](Sequencer& s) { s.set_placements(&table); });
  ASSERT_EQ(r.operations.size(), 1u);
  const auto& op = r.operations[0];
  EXPECT_EQ(op.outcome, Outcome::ok) << op.detail;
  EXPECT_EQ(op.place.releases, 2);
  EXPECT_EQ(run.sink.count(EventKind::placed, "placed_off"), 1);
  EXPECT_EQ(run.sink.count(EventKind::placed, "ok"), 1);
  EXPECT_EQ(run.sink.count(EventKind::gripping), 4);  // pick, release, pick again, release
  ASSERT_TRUE(op.place.placed_error_mm);
  EXPECT_LT(*op.place.placed_error_mm, 0.3);
  EXPECT_FALSE(run.world->object("red_block")->held);
  EXPECT_FALSE(r.part_maybe_held);
  // The slip (1.3 mm) is not what the cell does at every release: not learned. The retry's part
  // came from the target: learned under its own key.
  ASSERT_EQ(table.entries().size(), 1u);
  EXPECT_EQ(table.entries().begin()->first, "place/slot_red/red_block/again");
}

// The retry's part comes from the target, not from its supply: the offset learned from releases
// after a supply pick is not applied to it (it would put it off by itself); its releases learn
// under their own key.
TEST(LookAfterRelease, ARetrysReleaseIsCommandedWithoutTheSupplyPicksLearnedOffset) {
  JobConfig job = demo(1);
  job.cycles = 2;
  SimRun run(placing_cell(), job);
  control::PlacementTable table(run.cell.placement.learn);
  const JobReport r = run.run([&](Sequencer& s) {
    s.set_placements(&table);
    s.set_before_cycle([&](int c) {
      resupply(*run.world, run.cell, run.job, c);
      // Under the 1 mm cap on what is learned, the cell's own offset included (0.9 mm came to
      // just over it with the look pose turned off the pixel grid).
      run.world->slip_at_next_release("red_block", 0.0, 0.75, 0.0);
    });
  });
  ASSERT_EQ(r.operations.size(), 2u);
  const auto& second = r.operations[1];
  EXPECT_EQ(second.outcome, Outcome::ok) << second.detail;
  EXPECT_EQ(second.place.releases, 2);
  EXPECT_FALSE(second.place.correction);
  ASSERT_TRUE(second.place.placed_error_mm);
  EXPECT_LT(*second.place.placed_error_mm, 0.15);
  // Learned from cycle 0's release and cycle 1's first (the slip), the retry's on its own.
  EXPECT_EQ(table.entries().at("place/slot_red/red_block").samples.size(), 2u);
  EXPECT_EQ(table.entries().at("place/slot_red/red_block/again").samples.size(), 1u);
}

// skip: the operation ends placed_off and the job goes on; stop: the job ends there, failed.
TEST(LookAfterRelease, PlacedOffWithSkipGoesOnAndWithStopEndsTheJob) {
  for (const auto action : {RecoveryAction::skip, RecoveryAction::stop}) {
    JobConfig job = demo(2);
    job.sim_slips.push_back({"red_block", 0.0, 0.9, 0.0});
    CellConfig cell = placing_cell();
    cell.recovery[Outcome::placed_off] = {action, 0};
    SimRun run(cell, job);
    const JobReport r = run.run();
    ASSERT_FALSE(r.operations.empty());
    EXPECT_EQ(r.operations[0].outcome, Outcome::placed_off);
    EXPECT_NE(r.operations[0].detail.find("tolerance 0.30 mm"), std::string::npos)
        << r.operations[0].detail;
    EXPECT_EQ(r.operations[0].place.releases, 1);
    EXPECT_FALSE(r.part_maybe_held);
    if (action == RecoveryAction::skip) {
      ASSERT_EQ(r.operations.size(), 2u);
      EXPECT_EQ(r.operations[1].outcome, Outcome::ok) << r.operations[1].detail;
      EXPECT_EQ(r.end, JobEnd::completed);
    } else {
      EXPECT_EQ(r.operations.size(), 1u);
      EXPECT_EQ(r.end, JobEnd::failed);
    }
  }
}

// Gone at release: the look sees the target's own marker, 20 mm deeper than the part's top would
// be, and does not take it for the part. part_lost stops the job by default.
TEST(LookAfterRelease, APartNotSeenWhereItWasReleasedIsLost) {
  JobConfig job = demo(2);
  job.sim_lost_at_release.push_back("red_block");
  SimRun run(placing_cell(), job);
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::part_lost);
  EXPECT_NE(r.operations[0].detail.find("20.0 mm deeper"), std::string::npos)
      << r.operations[0].detail;
  EXPECT_EQ(r.end, JobEnd::failed);
  EXPECT_FALSE(run.world->object("red_block"));
  EXPECT_EQ(run.sink.count(EventKind::placed, "part_lost"), 1);
}

// A place offset to the side: the target's own marker, of the part's kind and uncovered, is nearer
// the image centre than the part. The look searches where the part should be first.
TEST(LookAfterRelease, APartPlacedBesideItsTargetsMarkerIsFoundThere) {
  JobConfig job = demo(1);
  job.targets[0].marker_T_part_marker =
      geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 60, -20});
  CellConfig cell = placing_cell();
  cell.placement.tolerance_mm =
      1.0;  // no equal view with an offset to the side: 0.6-0.75 mm off at first
  SimRun run(cell, job);
  const JobReport r = run.run();
  ASSERT_EQ(r.operations.size(), 1u);
  EXPECT_EQ(r.operations[0].outcome, Outcome::ok) << r.operations[0].detail;
  ASSERT_TRUE(r.operations[0].place.measured_offset && r.operations[0].place.truth_offset);
  EXPECT_LT(apart_mm(*r.operations[0].place.measured_offset, *r.operations[0].place.truth_offset),
            0.1);
}

// A part lost in one cycle comes back with the next tray, and the rehearsal applies again: a run
// of two cycles behaves as `serve`'s fresh cell per cycle.
TEST(LookAfterRelease, ALostPartIsResuppliedAndTheRehearsalRepeatsEachCycle) {
  JobConfig job = demo(1);
  job.cycles = 2;
  job.sim_slips.push_back({"red_block", 0.0, 0.9, 0.0});
  CellConfig cell = placing_cell();
  cell.recovery[Outcome::placed_off] = {RecoveryAction::skip, 0};
  SimRun run(cell, job);
  const JobReport r = run.run([&](Sequencer& s) {
    s.set_before_cycle([&](int c) { resupply(*run.world, run.cell, run.job, c); });
  });
  ASSERT_EQ(r.operations.size(), 2u);
  for (const auto& op : r.operations)
    EXPECT_EQ(op.outcome, Outcome::placed_off) << op.cycle << ": " << op.detail;
  run.world->remove_object("red_block");
  EXPECT_EQ(resupply(*run.world, run.cell, run.job, 2), 3);
  EXPECT_TRUE(run.world->object("red_block"));
}

// --- The learned placement offset (issue 18, item 3) -------------------------------------------

struct Cycles {
  std::vector<JobReport> reports;
  std::vector<Event> placed;
};

// The demo job's cycles as one run with a restocked cell each cycle, and one table across them.
Cycles run_cycles(const CellConfig& cell, int cycles, control::PlacementTable& table,
                  int operations = 3) {
  JobConfig job = demo(operations);
  job.cycles = cycles;
  SimRun run(cell, job);
  Cycles out;
  out.reports.push_back(run.run([&](Sequencer& s) {
    s.set_placements(&table);
    s.set_before_cycle([&](int c) { resupply(*run.world, run.cell, run.job, c); });
  }));
  for (const auto& e : run.sink.events)
    if (e.kind == EventKind::placed) out.placed.push_back(e);
  return out;
}

TEST(LearnedPlacement, ConvergesOnTheCellsOwnOffsetAndIsDroppedWhenTheCalibrationChanges) {
  const CellConfig cell = placing_cell();
  control::PlacementTable table(cell.placement.learn);
  const Cycles c = run_cycles(cell, 2, table);
  const auto& ops = c.reports.at(0).operations;
  ASSERT_EQ(ops.size(), 6u);
  ASSERT_EQ(c.placed.size(), 6u);
  double first = 0, later = 0;
  for (const auto& op : ops) {
    ASSERT_EQ(op.outcome, Outcome::ok) << op.cycle << " " << op.part << ": " << op.detail;
    ASSERT_TRUE(op.place.placed_error_mm);
    (op.cycle == 0 ? first : later) += *op.place.placed_error_mm / 3.0;
    // From the second cycle on every release is commanded with what the earlier ones measured.
    EXPECT_EQ(op.place.correction.has_value(), op.cycle > 0) << op.part;
    if (op.cycle > 0) {
      EXPECT_EQ(op.place.correction_samples, op.cycle);
    }
  }
  EXPECT_LT(later, 0.6 * first) << "first cycle " << first << " mm, later " << later << " mm";
  EXPECT_LT(later, 0.1);
  for (const auto& e : c.placed)
    if (e.cycle > 0) {
      EXPECT_TRUE(e.placement_correction) << e.part;
    }
  EXPECT_EQ(table.entries().size(), 3u);
  // A new hand-eye calibration: the offsets said nothing about it, and are not applied.
  CellConfig recalibrated = cell;
  recalibrated.tool_T_cam =
      recalibrated.tool_T_cam * geometry::make_pose(Eigen::Matrix3d::Identity(), {0.2, 0, 0});
  const Cycles after = run_cycles(recalibrated, 1, table, 1);
  for (const auto& op : after.reports.at(0).operations)
    EXPECT_FALSE(op.place.correction) << op.part;
  ASSERT_EQ(table.entries().count("place/slot_red/red_block"), 1u);
  EXPECT_EQ(table.entries().at("place/slot_red/red_block").samples.size(), 1u);  // learned afresh
  EXPECT_EQ(table.entries().size(), 3u);  // the others, not asked for yet: dropped when they are
}

TEST(LearnedPlacement, OffOrWithoutTheLookNothingIsLearnedOrApplied) {
  CellConfig cell = placing_cell();
  cell.placement.learn.enabled = false;
  control::PlacementTable table(cell.placement.learn);
  const Cycles c = run_cycles(cell, 2, table, 1);
  ASSERT_EQ(c.reports.at(0).operations.size(), 2u);
  for (const auto& op : c.reports.at(0).operations) {
    EXPECT_EQ(op.outcome, Outcome::ok) << op.detail;
    EXPECT_TRUE(op.place.measured_offset);
    EXPECT_FALSE(op.place.correction);
  }
  EXPECT_TRUE(table.entries().empty());
}

}  // namespace
}  // namespace parapick::cell
