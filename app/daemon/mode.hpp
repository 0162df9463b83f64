// The daemon's mode: what `parapick ctl status` reports as "state" and systemd's STATUS= line.
//
// clang-format off
//
//   starting ──► idle ──(load)──► ready ◄──────────────────────────────────────┐
//      │                            │                                          │ the job ended:
//      │ a part may be held         │ start                                    │  completed (done),
//      ▼ (state.json)               ▼          pause                           │  stop (parked home),
//   awaiting_operator ──(ack)──► running ───────────► paused                   │  abort, a fault:
//      ▲                          │   ▲ ◄─────────────  │                      │  nothing more moved
//      │                          │   └──── resume ─────┘                      │
//      │                          │ stop, abort, SIGTERM/SIGINT (from paused too)
//      │                          ▼                                            │
//      └──── part maybe held, ── stopping ─────────────────────────────────────┘
//            state not saved
//
// clang-format on
//
// Orthogonal to the mode, the abort latch (lib/cell/motion_guard.hpp): set by `ctl abort` (in any
// mode), SIGTERM/SIGINT during a job, an arm halted from outside, or an unexpected error; while it
// is set no motion command leaves the process and start/ack are refused, until `ctl reset`.
// A restart never moves by itself: it comes up ready (with a resume plan for `ctl start`) or
// awaiting_operator; only `service: {resume_after_crash: automatic}` resumes, and only after a
// crash while running, with the robot link and camera healthy and no part held.
#pragma once

#include <string_view>

namespace parapick::app {

enum class Mode { starting, idle, ready, running, paused, stopping, awaiting_operator };

constexpr std::string_view to_string(Mode m) {
  switch (m) {
    case Mode::starting:
      return "starting";
    case Mode::idle:
      return "idle";
    case Mode::ready:
      return "ready";
    case Mode::running:
      return "running";
    case Mode::paused:
      return "paused";
    case Mode::stopping:
      return "stopping";
    case Mode::awaiting_operator:
      return "awaiting_operator";
  }
  return "?";
}

/// A job's worker may be commanding the arm.
constexpr bool job_active(Mode m) {
  return m == Mode::running || m == Mode::paused || m == Mode::stopping;
}

}  // namespace parapick::app
