#include "drivers/fake/mirror_robot.hpp"

namespace parapick::drivers {

MirrorRobot::MirrorRobot(ports::Robot& inner, std::shared_ptr<sim::SimWorld> world)
    : ForwardingRobot(inner), world_(std::move(world)) {}

void MirrorRobot::sync() {
  world_->command_move(inner().base_T_tool());
}

void MirrorRobot::move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) {
  try {
    inner().move_ptp(base_T_tool, deadline);
  } catch (const ports::RobotError&) {
    try {
      sync();  // the arm is wherever the controller stopped it
    } catch (const ports::RobotError&) {
    }
    throw;
  }
  sync();
}

void MirrorRobot::set_gripper(bool closed, std::chrono::milliseconds deadline) {
  inner().set_gripper(closed, deadline);
  if (closed)
    world_->close_gripper();
  else
    world_->open_gripper();
}

}  // namespace parapick::drivers
