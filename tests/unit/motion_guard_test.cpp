// The abort latch in front of the Robot port: what it lets through, what it refuses, and that it
// turns every surprise into a STOP.
#include "lib/cell/motion_guard.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <new>
#include <stdexcept>

namespace parapick::cell {
namespace {

using namespace std::chrono_literals;
using ports::RobotError;

/// Counts what reaches it; throws what it is told to.
struct CountingRobot final : ports::Robot {
  int moves = 0, grips = 0, stops = 0, releases = 0;
  std::function<void()> on_move;
  geometry::Pose base_T_tool() override { return geometry::Pose::Identity(); }
  void move_ptp(const geometry::Pose&, std::chrono::milliseconds) override {
    ++moves;
    if (on_move) on_move();
  }
  void set_gripper(bool, std::chrono::milliseconds) override { ++grips; }
  void stop() noexcept override { ++stops; }
  void release() noexcept override { ++releases; }
  ports::RobotStatus status() override { return {}; }
};

const geometry::Pose kSomewhere = geometry::make_pose(Eigen::Matrix3d::Identity(), {400, 0, 300});

RobotError::Kind kind_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const RobotError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no RobotError";
  return RobotError::Kind::fault;
}

TEST(MotionGuard, PassesCommandsUntilAbortThenRefusesEveryOneUntilReset) {
  CountingRobot robot;
  MotionGuard guard(&robot);
  guard.move_ptp(kSomewhere, 1s);
  guard.set_gripper(true, 1s);
  EXPECT_EQ(robot.moves, 1);
  guard.abort("operator");
  EXPECT_TRUE(guard.latched());
  EXPECT_EQ(robot.stops, 1);
  EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::stopped);
  EXPECT_EQ(kind_of([&] { guard.set_gripper(false, 1s); }), RobotError::Kind::stopped);
  EXPECT_EQ(robot.moves, 1);  // nothing reached the robot
  EXPECT_EQ(robot.grips, 1);
  EXPECT_EQ(guard.refused(), 2);
  EXPECT_NO_THROW((void)guard.base_T_tool());  // reads move nothing
  guard.abort("second");  // idempotent; the first reason is kept, STOP is sent again
  EXPECT_EQ(guard.latch_reason(), "operator");
  EXPECT_TRUE(guard.reset());
  EXPECT_EQ(robot.releases, 1);
  EXPECT_FALSE(guard.reset());
  guard.move_ptp(kSomewhere, 1s);
  EXPECT_EQ(robot.moves, 2);
}

TEST(MotionGuard, AnAbortWhileAMoveRunsFailsThatMove) {
  CountingRobot robot;
  MotionGuard guard(&robot);
  robot.on_move = [&] { guard.abort("during"); };
  EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::stopped);
}

TEST(MotionGuard, ANonFiniteTargetIsNeverSent) {
  CountingRobot robot;
  MotionGuard guard(&robot);
  geometry::Pose bad = kSomewhere;
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(kind_of([&] { guard.move_ptp(bad, 1s); }), RobotError::Kind::fault);
  bad = kSomewhere;
  bad.linear()(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(kind_of([&] { guard.move_ptp(bad, 1s); }), RobotError::Kind::fault);
  EXPECT_EQ(robot.moves, 0);
}

TEST(MotionGuard, AnyErrorThatIsNotARobotErrorStopsAndLatches) {
  for (int which = 0; which < 3; ++which) {
    CountingRobot robot;
    MotionGuard guard(&robot);
    robot.on_move = [which] {
      if (which == 0) throw std::logic_error("a bug");
      if (which == 1) throw std::bad_alloc();
      throw 42;
    };
    EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::stopped) << which;
    EXPECT_EQ(robot.stops, 1) << which;
    EXPECT_TRUE(guard.latched()) << which;
    EXPECT_NE(guard.latch_reason().find("unexpected error"), std::string::npos)
        << guard.latch_reason();
  }
}

TEST(MotionGuard, AnArmHaltedFromOutsideLatches) {
  CountingRobot robot;
  MotionGuard guard(&robot);
  robot.on_move = [] {
    throw RobotError(RobotError::Kind::stopped, "the arm stopped 12 mm from the target");
  };
  EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::stopped);
  EXPECT_TRUE(guard.latched());
  robot.on_move = [] { throw RobotError(RobotError::Kind::timeout, "slow"); };
  guard.reset();
  EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::timeout);
  EXPECT_FALSE(guard.latched());  // an ordinary fault is the sequencer's to handle
}

TEST(MotionGuard, ARobotAttachedWhileLatchedIsStoppedAtOnce) {
  CountingRobot first, second;
  MotionGuard guard(&first);
  guard.abort("x");
  guard.attach(&second);
  EXPECT_EQ(second.stops, 1);
  EXPECT_EQ(kind_of([&] { guard.move_ptp(kSomewhere, 1s); }), RobotError::Kind::stopped);
  EXPECT_EQ(second.moves, 0);
  MotionGuard empty;
  EXPECT_EQ(kind_of([&] { empty.move_ptp(kSomewhere, 1s); }), RobotError::Kind::link_lost);
}

}  // namespace
}  // namespace parapick::cell
