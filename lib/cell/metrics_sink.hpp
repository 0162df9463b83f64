// The run's events as figures (lib/ports/metrics.hpp): an EventSink that turns each cell::Event
// into Metrics calls, and a robot decorator that counts the commands the events do not show (every
// PTP move, transfers included, and every RobotError). Neither knows how the figures are kept or
// exposed; drivers/metrics keeps them for Prometheus.
//
// What each event contributes:
//   operation_start   progress(cycle, operation)
//   look, step        detection("found", compute_ms) when the stop saw the marker; a retry
//                     announced with a detection outcome (marker_not_found, ambiguous,
//                     marker_left_image) detection(outcome); the coarse step's commanded move
//                     coarse_correction(phase, station, |t| mm, angle deg)
//   aligned           detection("found", ...) and alignment(phase, moves, final error)
//   operation_end     operation(part, target, outcome, duration_s); a detection outcome also
//                     detection(outcome) (the last attempt, which announces no retry)
// The final error is the simulation's truth when the event carries it (dry run), else the measured
// residual: the depth error |e6| and the lateral error hypot(e1, e2) px at the station's goal depth
// through the camera's mean focal length (the marker is aligned, so it is at that depth).
// Thread-safety: emit() is called by the sequencer's one thread; the Metrics it reports to is
// thread-safe by its own contract. Nothing here throws out of emit().
#pragma once

#include <array>
#include <string>
#include <unordered_map>

#include "lib/cell/events.hpp"
#include "lib/common/vocabulary.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/recovery_policy.hpp"
#include "lib/ports/forwarding_robot.hpp"
#include "lib/ports/metrics.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::cell {

class MetricsEventSink final : public EventSink {
 public:
  /// Copies what it needs of the job (each station's goal depth) and the camera (the focal length):
  /// neither needs to outlive it. `metrics` must.
  MetricsEventSink(ports::Metrics& metrics, const config::JobConfig& job,
                   const vision::CameraModel& camera);
  void emit(const Event& e) noexcept override;

 private:
  std::optional<double> measured_lateral_mm(const Event& e) const;

  ports::Metrics& metrics_;
  std::unordered_map<std::string, double> part_depth_mm_, target_depth_mm_;
  double focal_px_;
};

/// In front of another robot (the motion guard, in the daemon): counts each PTP move as it is
/// commanded and each RobotError as it passes, then rethrows it unchanged. The inner robot and the
/// metrics must outlive it. Thread-safety: the Robot port's.
class MeteredRobot final : public ports::ForwardingRobot {
 public:
  MeteredRobot(ports::Robot& inner, ports::Metrics& metrics)
      : ForwardingRobot(inner), metrics_(metrics) {}
  geometry::Pose base_T_tool() override;
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;

 private:
  /// Runs `f`, counting a RobotError it throws before it goes on up.
  template <typename F>
  auto counted(F&& f) -> decltype(f());
  ports::Metrics& metrics_;
};

/// Every RobotError kind and the name it is counted under (parapick_robot_faults_total{kind}).
inline constexpr common::Vocabulary<ports::RobotError::Kind, 5> kRobotErrorKinds{{{
    {ports::RobotError::Kind::fault, "fault"},
    {ports::RobotError::Kind::timeout, "timeout"},
    {ports::RobotError::Kind::link_lost, "link_lost"},
    {ports::RobotError::Kind::not_supported, "not_supported"},
    {ports::RobotError::Kind::stopped, "stopped"},
}}};
constexpr std::string_view to_string(ports::RobotError::Kind k) {
  return kRobotErrorKinds.name(k);
}

/// The outcomes that mean a stop's detection failed, counted as parapick_detections_total{result}
/// beside "found" (the other outcomes fail later, with the marker seen).
inline constexpr std::array<config::Outcome, 3> kDetectionFailures{
    config::Outcome::marker_not_found, config::Outcome::ambiguous,
    config::Outcome::marker_left_image};

}  // namespace parapick::cell
