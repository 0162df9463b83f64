// parapick serve: one process that runs jobs for weeks. A Boost.Asio event loop owns the signals,
// the control socket (control_server.hpp) and the watchdog; the sequencer runs on a worker thread
// of its own, so image processing never stalls either. Progress goes to state.json at every step
// that matters (run_progress.hpp, lib/config/state_file.hpp), events to the log directory. The
// modes and their transitions: mode.hpp.
//
// Stop categories (README, "Stop, abort, restart"):
//   - ctl stop: the operation under way finishes at its next safe boundary, the arm parks at home
//     (a checked transfer) unless a part may be held, then ready. Nothing more until ctl start.
//   - ctl abort, SIGTERM/SIGINT during a job, an arm halted from outside, an unexpected error:
//     STOP now (the move under way halts) and the abort latch (lib/cell/motion_guard.hpp): no
//     motion command of any kind leaves the process until ctl reset. A signal then exits 0.
//   - A restart never moves by itself: ready with a resume plan (ctl start), or awaiting_operator
//     when a part may be held; only service.resume_after_crash: automatic resumes after a crash
//     while running, when healthy and with nothing held.
// SIGHUP: reload the files when no worker runs (at once, else at the next cycle boundary or when
// the job ends); a bad file is logged and the old one kept.
#pragma once

#include <chrono>
#include <string>

namespace parapick::app {

struct DaemonOptions {
  std::string cell;
  std::string job;
  bool dry_run = false;
  std::string socket = "/run/parapick/control.sock";
  std::string state_dir = "/var/lib/parapick";
  std::string log_dir = "/var/log/parapick";
  std::chrono::milliseconds session_idle{60000};  ///< a control session silent this long is closed
};

/// Runs until a signal stops it; returns the process exit status (0 after a clean stop, 2 for bad
/// input at startup, 3 when the robot or the camera cannot be reached).
int run_daemon(const DaemonOptions& options);

}  // namespace parapick::app
