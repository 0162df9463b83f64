// The Metrics port (lib/ports/metrics.hpp) kept in a prometheus-cpp registry and, when the cell
// file asks for it (`metrics: {listen: HOST:PORT}`), served in Prometheus' text format by
// prometheus-cpp's pull exposer (civetweb) at http://HOST:PORT/metrics.
//
// The series (README "Watching many cells" lists them with their labels):
//   counters   parapick_operations_total{outcome,part,target}, parapick_alignments_total{phase},
//              parapick_robot_moves_total, parapick_detections_total{result},
//              parapick_robot_faults_total{kind}, parapick_robot_reconnects_total,
//              parapick_control_requests_total{command}
//   histograms parapick_cycle_time_seconds, parapick_moves_per_alignment{phase},
//              parapick_final_lateral_error_mm{phase,source}, parapick_final_depth_error_mm{...}
//              (source: truth in a dry run, measured on a real cell), parapick_detection_seconds,
//              parapick_modbus_request_seconds
//   gauges     parapick_mode{mode}, parapick_abort_latched, parapick_robot_link_up,
//              parapick_camera_frame_age_seconds, parapick_job_cycle, parapick_job_operation,
//              parapick_coarse_correction_mm{phase,station}, parapick_coarse_correction_deg{...},
//              parapick_build_info{version,strategy,detector} (always 1)
// Thread-safety: every call, exposition() and scrapes, from any thread (prometheus-cpp's own
// locks). A label set is kept for the process' life once seen (a job's part and target names).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lib/ports/metrics.hpp"

namespace parapick::metrics {

/// The exposer could not listen (address in use, not an address of this host, refused).
class MetricsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MetricsOptions {
  std::string version, strategy, detector;  ///< parapick_build_info's labels
  /// Every mode parapick_mode has a series for from the start (0 until it is the current one), so
  /// that a query for a mode never finds nothing. A mode reported later is added when first seen.
  std::vector<std::string> modes;
  /// Label values whose series exist from the start at 0, for the same reason: a rate() or an
  /// alert on a fault kind, a detection result, a phase or a control command that has not
  /// happened yet finds 0, not nothing. parapick_robot_faults_total{kind},
  /// parapick_detections_total{result}, parapick_alignments_total{phase} and
  /// parapick_moves_per_alignment{phase}, parapick_control_requests_total{command}. A value not
  /// listed gets its series when first reported.
  std::vector<std::string> fault_kinds, detection_results, phases, commands;
};

class PrometheusMetrics final : public ports::Metrics {
 public:
  explicit PrometheusMetrics(const MetricsOptions& options);
  ~PrometheusMetrics() override;
  PrometheusMetrics(const PrometheusMetrics&) = delete;
  PrometheusMetrics& operator=(const PrometheusMetrics&) = delete;

  /// Starts serving GET /metrics on `host_port` ("127.0.0.1:9464": what the cell file's
  /// metrics.listen holds; nothing else is ever bound). Two threads of its own. Throws MetricsError
  /// naming the address when it cannot listen (Debian's civetweb also fails on "[::1]:PORT", which
  /// the cell file therefore refuses). At most once.
  void listen(const std::string& host_port);
  /// The port listened on (0 before listen()).
  int port() const;

  /// The registry in Prometheus' text exposition format: what a scrape returns.
  std::string exposition() const;

  void operation(std::string_view part, std::string_view target, std::string_view outcome,
                 double cycle_s) noexcept override;
  void alignment(std::string_view phase, int moves, std::optional<double> lateral_mm,
                 std::optional<double> depth_mm, bool truth) noexcept override;
  void detection(std::string_view result, std::optional<double> seconds) noexcept override;
  void coarse_correction(std::string_view phase, std::string_view station, double mm,
                         double deg) noexcept override;
  void progress(int cycle, int operation) noexcept override;
  void robot_move() noexcept override;
  void robot_fault(std::string_view kind) noexcept override;
  void robot_reconnect() noexcept override;
  void robot_link(bool up) noexcept override;
  void modbus_request(double seconds) noexcept override;
  void control_request(std::string_view command) noexcept override;
  void mode(std::string_view mode) noexcept override;
  void abort_latch(bool latched) noexcept override;
  void camera_frame_age(double seconds) noexcept override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace parapick::metrics
