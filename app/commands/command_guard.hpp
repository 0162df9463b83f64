// The last step of every one-shot command: a failure the command expects (a file it cannot read,
// a bad value, an arm or a camera that does not answer) becomes one line on stderr, "PREFIX:
// what" ("parapick check: camera: ..."), and the exit status of commands.hpp, instead of main's
// generic "parapick: error:". What counts as the hardware's fault (exit 3) rather than the
// input's (exit 2) is the command's: `run` blames the robot only while wiring, `detect` reads a
// recorded camera source as input.
#pragma once

#include <stdexcept>
#include <string_view>

namespace parapick::app {

/// Which failures are reported as the hardware's (kExitRobot) instead of bad input.
enum class Blame {
  input,             ///< every std::runtime_error is bad input (kExitBadInput)
  robot,             ///< ports::RobotError is kExitRobot
  robot_and_camera,  ///< ports::RobotError, and ports::CameraError ("PREFIX: camera: what")
};

/// Prints the line for `e` to stderr and returns its exit status (kExitRobot or kExitBadInput).
int command_failed(std::string_view prefix, const std::exception& e, Blame blame);

/// Runs `body`, which returns the exit status, and reports a std::runtime_error it throws
/// (ConfigError, FileError, ImageFileError, RobotError, CameraError) with command_failed.
/// Anything else (a bug, std::bad_alloc) goes on to main's handler.
template <typename Body>
int guard_command(std::string_view prefix, Blame blame, Body&& body) {
  try {
    return body();
  } catch (const std::runtime_error& e) {
    return command_failed(prefix, e, blame);
  }
}

}  // namespace parapick::app
