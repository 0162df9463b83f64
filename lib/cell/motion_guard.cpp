#include "lib/cell/motion_guard.hpp"

#include <fmt/format.h>

#include <exception>

namespace parapick::cell {

using ports::RobotError;

void MotionGuard::attach(ports::Robot* robot) noexcept {
  std::lock_guard lock(mutex_);
  robot_ = robot;
  if (robot_ && latched_) robot_->stop();
}

void MotionGuard::abort(const std::string& why) noexcept {
  // STOP under the lock: the robot cannot be swapped (and freed) while it is being stopped. A
  // command waiting in admit() meanwhile is refused after.
  std::lock_guard lock(mutex_);
  if (!latched_) {
    try {
      reason_ = why;
    } catch (...) {  // out of memory for the text: the latch matters, not its words
    }
  }
  latched_ = true;  // before STOP: a command checking from now on is refused
  if (robot_) robot_->stop();
}

bool MotionGuard::reset() noexcept {
  std::lock_guard lock(mutex_);
  const bool was = latched_.exchange(false);
  reason_.clear();
  if (robot_) robot_->release();
  return was;
}

std::string MotionGuard::latch_reason() const {
  std::lock_guard lock(mutex_);
  return reason_;
}

ports::Robot& MotionGuard::admit(const std::string& what) {
  std::lock_guard lock(mutex_);
  if (latched_) {
    ++refused_;
    throw RobotError(RobotError::Kind::stopped,
                     fmt::format("{}: refused: motion is latched after an abort ({}); nothing "
                                 "sent. Look at the cell, then "
                                 "`parapick ctl reset`",
                                 what, reason_));
  }
  if (!robot_) throw RobotError(RobotError::Kind::link_lost, what + ": no robot connected");
  return *robot_;
}

template <typename F>
void MotionGuard::command(const std::string& what, F&& f) {
  ports::Robot& robot = admit(what);
  try {
    f(robot);
  } catch (const RobotError& e) {
    if (e.kind() == RobotError::Kind::stopped)
      abort(e.what());  // halted by us, or by the arm itself
    throw;
  } catch (const std::exception& e) {
    const std::string why = fmt::format("{}: unexpected error: {}", what, e.what());
    abort(why);
    throw RobotError(RobotError::Kind::stopped, why + "; STOP sent, motion latched");
  } catch (...) {
    const std::string why = what + ": unexpected error of unknown type";
    abort(why);
    throw RobotError(RobotError::Kind::stopped, why + "; STOP sent, motion latched");
  }
  // The command finished, but an abort came while it ran: the caller must not go on as if not.
  if (latched_)
    throw RobotError(RobotError::Kind::stopped, what + ": aborted while it ran; motion latched");
}

ports::Robot& MotionGuard::reader(const std::string& what) {
  std::lock_guard lock(mutex_);
  if (!robot_) throw RobotError(RobotError::Kind::link_lost, what + ": no robot connected");
  return *robot_;
}

geometry::Pose MotionGuard::base_T_tool() {
  return reader("read pose").base_T_tool();
}

void MotionGuard::move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) {
  if (!base_T_tool.matrix().allFinite())
    throw RobotError(
        RobotError::Kind::fault,
        "move: refused: the target is not a finite pose (a computation failed); nothing sent");
  command("move", [&](ports::Robot& r) { r.move_ptp(base_T_tool, deadline); });
}

void MotionGuard::set_gripper(bool closed, std::chrono::milliseconds deadline) {
  command(closed ? "close the gripper" : "open the gripper",
          [&](ports::Robot& r) { r.set_gripper(closed, deadline); });
}

ports::RobotStatus MotionGuard::status() {
  return reader("status").status();
}

}  // namespace parapick::cell
