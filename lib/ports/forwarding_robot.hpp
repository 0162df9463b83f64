// ForwardingRobot: the base of the decorators that stand in front of another Robot (recording a
// run, mirroring the arm into the simulated world, rehearsed faults). Every call goes to the inner
// robot unchanged, so a decorator overrides only the calls it adds to, and a call added to the
// port later reaches the arm through every decorator without touching them.
// The inner robot must outlive the decorator. Thread-safety: as the Robot port (the inner's).
#pragma once

#include "lib/ports/robot.hpp"

namespace parapick::ports {

class ForwardingRobot : public Robot {
 public:
  explicit ForwardingRobot(Robot& inner) : inner_(inner) {}

  geometry::Pose base_T_tool() override { return inner_.base_T_tool(); }
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override {
    inner_.move_ptp(base_T_tool, deadline);
  }
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override {
    inner_.set_gripper(closed, deadline);
  }
  void stop() noexcept override { inner_.stop(); }
  void release() noexcept override { inner_.release(); }
  RobotStatus status() override { return inner_.status(); }

 protected:
  /// The robot the calls go to.
  Robot& inner() { return inner_; }

 private:
  Robot& inner_;
};

}  // namespace parapick::ports
