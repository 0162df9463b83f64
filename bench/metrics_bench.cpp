// The metrics' cost (issue 17's targets): the figures of one operation (its events through
// cell::MetricsEventSink, its robot moves through cell::MeteredRobot, its Modbus requests) under
// 20 us, and a scrape (the registry serialized to Prometheus' text format, what GET /metrics does
// besides HTTP) under 5 ms with 50 parts and 50 targets. No port is opened.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "drivers/metrics/prometheus_metrics.hpp"
#include "lib/cell/metrics_sink.hpp"

namespace parapick {
namespace {

constexpr int kStations = 50;

metrics::MetricsOptions options() {
  metrics::MetricsOptions o;
  o.version = "0.1.0";
  o.strategy = "fast";
  o.detector = "subpixel";
  o.modes = {"starting", "idle", "ready", "running", "paused", "stopping", "awaiting_operator"};
  return o;
}

config::JobConfig job() {
  config::JobConfig j;
  for (int i = 0; i < kStations; ++i) {
    config::PartEntry p;
    p.name = "part_" + std::to_string(i);
    j.parts.push_back(p);
    config::TargetEntry t;
    t.name = "target_" + std::to_string(i);
    j.targets.push_back(t);
  }
  return j;
}

class NullRobot final : public ports::Robot {
 public:
  geometry::Pose base_T_tool() override { return geometry::Pose::Identity(); }
  void move_ptp(const geometry::Pose&, std::chrono::milliseconds) override {}
  void set_gripper(bool, std::chrono::milliseconds) override {}
  void stop() noexcept override {}
  void release() noexcept override {}
  ports::RobotStatus status() override { return {}; }
};

/// The events of one operation as the sequencer emits them: pick in 1 + 3 moves, place in 1 + 2,
/// the gripper and the look after release.
std::vector<cell::Event> operation_events(const std::string& part, const std::string& target) {
  std::vector<cell::Event> out;
  auto ev = [&](cell::EventKind k, std::optional<cell::OperationPhase> ph) {
    cell::Event e;
    e.kind = k;
    e.part = part;
    e.target = target;
    e.phase = ph;
    e.cycle = 3;
    e.operation = 7;
    return e;
  };
  out.push_back(ev(cell::EventKind::operation_start, std::nullopt));
  for (auto [phase, fine] :
       {std::pair{cell::OperationPhase::pick, 3}, std::pair{cell::OperationPhase::place, 2}}) {
    for (int i = 0; i <= fine; ++i) {
      auto e = ev(i == 0 ? cell::EventKind::look : cell::EventKind::step, phase);
      e.state = i == 0 ? control::AlignState::coarse : control::AlignState::fine_translate;
      e.errors = vision::ImageErrors{1, 2, 0, 0, 0, 0.1};
      e.move = geometry::Pose::Identity();
      e.move->translation() = Eigen::Vector3d(3, 4, 12);
      e.compute_ms = 4;
      e.moves = i;
      out.push_back(e);
    }
    auto a = ev(cell::EventKind::aligned, phase);
    a.errors = vision::ImageErrors{0.3, 0.2, 0, 0, 0, 0.05};
    a.truth = control::PoseResidual{0.1, 0.05, 0, 0};
    a.moves = fine + 1;
    out.push_back(a);
    out.push_back(ev(cell::EventKind::gripping, phase));
    out.push_back(
        ev(phase == cell::OperationPhase::pick ? cell::EventKind::pick : cell::EventKind::place,
           phase));
  }
  out.push_back(ev(cell::EventKind::placed, cell::OperationPhase::place));
  auto end = ev(cell::EventKind::operation_end, std::nullopt);
  end.outcome = "ok";
  end.duration_s = 14.2;
  out.push_back(end);
  return out;
}

// Per operation: its 17 events, its 15 PTP moves (9 alignment moves, the look poses, the approaches
// and grips), 100 Modbus requests (a real arm's polls while it moves), across 50 part/target pairs.
void BM_MetricsPerOperation(benchmark::State& state) {
  metrics::PrometheusMetrics prom(options());
  const config::JobConfig j = job();
  cell::MetricsEventSink sink(prom, j, vision::CameraModel{});
  NullRobot arm;
  cell::MeteredRobot robot(arm, prom);
  std::vector<std::vector<cell::Event>> ops;
  for (int i = 0; i < kStations; ++i)
    ops.push_back(operation_events(j.parts[i].name, j.targets[i].name));
  std::size_t k = 0;
  for (auto _ : state) {
    for (const auto& e : ops[k++ % ops.size()]) sink.emit(e);
    for (int m = 0; m < 15; ++m) robot.move_ptp(geometry::Pose::Identity(), {});
    for (int r = 0; r < 100; ++r) prom.modbus_request(0.0012);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MetricsPerOperation)->Unit(benchmark::kMicrosecond);

// A scrape's serialization with every series a cell of 50 parts and 50 targets can have: each part
// placed on each target (arg 1: 2500 operation series, the worst case) or on its own one (arg 0:
// 50), with one failure outcome as well, every station's coarse correction, every histogram.
void BM_Scrape(benchmark::State& state) {
  metrics::PrometheusMetrics prom(options());
  const config::JobConfig j = job();
  cell::MetricsEventSink sink(prom, j, vision::CameraModel{});
  const bool cross = state.range(0) != 0;
  for (int p = 0; p < kStations; ++p)
    for (int t = 0; t < kStations; ++t) {
      if (!cross && t != p) continue;
      for (const auto& e : operation_events(j.parts[p].name, j.targets[t].name)) sink.emit(e);
      prom.operation(j.parts[p].name, j.targets[t].name, "marker_not_found", 3.0);
    }
  prom.mode("running");
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string text = prom.exposition();
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Scrape)->Arg(0)->Arg(1)->ArgName("every_pair")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace parapick

BENCHMARK_MAIN();
