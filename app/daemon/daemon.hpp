// parapick serve: one process that runs jobs for weeks. A Boost.Asio event loop owns the signals,
// the control socket and the watchdog; the sequencer runs on a thread of its own, so image
// processing never stalls either. Progress goes to state.json at every step that matters
// (lib/cell/run_state.hpp), events to the log directory.
//
// Lifecycle: load the cell (and job) files, connect the robot and the camera, then READY=1. A job
// found in progress in state.json resumes at the right operation, or waits for an operator decision
// (ctl ack) when a part may be in the gripper. SIGTERM/SIGINT: STOPPING=1, the operation under way
// finishes (nothing held is released early), exit 0. SIGHUP: reload the files when no job runs
// (at once, or when the running job ends); a bad file is logged and the old one kept.
#pragma once

#include <string>

namespace parapick::app {

struct DaemonOptions {
  std::string cell;
  std::string job;
  bool dry_run = false;
  std::string socket = "/run/parapick/control.sock";
  std::string state_dir = "/var/lib/parapick";
  std::string log_dir = "/var/log/parapick";
};

/// Runs until a signal stops it; returns the process exit status (0 after a clean stop, 2 for bad
/// input at startup, 3 when the robot or the camera cannot be reached).
int run_daemon(const DaemonOptions& options);

}  // namespace parapick::app
