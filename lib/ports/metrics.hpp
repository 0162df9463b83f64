// The Metrics port: the figures a cell reports to whoever watches many cells (Prometheus through
// drivers/metrics, README "Watching many cells"). lib knows no HTTP and no metrics library: the
// run's events become these calls in cell::MetricsEventSink (lib/cell/metrics_sink.hpp), and the
// figures that are not events (a Modbus round trip, a reconnect, a control request, the mode) are
// reported by the code that sees them, through this same interface passed down the wiring.
//
// Contract for every implementation:
//   - Thread-safety: every call may come from any thread at any time (the sequencer's worker, the
//     Modbus client under its lock, the daemon's io thread, a scrape).
//   - Never throws, never blocks on I/O: a call costs a few counter updates (bench/metrics_bench:
//     under 20 us for all the calls of one operation). A figure that cannot be recorded is lost.
//   - Units are in the parameters' names: seconds, millimetres, degrees.
//   - Label values (part, target, station, outcome, command) are the job's and the vocabularies'
//     names; an implementation may keep one series per distinct value for the process' life.
// no_metrics() is the default everywhere: with metrics off nothing changes.
#pragma once

#include <optional>
#include <string_view>

namespace parapick::ports {

class Metrics {
 public:
  virtual ~Metrics() = default;

  // --- the run (from the events: cell::MetricsEventSink)
  /// An operation ended: its outcome (config::Outcome's name) and its cycle time.
  virtual void operation(std::string_view part, std::string_view target, std::string_view outcome,
                         double cycle_s) noexcept = 0;
  /// An alignment converged after `moves` robot moves. The final error: `truth` true when it is
  /// the simulation's true error (dry run), false when it is the measured residual (real cell).
  virtual void alignment(std::string_view phase, int moves, std::optional<double> lateral_mm,
                         std::optional<double> depth_mm, bool truth) noexcept = 0;
  /// One stop's detection: `result` "found" or the failure outcome's name; `seconds` the
  /// software's time of the step (detection, pose and control), when known.
  virtual void detection(std::string_view result, std::optional<double> seconds) noexcept = 0;
  /// The coarse (first) move of an alignment at a station: how far the marker was from where the
  /// look pose expected it (the drift `parapick review` warns about).
  virtual void coarse_correction(std::string_view phase, std::string_view station, double mm,
                                 double deg) noexcept = 0;
  /// Where the job is: the operation under way (0-based) in its cycle (0-based).
  virtual void progress(int cycle, int operation) noexcept = 0;

  // --- the robot (cell::MeteredRobot, drivers/hiwin)
  virtual void robot_move() noexcept = 0;
  /// A robot command failed: `kind` the RobotError kind's name (fault, timeout, link_lost, ...).
  virtual void robot_fault(std::string_view kind) noexcept = 0;
  virtual void robot_reconnect() noexcept = 0;
  virtual void robot_link(bool up) noexcept = 0;
  /// One Modbus request's round trip (drivers/modbus, through drivers/hiwin).
  virtual void modbus_request(double seconds) noexcept = 0;

  // --- the daemon (app/daemon)
  virtual void control_request(std::string_view command) noexcept = 0;
  /// The daemon's mode (app/daemon/mode.hpp's names): one series per mode, 1 for this one.
  virtual void mode(std::string_view mode) noexcept = 0;
  virtual void abort_latch(bool latched) noexcept = 0;
  /// How old the camera's newest frame is (the watchdog's staleness figure).
  virtual void camera_frame_age(double seconds) noexcept = 0;
};

/// Records nothing: the default when the cell file has no `metrics:` section, and the base of a
/// recorder that wants only a few figures (a test's).
class NoMetrics : public Metrics {
 public:
  void operation(std::string_view, std::string_view, std::string_view, double) noexcept override {}
  void alignment(std::string_view, int, std::optional<double>, std::optional<double>,
                 bool) noexcept override {}
  void detection(std::string_view, std::optional<double>) noexcept override {}
  void coarse_correction(std::string_view, std::string_view, double, double) noexcept override {}
  void progress(int, int) noexcept override {}
  void robot_move() noexcept override {}
  void robot_fault(std::string_view) noexcept override {}
  void robot_reconnect() noexcept override {}
  void robot_link(bool) noexcept override {}
  void modbus_request(double) noexcept override {}
  void control_request(std::string_view) noexcept override {}
  void mode(std::string_view) noexcept override {}
  void abort_latch(bool) noexcept override {}
  void camera_frame_age(double) noexcept override {}
};

/// The one process-wide NoMetrics (stateless, so sharing it is safe).
inline Metrics& no_metrics() {
  static NoMetrics none;
  return none;
}

}  // namespace parapick::ports
