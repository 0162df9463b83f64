// The demo job through the real HIWIN driver against the fake controller on loopback, against the
// same job with the in-process fake robot: every operation succeeds and the alignment is as tight.
#include <gtest/gtest.h>

#include "drivers/fake/hiwin_controller.hpp"
#include "drivers/fake/mirror_robot.hpp"
#include "drivers/hiwin/hiwin_robot.hpp"
#include "tests/support/sim_run.hpp"

namespace parapick::testing {
namespace {

struct Figures {
  int ok = 0;
  double worst_lateral_mm = 0, worst_depth_mm = 0, worst_yaw_deg = 0, worst_placed_mm = 0;
};

Figures figures(const cell::JobReport& report) {
  Figures f;
  for (const auto& op : report.operations) {
    f.ok += op.outcome == config::Outcome::ok;
    for (const cell::AlignmentReport* a : {static_cast<const cell::AlignmentReport*>(&op.pick),
                                           static_cast<const cell::AlignmentReport*>(&op.place)}) {
      if (!a->truth) continue;
      f.worst_lateral_mm = std::max(f.worst_lateral_mm, a->truth->lateral_mm);
      f.worst_depth_mm = std::max(f.worst_depth_mm, std::abs(a->truth->depth_mm));
      f.worst_yaw_deg = std::max(f.worst_yaw_deg, std::abs(a->truth->yaw_deg));
    }
    if (op.place.placed_error_mm)
      f.worst_placed_mm = std::max(f.worst_placed_mm, *op.place.placed_error_mm);
  }
  return f;
}

TEST(HiwinCell, TheDemoJobThroughTheHiwinDriverIsAsAccurateAsWithTheFakeRobot) {
  const auto cell = config::load_cell_file(source_path("config/cell.fake-hiwin.yaml"));
  const auto job = config::load_job_file(source_path("config/jobs/demo.yaml"));

  SimRun in_process(cell, job);
  const Figures reference = figures(in_process.run());

  drivers::FakeHiwinOptions o;
  o.time_scale = 0.0;
  o.start = geometry::xyzabc_from_pose(cell.robot.base_T_tool_home);
  drivers::FakeHiwinController controller(cell.hiwin, o);
  controller.start();
  config::HiwinConfig map = cell.hiwin;
  map.port = controller.port();
  map.gripper_time = std::chrono::milliseconds(0);
  hiwin::HiwinRobot hiwin_robot(map);
  hiwin_robot.connect();
  SimRun through(cell, job);
  drivers::MirrorRobot robot(hiwin_robot, through.world);
  robot.sync();
  cell::Sequencer sequencer(through.cell, through.job, robot, through.camera, through.sink,
                            &through.truth);
  const Figures hiwin = figures(sequencer.run());

  ASSERT_EQ(reference.ok, 3);
  EXPECT_EQ(hiwin.ok, 3);
  EXPECT_GT(controller.motions_started(), 20);  // the moves really went over Modbus
  EXPECT_EQ(hiwin_robot.stops_sent(), 0);
  // The fast strategy's stop tolerances (config/cell.yaml) hold either way, and the driver's
  // 1 um / 0.001 deg register resolution costs nothing measurable.
  const auto& a = cell.alignment;
  for (const Figures* f : {&reference, &hiwin}) {
    EXPECT_LE(f->worst_lateral_mm, a.lateral_tol_mm);
    EXPECT_LE(f->worst_depth_mm, a.depth_tol_mm);
    EXPECT_LE(f->worst_yaw_deg, a.angle_tol_deg);
  }
  EXPECT_LT(hiwin.worst_placed_mm, reference.worst_placed_mm + 0.1);
}

}  // namespace
}  // namespace parapick::testing
