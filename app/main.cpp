// parapick: the command-line entry point. Wires subcommands; all work happens in lib/ and drivers/.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "app/commands/commands.hpp"
#include "lib/common/log.hpp"

namespace {
int run(int argc, char** argv) {
  CLI::App app{
      "parapick " PARAPICK_VERSION
      " - eye-in-hand pick and place on parallelogram markers (Shih & Lee, Sensors 2018).\n"
      "Exit status: 0 done, 1 marker not found or an operation failed, 2 bad input (file, key or "
      "option),\n"
      "3 the robot could not be reached or refused."};
  app.set_version_flag("--version", "parapick " PARAPICK_VERSION);
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose,
               "Log debug detail to stderr (by default warnings and errors; serve also says what "
               "it does: serving, reloads, resume plans, signals)");

  int exit_code = parapick::app::kExitOk;
  parapick::app::add_render_command(app, exit_code);
  parapick::app::add_detect_command(app, exit_code);
  parapick::app::add_run_command(app, exit_code);
  parapick::app::add_robot_command(app, exit_code);
  parapick::app::add_calibrate_command(app, exit_code);
  parapick::app::add_replay_command(app, exit_code);
  parapick::app::add_check_command(app, exit_code);
  parapick::app::add_serve_command(app, exit_code);
  parapick::app::add_review_command(app, exit_code);

  parapick::log::init(spdlog::level::warn);
  // The daemon's journal is where an operator reads what it did and when: its lifecycle lines are
  // info. A one-shot command's console shows its own progress, so its log stays quiet.
  app.parse_complete_callback([&] {
    parapick::log::set_level(verbose                       ? spdlog::level::debug
                             : app.got_subcommand("serve") ? spdlog::level::info
                                                           : spdlog::level::warn);
  });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return parapick::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "parapick: error: " << e.what() << "\n";
    return parapick::app::kExitBadInput;
  }
  return exit_code;
}
}  // namespace

// What escapes run() (an allocation failing while the command line is built, say) is reported and
// is exit status 2, never std::terminate.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "parapick: error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "parapick: error: an unknown exception\n";
  }
  return 2;
}
