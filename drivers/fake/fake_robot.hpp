// The fake robot: the Robot port on a simulated cell (lib/sim/world.hpp), for dry runs and tests.
//
// Motion takes the world's modelled time multiplied by `time_scale` (0: instant, 1: real time); a
// move whose scaled time exceeds its deadline throws RobotError(timeout) after the deadline.
// stop() is sticky until release(), as the port says; a timed move (time_scale > 0) halts at the
// next 10 ms slice (the world keeps the commanded pose: the fake has no partial moves). Faults can
// be injected for tests. Thread-safety: as the Robot port; stop() may come from
// another thread.
#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "lib/ports/robot.hpp"
#include "lib/sim/world.hpp"

namespace parapick::drivers {

class FakeRobot final : public ports::Robot {
 public:
  FakeRobot(std::shared_ptr<sim::SimWorld> world, double time_scale = 0.0);

  geometry::Pose base_T_tool() override;
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;
  void stop() noexcept override;
  void release() noexcept override;
  ports::RobotStatus status() override;

  /// Called after every completed move with its index (1-based): tests use it to change the world
  /// mid-alignment (remove a marker, ...).
  void on_move(std::function<void(int)> hook) { on_move_ = std::move(hook); }
  /// The next move fails with this error instead of moving.
  void fail_next_move(ports::RobotError::Kind kind) { fail_next_ = static_cast<int>(kind) + 1; }
  /// The next move throws std::logic_error instead of moving: an error nobody planned for.
  void throw_next_move() { throw_next_ = true; }
  int moves() const { return moves_; }

 private:
  std::shared_ptr<sim::SimWorld> world_;
  double time_scale_;
  std::function<void(int)> on_move_;
  int fail_next_ = 0;
  bool throw_next_ = false;
  int moves_ = 0;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace parapick::drivers
