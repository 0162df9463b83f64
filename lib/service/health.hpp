// The daemon's health verdict, which decides whether systemd's watchdog is pinged: the sequencer
// is alive (it has said something recently while a job runs), the camera streams (its newest frame
// is fresh), and the robot link answers. A verdict, not a timer: a wedged sequencer thread, a
// camera that stopped delivering or a dead controller link withholds WATCHDOG=1, and systemd
// restarts the service. Pure.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "lib/config/capture_config.hpp"

namespace parapick::service {

struct HealthInputs {
  using duration = std::chrono::steady_clock::duration;
  bool job_running = false;    ///< running or stopping: only then must the sequencer speak
  duration sequencer_quiet{};  ///< since its last event
  duration sequencer_limit{};  ///< longest silence that is still alive (a move's timeout, twice,
                               ///< and some)
  std::optional<duration> camera_frame_age;  ///< nullopt: a source that makes frames on request
  duration camera_limit{};
  std::string robot_link_error;  ///< "" when the link answered (or was not asked)
};

/// The longest a streaming camera may go without a frame: ten frame periods plus its latency, and
/// never under one second (a USB camera renegotiating is not yet dead).
std::chrono::steady_clock::duration stale_frame_limit(const config::CaptureConfig& capture);

/// Which check failed: the condition a log line is about while its figures change ("quiet for 31
/// s", "32 s", ...), and a reconnect's error text with them.
enum class HealthProblem { none, sequencer_quiet, camera_stale, robot_link };

struct HealthVerdict {
  HealthProblem problem = HealthProblem::none;
  std::string reason;  ///< "" when healthy, else why not, in one sentence for the log
  bool healthy() const { return problem == HealthProblem::none; }
};

/// The first failing check, in the order sequencer, camera, robot link.
HealthVerdict health_verdict(const HealthInputs& in);

}  // namespace parapick::service
