// The simulated cell's pieces: the fake robot's timing and faults, the gripper, the arm's errors.
#include <gtest/gtest.h>

#include "drivers/fake/fake_robot.hpp"
#include "drivers/fake/sim_camera.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/views.hpp"

namespace parapick::drivers {
namespace {

using geometry::pose_from_xyzabc;

std::shared_ptr<sim::SimWorld> world_with_part(double scale = 0.005) {
  sim::SimParams p;
  p.true_camera = testing::paper_camera();
  p.kinematics.scale = scale;
  auto w = std::make_shared<sim::SimWorld>(p, pose_from_xyzabc({450, 0, 300, 180, 0, 0}));
  sim::SimObject o;
  o.name = "part";
  o.is_part = true;
  o.spec = testing::square_spec();
  o.height_mm = 20;
  o.base_T_marker = pose_from_xyzabc({450, -150, 20, 180, 0, 0});
  w->add_object(o);
  return w;
}

TEST(FakeRobot, ReportsTheCommandedPoseWhileTheArmIsOffByItsError) {
  auto w = world_with_part();
  FakeRobot robot(w);
  const auto target = pose_from_xyzabc({500, 100, 250, 180, 0, 30});
  robot.move_ptp(target, std::chrono::seconds(1));
  EXPECT_TRUE(robot.base_T_tool().isApprox(target, 1e-12));
  const double off = (w->true_base_T_tool().translation() - target.translation()).norm();
  EXPECT_GT(off, 1.0);  // 0.5 % of ~570 mm from the base
  EXPECT_LT(off, 5.0);
}

TEST(FakeRobot, AMoveLongerThanItsDeadlineTimesOut) {
  auto w = world_with_part();
  FakeRobot robot(w, 1.0);  // real time: 250 mm/s
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 100, 180, 0, 0}), std::chrono::milliseconds(20));
    FAIL() << "no timeout";
  } catch (const ports::RobotError& e) {
    EXPECT_EQ(e.kind(), ports::RobotError::Kind::timeout);
    EXPECT_NE(std::string(e.what()).find("deadline of 20 ms"), std::string::npos);
  }
}

TEST(FakeRobot, InjectedFaultsAreThrownOnce) {
  auto w = world_with_part();
  FakeRobot robot(w);
  robot.fail_next_move(ports::RobotError::Kind::link_lost);
  EXPECT_THROW(robot.move_ptp(robot.base_T_tool(), std::chrono::seconds(1)), ports::RobotError);
  EXPECT_NO_THROW(robot.move_ptp(robot.base_T_tool(), std::chrono::seconds(1)));
}

TEST(Gripper, TakesThePartUnderTheToolCarriesItAndDropsItFlat) {
  auto w = world_with_part(0.0);
  FakeRobot robot(w);
  // Tool on the marker's axis, 5 mm into the part.
  robot.move_ptp(pose_from_xyzabc({450, -150, 15, 180, 0, 0}), std::chrono::seconds(1));
  robot.set_gripper(true, std::chrono::seconds(1));
  EXPECT_TRUE(w->object("part")->held);
  robot.move_ptp(pose_from_xyzabc({300, 200, 100, 180, 0, 25}), std::chrono::seconds(1));
  const auto carried = w->object("part")->base_T_marker;
  EXPECT_NEAR(carried.translation().x(), 300, 0.1);
  EXPECT_NEAR(carried.translation().y(), 200, 0.1);
  robot.set_gripper(false, std::chrono::seconds(1));
  const auto dropped = *w->object("part");
  EXPECT_FALSE(dropped.held);
  EXPECT_NEAR(dropped.base_T_marker.translation().z(), 20, 1e-9);  // back on the table, top up
  EXPECT_NEAR(dropped.base_T_marker.linear().col(2).z(), -1, 1e-9);
}

TEST(Gripper, ClosingOnNothingTakesNothing) {
  auto w = world_with_part();
  EXPECT_FALSE(w->close_gripper().has_value());
  EXPECT_FALSE(w->object("part")->held);
}

TEST(SimCamera, SeesThePartFromAbove) {
  auto w = world_with_part(0.0);
  FakeRobot robot(w);
  robot.move_ptp(pose_from_xyzabc({450, -150, 270, 180, 0, 0}), std::chrono::seconds(1));
  SimCamera cam(w);
  const auto f = cam.frame_after(std::chrono::steady_clock::now(), std::chrono::seconds(1));
  EXPECT_EQ(f.bgr.cols, 720);
  ASSERT_FALSE(cam.last().markers.empty());
  EXPECT_TRUE(cam.last().markers[0].in_view);
  EXPECT_THROW(cam.frame_after(std::chrono::steady_clock::now() + std::chrono::seconds(5), std::chrono::milliseconds(10)),
               ports::CameraError);
}

}  // namespace
}  // namespace parapick::drivers
