// RehearsalRobot: a dry run's rehearsed failures (the job's `simulation:` section) in front of
// whichever robot the dry run drives, the in-process fake or the HIWIN driver against a fake
// controller: at the listed moves (1-based, counted per simulated cell) it reports a fault
// (RobotError) or throws an error nobody planned for (std::logic_error), instead of moving.
// Everything else passes through. Thread-safety: as the Robot port.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/ports/forwarding_robot.hpp"

namespace parapick::drivers {

class RehearsalRobot final : public ports::ForwardingRobot {
 public:
  RehearsalRobot(ports::Robot& inner, std::vector<int> fault_moves, std::vector<int> error_moves)
      : ForwardingRobot(inner),
        fault_moves_(std::move(fault_moves)),
        error_moves_(std::move(error_moves)) {}

  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override {
    const int n = ++moves_;
    if (std::find(fault_moves_.begin(), fault_moves_.end(), n) != fault_moves_.end())
      throw ports::RobotError(ports::RobotError::Kind::fault,
                              "rehearsed robot fault (simulation: robot_fault_at_moves)");
    if (std::find(error_moves_.begin(), error_moves_.end(), n) != error_moves_.end())
      throw std::logic_error("rehearsed unexpected error (simulation: robot_error_at_moves)");
    inner().move_ptp(base_T_tool, deadline);
  }

 private:
  std::vector<int> fault_moves_, error_moves_;
  int moves_ = 0;
};

}  // namespace parapick::drivers
