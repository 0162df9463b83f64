// The subcommands of the parapick executable. Each registers itself on the CLI11 app and, when
// run, leaves its process exit status in `exit_code`:
//   0 done, 1 done but the asked-for thing was not found (detect), 2 bad input (files, options),
//   3 the robot could not be reached or refused.
#pragma once

#include <CLI/CLI.hpp>

namespace parapick::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNotFound = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitRobot = 3;  ///< the robot could not be reached, or refused

void add_render_command(CLI::App& app, int& exit_code);
void add_detect_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);
void add_robot_command(CLI::App& app, int& exit_code);
void add_calibrate_command(CLI::App& app, int& exit_code);
void add_replay_command(CLI::App& app, int& exit_code);
void add_check_command(CLI::App& app, int& exit_code);
void add_serve_command(CLI::App& app, int& exit_code);
void add_review_command(CLI::App& app, int& exit_code);

}  // namespace parapick::app
