#include "app/commands/command_guard.hpp"

#include <iostream>

#include "app/commands/commands.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/robot.hpp"

namespace parapick::app {

int command_failed(std::string_view prefix, const std::exception& e, Blame blame) {
  if (blame != Blame::input && dynamic_cast<const ports::RobotError*>(&e)) {
    std::cerr << prefix << ": " << e.what() << "\n";
    return kExitRobot;
  }
  if (blame == Blame::robot_and_camera && dynamic_cast<const ports::CameraError*>(&e)) {
    std::cerr << prefix << ": camera: " << e.what() << "\n";
    return kExitRobot;
  }
  std::cerr << prefix << ": " << e.what() << "\n";
  return kExitBadInput;
}

}  // namespace parapick::app
