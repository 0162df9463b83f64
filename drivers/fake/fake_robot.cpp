#include "drivers/fake/fake_robot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace parapick::drivers {

using ports::RobotError;

FakeRobot::FakeRobot(std::shared_ptr<sim::SimWorld> world, double time_scale)
    : world_(std::move(world)), time_scale_(time_scale) {}

geometry::Pose FakeRobot::base_T_tool() {
  return world_->nominal_base_T_tool();
}

void FakeRobot::move_ptp(const geometry::Pose& target, std::chrono::milliseconds deadline) {
  if (stop_requested_)
    throw RobotError(RobotError::Kind::stopped, "fake robot: move refused: STOP was requested");
  if (fail_next_) {
    const auto kind = static_cast<RobotError::Kind>(fail_next_ - 1);
    fail_next_ = 0;
    throw RobotError(kind, "fake robot: injected fault");
  }
  if (throw_next_) {
    throw_next_ = false;
    throw std::logic_error("fake robot: injected unexpected error");
  }
  const double seconds = world_->command_move(target) * time_scale_;
  const auto wait =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(seconds));
  const auto wait_for = [this](std::chrono::milliseconds total) {
    const auto end = std::chrono::steady_clock::now() + total;
    while (std::chrono::steady_clock::now() < end) {
      if (stop_requested_)
        throw RobotError(RobotError::Kind::stopped, "fake robot: move stopped on request");
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
          std::chrono::milliseconds(10), end - std::chrono::steady_clock::now()));
    }
  };
  if (wait > deadline) {
    wait_for(deadline);
    throw RobotError(
        RobotError::Kind::timeout,
        fmt::format("move did not finish within its deadline of {} ms (it needs {} ms)",
                    deadline.count(), wait.count()));
  }
  if (wait.count() > 0) wait_for(wait);
  ++moves_;
  if (on_move_) on_move_(moves_);
}

void FakeRobot::set_gripper(bool closed, std::chrono::milliseconds /*deadline*/) {
  if (stop_requested_)
    throw RobotError(RobotError::Kind::stopped, "fake robot: gripper refused: STOP was requested");
  if (closed)
    world_->close_gripper();
  else
    world_->open_gripper();
}

void FakeRobot::stop() noexcept {
  stop_requested_ = true;
}

void FakeRobot::release() noexcept {
  stop_requested_ = false;
}

ports::RobotStatus FakeRobot::status() {
  ports::RobotStatus s;
  s.gripper_closed = world_->gripper_closed();
  return s;
}

}  // namespace parapick::drivers
