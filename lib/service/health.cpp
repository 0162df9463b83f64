#include "lib/service/health.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace parapick::service {

using std::chrono::duration_cast;
using std::chrono::milliseconds;

std::chrono::steady_clock::duration stale_frame_limit(const config::CaptureConfig& capture) {
  const double periods_s = capture.fps > 0 ? 10.0 / capture.fps : 1.0;
  const auto limit =
      duration_cast<milliseconds>(std::chrono::duration<double>(periods_s)) + capture.latency;
  return std::max<std::chrono::steady_clock::duration>(limit, std::chrono::seconds(1));
}

HealthVerdict health_verdict(const HealthInputs& in) {
  if (in.job_running && in.sequencer_quiet > in.sequencer_limit)
    return {HealthProblem::sequencer_quiet,
            fmt::format("the sequencer has said nothing for {} s (limit {} s)",
                        duration_cast<std::chrono::seconds>(in.sequencer_quiet).count(),
                        duration_cast<std::chrono::seconds>(in.sequencer_limit).count())};
  if (in.camera_frame_age && *in.camera_frame_age > in.camera_limit)
    return {HealthProblem::camera_stale,
            fmt::format("the camera's newest frame is {} ms old (limit {} ms)",
                        duration_cast<milliseconds>(*in.camera_frame_age).count(),
                        duration_cast<milliseconds>(in.camera_limit).count())};
  if (!in.robot_link_error.empty())
    return {HealthProblem::robot_link, "robot link: " + in.robot_link_error};
  return {};
}

}  // namespace parapick::service
