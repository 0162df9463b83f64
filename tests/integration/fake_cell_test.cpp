// The simulated cell's pieces: the fake robot's timing and faults, the gripper, the arm's errors.
#include <gtest/gtest.h>

#include "drivers/fake/fake_robot.hpp"
#include "drivers/fake/sim_camera.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/views.hpp"

namespace parapick::drivers {
namespace {

using geometry::pose_from_xyzabc;

std::shared_ptr<sim::SimWorld> world_with_part(double scale = 0.005,
                                               sim::ImageEffects effects = {}) {
  sim::SimParams p;
  p.true_camera = testing::paper_camera();
  p.kinematics.scale = scale;
  p.effects = effects;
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
  EXPECT_THROW(cam.frame_after(std::chrono::steady_clock::now() + std::chrono::seconds(5),
                               std::chrono::milliseconds(10)),
               ports::CameraError);
}

// Frames at a stop develop one exposure again (SimWorld::render): each must still carry its own
// noise, and anything that changes the view must make a new exposure.
TEST(SimCamera, FramesAtAStopDifferByTheirNoiseOnlyAndAnyChangeIsSeen) {
  sim::ImageEffects fx;
  fx.noise_sigma = 2.0;
  fx.jpeg_quality = 85;
  auto world = world_with_part(0.005, fx);
  auto& w = *world;
  w.command_move(pose_from_xyzabc({450, -150, 270, 180, 0, 0}));
  const auto a = w.render();
  const auto b = w.render();
  ASSERT_EQ(a.markers.size(), 1u);
  ASSERT_TRUE(a.markers[0].in_view);
  cv::Mat diff;
  cv::absdiff(a.bgr, b.bgr, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), diff.total());         // new noise in most pixels
  EXPECT_LT(std::abs(cv::mean(a.bgr)[1] - cv::mean(b.bgr)[1]), 0.1);  // and nothing else
  EXPECT_EQ(a.markers[0].corners_px[0], b.markers[0].corners_px[0]);

  // An object moved while the arm stands still: the next frame shows it where it is now.
  ASSERT_TRUE(w.move_object("part", pose_from_xyzabc({460, -150, 20, 180, 0, 0})));
  const auto moved = w.render();
  EXPECT_GT((moved.markers[0].corners_px[0] - a.markers[0].corners_px[0]).norm(), 5.0);
  cv::Mat moved_diff;
  cv::absdiff(moved.bgr, a.bgr, moved_diff);
  double most = 0;
  cv::minMaxLoc(moved_diff.reshape(1), nullptr, &most);
  EXPECT_GT(most, 100);  // the marker's edge moved across pixels
  // A move of the arm, likewise.
  w.command_move(pose_from_xyzabc({450, -140, 270, 180, 0, 0}));
  const auto after_move = w.render();
  EXPECT_GT((after_move.markers[0].corners_px[0] - moved.markers[0].corners_px[0]).norm(), 5.0);
  // And the part's removal.
  ASSERT_TRUE(w.remove_object("part"));
  EXPECT_TRUE(w.render().markers.empty());
}

}  // namespace
}  // namespace parapick::drivers
