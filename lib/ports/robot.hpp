// The Robot port: what the core needs from an arm. The HIWIN driver and the fake robot implement
// it.
//
// Poses are the tool (flange/TCP) frame in the robot base frame, mm and radians, as the controller
// believes them (its forward kinematics); the real arm may differ by its calibration error.
// Every call that waits has a deadline; an implementation throws RobotError when it passes.
// stop() is sticky: from the moment it is called every motion command (move, gripper) fails with
// RobotError(stopped) until release(), so a STOP that races the start of a command is never lost
// (ISO 14118: no unexpected start-up). Who may release is the caller's policy (cell::MotionGuard).
// Thread-safety: one caller at a time (the sequencer); stop() and release() from any thread.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>

#include "lib/geometry/pose.hpp"

namespace parapick::ports {

class RobotError : public std::runtime_error {
 public:
  enum class Kind {
    fault,          ///< the controller reports an alarm or refused the command
    timeout,        ///< a deadline passed (the message names it)
    link_lost,      ///< the connection to the controller failed
    not_supported,  ///< the driver cannot do this (the HIWIN register map has no address for it)
    stopped,  ///< refused or halted by a STOP: ours (stop()) or the arm's own (pendant, e-stop)
  };
  RobotError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct RobotStatus {
  bool idle = true;  ///< not moving
  bool gripper_closed = false;
  bool fault = false;
  std::string fault_text;
};

class Robot {
 public:
  virtual ~Robot() = default;

  /// The tool pose in the base frame, as the controller reports it.
  virtual geometry::Pose base_T_tool() = 0;

  /// Point-to-point move to `base_T_tool`; returns when the arm has stopped there. The caller has
  /// checked the pose against the workspace. Throws RobotError (fault, timeout after `deadline`).
  virtual void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) = 0;

  /// Closes or opens the gripper and waits for it. Throws RobotError.
  virtual void set_gripper(bool closed, std::chrono::milliseconds deadline) = 0;

  /// Stops any motion now, and refuses every motion command until release(). Never throws.
  virtual void stop() noexcept = 0;
  /// Lets motion commands through again after stop(). Sends nothing to the arm. Never throws.
  virtual void release() noexcept = 0;

  virtual RobotStatus status() = 0;
};

}  // namespace parapick::ports
