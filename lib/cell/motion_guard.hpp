// MotionGuard: the abort latch, in front of the Robot port. It is the one place that decides
// whether a motion command may leave the process; the sequencer and everything above it only ever
// hold the guard.
//
//   - abort(why): the latch is set first, then STOP goes to the robot. From then on every motion
//     command (move, gripper; home is a move) is refused with RobotError(stopped) before the robot
//     sees it, until reset() — an operator's `parapick ctl reset` — or the end of the process.
//   - The robot's own stop() is sticky (the port's contract), so a command that passed the check
//     just before abort() is refused or halted by the robot itself: no race lets one through.
//   - stop() on the guard is abort("STOP"); release() is reset().
//   - Every target is checked finite before it is forwarded (nothing is sent otherwise).
//   - An arm that halted by itself (RobotError(stopped) from the robot: pendant, emergency stop,
//     `parapick robot stop`) latches, and so does any exception that is not a RobotError (a bug,
//     std::bad_alloc, cv::Exception): STOP, latch, and a RobotError(stopped) naming the cause.
//   - Pose and status reads pass while latched: they never move anything.
// The robot behind the guard may be swapped between commands (attach): a dry run's fresh simulated
// cell per cycle; the latch stays. Thread-safety: the commands from one thread (the port's rule);
// abort(), reset() and latched() from any; attach() only while no command is in flight (from the
// commanding thread between commands, or when it is idle), and before the old robot is destroyed:
// a command keeps the robot it was admitted to until it returns.
#pragma once

#include <atomic>
#include <mutex>
#include <string>

#include "lib/ports/robot.hpp"

namespace parapick::cell {

class MotionGuard final : public ports::Robot {
 public:
  /// `robot` may be nullptr (nothing attached yet: every call throws RobotError(link_lost)).
  explicit MotionGuard(ports::Robot* robot = nullptr) : robot_(robot) {}

  /// The robot commands go to from now on. While latched the new robot is stopped at once.
  void attach(ports::Robot* robot) noexcept;

  /// Sets the latch, then sends STOP. Idempotent; the first reason is kept. Never throws.
  void abort(const std::string& why) noexcept;
  /// Clears the latch (and the robot's sticky stop). Returns false when nothing was latched.
  bool reset() noexcept;
  bool latched() const noexcept { return latched_; }
  /// Why the latch was set ("" when it is not).
  std::string latch_reason() const;
  /// Motion commands refused by the latch since the process started.
  int refused() const noexcept { return refused_; }

  geometry::Pose base_T_tool() override;
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;
  void stop() noexcept override { abort("STOP"); }
  void release() noexcept override { reset(); }
  ports::RobotStatus status() override;

 private:
  ports::Robot& admit(const std::string& what);
  ports::Robot& reader(const std::string& what);
  template <typename F>
  void command(const std::string& what, F&& f);

  mutable std::mutex mutex_;  // robot_ and reason_
  ports::Robot* robot_;
  std::string reason_;
  std::atomic<bool> latched_{false};
  std::atomic<int> refused_{0};
};

}  // namespace parapick::cell
