#include "drivers/metrics/prometheus_metrics.hpp"

#include <fmt/format.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include <map>
#include <mutex>

namespace parapick::metrics {

namespace {

using prometheus::Counter;
using prometheus::Family;
using prometheus::Gauge;
using prometheus::Histogram;
using prometheus::Registry;

Family<Counter>& counter(Registry& r, const char* name, const char* help) {
  return prometheus::BuildCounter().Name(name).Help(help).Register(r);
}
Family<Gauge>& gauge(Registry& r, const char* name, const char* help) {
  return prometheus::BuildGauge().Name(name).Help(help).Register(r);
}
Family<Histogram>& histogram(Registry& r, const char* name, const char* help) {
  return prometheus::BuildHistogram().Name(name).Help(help).Register(r);
}

// Buckets: a real arm's figures (a move 0.5-1 s, an operation 10-60 s) and a dry run's (an
// operation in well under a second) both land inside the range.
const Histogram::BucketBoundaries kCycleSeconds{0.1, 0.25, 0.5, 1,  2,  5,   10,
                                                15,  20,   30,  45, 60, 120, 300};
const Histogram::BucketBoundaries kMoves{1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 30};
const Histogram::BucketBoundaries kErrorMm{0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10};
const Histogram::BucketBoundaries kDetectionSeconds{0.002, 0.005, 0.01, 0.02, 0.05,
                                                    0.1,   0.2,   0.5,  1,    2};
const Histogram::BucketBoundaries kModbusSeconds{0.0002, 0.0005, 0.001, 0.002, 0.005, 0.01,
                                                 0.02,   0.05,   0.1,   0.5,   1};

std::string s(std::string_view v) {
  return std::string(v);
}

}  // namespace

struct PrometheusMetrics::Impl {
  std::shared_ptr<Registry> registry = std::make_shared<Registry>();
  Registry& r = *registry;
  Family<Counter>& operations = counter(r, "parapick_operations_total",
                                        "Operations ended, by outcome (ok or the failure's name), "
                                        "part and target");
  Family<Counter>& alignments =
      counter(r, "parapick_alignments_total", "Alignments that converged, by phase (pick, place)");
  Counter& moves = counter(r, "parapick_robot_moves_total",
                           "PTP moves commanded (alignment moves, transfers, approaches)")
                       .Add({});
  Family<Counter>& detections = counter(
      r, "parapick_detections_total",
      "Detections at a stop, by result: found, marker_not_found, ambiguous, marker_left_image");
  Family<Counter>& faults = counter(r, "parapick_robot_faults_total",
                                    "Robot commands that failed, by kind (fault, timeout, "
                                    "link_lost, not_supported, stopped)");
  Counter& reconnects =
      counter(r, "parapick_robot_reconnects_total", "Reconnections to the robot controller")
          .Add({});
  Family<Counter>& requests = counter(r, "parapick_control_requests_total",
                                      "Control socket requests, by command (parapick ctl)");
  Histogram& cycle =
      histogram(r, "parapick_cycle_time_seconds", "An operation's time, pick to place, any outcome")
          .Add({}, kCycleSeconds);
  Family<Histogram>& moves_per =
      histogram(r, "parapick_moves_per_alignment", "Robot moves of a converged alignment");
  Family<Histogram>& lateral = histogram(
      r, "parapick_final_lateral_error_mm",
      "The aligned marker's lateral error: the true one in a dry run (source=truth), the measured "
      "residual on a real cell (source=measured)");
  Family<Histogram>& depth =
      histogram(r, "parapick_final_depth_error_mm",
                "The aligned marker's depth error (source: truth or measured, as the lateral)");
  Histogram& detection_time =
      histogram(r, "parapick_detection_seconds",
                "Software time of one alignment step: detection, pose and control")
          .Add({}, kDetectionSeconds);
  Histogram& modbus = histogram(r, "parapick_modbus_request_seconds",
                                "Round trip of one Modbus request to the robot controller")
                          .Add({}, kModbusSeconds);
  Family<Gauge>& mode = gauge(r, "parapick_mode", "The daemon's mode: 1 for the current one");
  Gauge& latched =
      gauge(r, "parapick_abort_latched", "1 while the abort latch holds all motion (ctl reset)")
          .Add({});
  Gauge& link =
      gauge(r, "parapick_robot_link_up", "1 while the link to the robot controller is up").Add({});
  Gauge& frame_age = gauge(r, "parapick_camera_frame_age_seconds",
                           "Age of the camera's newest frame (the watchdog's staleness figure)")
                         .Add({});
  Gauge& job_cycle =
      gauge(r, "parapick_job_cycle", "The cycle under way (0-based), or the last one").Add({});
  Gauge& job_operation =
      gauge(r, "parapick_job_operation", "The operation under way in its cycle (0-based)").Add({});
  Family<Gauge>& coarse_mm = gauge(r, "parapick_coarse_correction_mm",
                                   "The last coarse move's translation at a station: how far the "
                                   "marker was from where the look pose expected it");
  Family<Gauge>& coarse_deg =
      gauge(r, "parapick_coarse_correction_deg", "The last coarse move's rotation at a station");
  Family<Gauge>& build = gauge(r, "parapick_build_info", "Always 1: the version and the set-up");

  std::mutex mode_mutex;  // modes, and the order of their updates
  std::map<std::string, Gauge*, std::less<>> modes;
  std::unique_ptr<prometheus::Exposer> exposer;
  mutable std::mutex exposer_mutex;

  Gauge& mode_series(std::string_view m) {
    auto it = modes.find(m);
    if (it == modes.end()) it = modes.emplace(s(m), &mode.Add({{"mode", s(m)}})).first;
    return *it->second;
  }
};

PrometheusMetrics::PrometheusMetrics(const MetricsOptions& o) : impl_(std::make_unique<Impl>()) {
  impl_->build.Add({{"version", o.version}, {"strategy", o.strategy}, {"detector", o.detector}})
      .Set(1);
  for (const auto& k : o.fault_kinds) impl_->faults.Add({{"kind", k}});
  for (const auto& r : o.detection_results) impl_->detections.Add({{"result", r}});
  for (const auto& p : o.phases) {
    impl_->alignments.Add({{"phase", p}});
    impl_->moves_per.Add({{"phase", p}}, kMoves);
  }
  for (const auto& c : o.commands) impl_->requests.Add({{"command", c}});
  std::lock_guard lock(impl_->mode_mutex);
  for (const auto& m : o.modes) impl_->mode_series(m);
}

PrometheusMetrics::~PrometheusMetrics() = default;

void PrometheusMetrics::listen(const std::string& host_port) {
  std::lock_guard lock(impl_->exposer_mutex);
  if (impl_->exposer) throw MetricsError("metrics: already listening");
  try {
    // One thread serves a scrape; a second keeps a slow scraper from blocking the next one.
    impl_->exposer = std::make_unique<prometheus::Exposer>(host_port, 2);
  } catch (const std::exception& e) {
    throw MetricsError(fmt::format("metrics: cannot listen on {}: {}", host_port, e.what()));
  }
  impl_->exposer->RegisterCollectable(impl_->registry);
}

int PrometheusMetrics::port() const {
  std::lock_guard lock(impl_->exposer_mutex);
  if (!impl_->exposer) return 0;
  const auto ports = impl_->exposer->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

std::string PrometheusMetrics::exposition() const {
  return prometheus::TextSerializer().Serialize(impl_->registry->Collect());
}

// Each call below may allocate (a label set seen for the first time): the port's calls never
// throw, so an allocation failure loses that one figure.
namespace {
template <typename F>
void quietly(F&& f) noexcept {
  try {
    f();
  } catch (...) {
  }
}
}  // namespace

void PrometheusMetrics::operation(std::string_view part, std::string_view target,
                                  std::string_view outcome, double cycle_s) noexcept {
  quietly([&] {
    impl_->operations.Add({{"outcome", s(outcome)}, {"part", s(part)}, {"target", s(target)}})
        .Increment();
    if (cycle_s >= 0) impl_->cycle.Observe(cycle_s);
  });
}

void PrometheusMetrics::alignment(std::string_view phase, int moves,
                                  std::optional<double> lateral_mm, std::optional<double> depth_mm,
                                  bool truth) noexcept {
  quietly([&] {
    impl_->alignments.Add({{"phase", s(phase)}}).Increment();
    if (moves >= 0) impl_->moves_per.Add({{"phase", s(phase)}}, kMoves).Observe(moves);
    const prometheus::Labels l{{"phase", s(phase)}, {"source", truth ? "truth" : "measured"}};
    if (lateral_mm) impl_->lateral.Add(l, kErrorMm).Observe(*lateral_mm);
    if (depth_mm) impl_->depth.Add(l, kErrorMm).Observe(*depth_mm);
  });
}

void PrometheusMetrics::detection(std::string_view result, std::optional<double> seconds) noexcept {
  quietly([&] {
    impl_->detections.Add({{"result", s(result)}}).Increment();
    if (seconds) impl_->detection_time.Observe(*seconds);
  });
}

void PrometheusMetrics::coarse_correction(std::string_view phase, std::string_view station,
                                          double mm, double deg) noexcept {
  quietly([&] {
    const prometheus::Labels l{{"phase", s(phase)}, {"station", s(station)}};
    impl_->coarse_mm.Add(l).Set(mm);
    impl_->coarse_deg.Add(l).Set(deg);
  });
}

void PrometheusMetrics::progress(int cycle, int operation) noexcept {
  impl_->job_cycle.Set(cycle);
  impl_->job_operation.Set(operation);
}

void PrometheusMetrics::robot_move() noexcept {
  impl_->moves.Increment();
}

void PrometheusMetrics::robot_fault(std::string_view kind) noexcept {
  quietly([&] { impl_->faults.Add({{"kind", s(kind)}}).Increment(); });
}

void PrometheusMetrics::robot_reconnect() noexcept {
  impl_->reconnects.Increment();
}

void PrometheusMetrics::robot_link(bool up) noexcept {
  impl_->link.Set(up ? 1 : 0);
}

void PrometheusMetrics::modbus_request(double seconds) noexcept {
  impl_->modbus.Observe(seconds);
}

void PrometheusMetrics::control_request(std::string_view command) noexcept {
  quietly([&] { impl_->requests.Add({{"command", s(command)}}).Increment(); });
}

void PrometheusMetrics::mode(std::string_view m) noexcept {
  quietly([&] {
    std::lock_guard lock(impl_->mode_mutex);
    Gauge& now = impl_->mode_series(m);
    // The new mode first: a scrape in between sees two modes at 1 for an instant, never none.
    now.Set(1);
    for (auto& [name, g] : impl_->modes)
      if (g != &now) g->Set(0);
  });
}

void PrometheusMetrics::abort_latch(bool latched) noexcept {
  impl_->latched.Set(latched ? 1 : 0);
}

void PrometheusMetrics::camera_frame_age(double seconds) noexcept {
  impl_->frame_age.Set(seconds);
}

}  // namespace parapick::metrics
