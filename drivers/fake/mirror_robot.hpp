// MirrorRobot: a real Robot driver (e.g. HiwinRobot against the fake controller) whose motion the
// simulated cell follows, so that the simulated camera renders from the pose the controller
// reports. Used by dry runs with `robot.driver: hiwin`: every call goes to the inner driver first;
// after a move the world takes the controller's read-back pose as its commanded pose (applying
// its kinematic error), and the gripper's state is mirrored into the world.
// Thread-safety: as the Robot port.
#pragma once

#include <memory>

#include "lib/ports/forwarding_robot.hpp"
#include "lib/sim/world.hpp"

namespace parapick::drivers {

class MirrorRobot final : public ports::ForwardingRobot {
 public:
  MirrorRobot(ports::Robot& inner, std::shared_ptr<sim::SimWorld> world);

  /// Moves the world to where the controller says the tool is now (call once after connecting).
  void sync();

  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;

 private:
  std::shared_ptr<sim::SimWorld> world_;
};

}  // namespace parapick::drivers
