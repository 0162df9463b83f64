// The metrics: a scripted event stream through cell::MetricsEventSink and cell::MeteredRobot into
// the Prometheus registry (drivers/metrics), read back from the text exposition a scrape returns.
// No port is opened. Also: every metric the example dashboard names is one the registry exports.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/metrics/prometheus_metrics.hpp"
#include "lib/cell/metrics_sink.hpp"

namespace parapick {
namespace {

using ::testing::HasSubstr;

/// "name{labels}" -> value, from the text exposition (labels as the serializer writes them).
std::map<std::string, double> samples(const std::string& text) {
  std::map<std::string, double> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto space = line.rfind(' ');
    out[line.substr(0, space)] = std::stod(line.substr(space + 1));
  }
  return out;
}

/// The metric family names of the exposition (its # TYPE lines).
std::set<std::string> families(const std::string& text) {
  std::set<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("# TYPE ", 0) == 0) out.insert(line.substr(7, line.find(' ', 7) - 7));
  return out;
}

/// Every "parapick_..." name in `text` (std::regex is avoided: GCC 12 warns inside it at -O1 with
/// the sanitizers, and the warnings are errors).
std::vector<std::string> names_in(const std::string& text) {
  std::vector<std::string> out;
  for (auto at = text.find("parapick_"); at != std::string::npos;
       at = text.find("parapick_", at + 1)) {
    auto end = at + 9;
    while (end < text.size() &&
           (std::islower(static_cast<unsigned char>(text[end])) ||
            std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '_'))
      ++end;
    out.push_back(text.substr(at, end - at));
    at = end - 1;
  }
  return out;
}

/// The string values of the JSON keys `key` in `json` (escapes kept as written).
std::vector<std::string> string_values(const std::string& json, const std::string& key) {
  std::vector<std::string> out;
  const std::string quoted = "\"" + key + "\"";
  for (auto at = json.find(quoted); at != std::string::npos; at = json.find(quoted, at + 1)) {
    auto p = json.find_first_not_of(" \t\n", at + quoted.size());
    if (p == std::string::npos || json[p] != ':') continue;
    p = json.find_first_not_of(" \t\n", p + 1);
    if (p == std::string::npos || json[p] != '"') continue;  // an object or a number
    std::string value;
    for (++p; p < json.size() && json[p] != '"'; ++p) {
      if (json[p] == '\\' && p + 1 < json.size()) value += json[p++];
      value += json[p];
    }
    out.push_back(value);
  }
  return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

config::JobConfig job() {
  config::JobConfig j;
  config::PartEntry p;
  p.name = "bolt";
  p.goal.depth_mm = 200;
  j.parts.push_back(p);
  config::TargetEntry t;
  t.name = "tray";
  t.goal.depth_mm = 100;
  j.targets.push_back(t);
  return j;
}

vision::CameraModel camera() {
  vision::CameraModel c;
  c.ku = c.kv = 1000;
  return c;
}

cell::Event event(cell::EventKind k, std::optional<cell::OperationPhase> phase = std::nullopt) {
  cell::Event e;
  e.kind = k;
  e.cycle = 1;
  e.operation = 0;
  e.part = "bolt";
  e.target = "tray";
  e.phase = phase;
  return e;
}

/// One alignment: a look with the coarse move, `fine` fine steps, then aligned.
void align(cell::EventSink& sink, cell::OperationPhase phase, int fine, double coarse_mm,
           bool with_truth) {
  auto look = event(cell::EventKind::look, phase);
  look.state = control::AlignState::coarse;
  look.errors = vision::ImageErrors{};
  look.compute_ms = 20;
  look.move = geometry::Pose::Identity();
  look.move->translation() = Eigen::Vector3d(0, 0, coarse_mm);
  sink.emit(look);
  for (int i = 0; i < fine; ++i) {
    auto step = event(cell::EventKind::step, phase);
    step.state = control::AlignState::fine_translate;
    step.errors = vision::ImageErrors{};
    step.compute_ms = 10;
    step.move = geometry::Pose::Identity();
    sink.emit(step);
  }
  auto done = event(cell::EventKind::aligned, phase);
  done.state = control::AlignState::aligned;
  done.errors = vision::ImageErrors{3, 4, 0, 0, 0, -0.25};  // 5 px off, 0.25 mm too far
  done.compute_ms = 10;
  done.moves = 1 + fine;
  if (with_truth) done.truth = control::PoseResidual{0.125, -0.5, 0, 0};
  sink.emit(done);
}

class Metrics : public ::testing::Test {
 protected:
  Metrics() : prom_(options()), sink_(prom_, job(), camera()) {}
  static metrics::MetricsOptions options() {
    metrics::MetricsOptions o;
    o.version = "0.1.0";
    o.strategy = "fast";
    o.detector = "subpixel";
    o.modes = {"idle", "ready", "running"};
    return o;
  }
  std::map<std::string, double> now() const { return samples(prom_.exposition()); }

  metrics::PrometheusMetrics prom_;
  cell::MetricsEventSink sink_;
};

TEST_F(Metrics, OperationsAlignmentsAndDetectionsAreCountedFromTheEvents) {
  // Operation 1: pick in 1 + 2 moves, place in 1 + 0, ok, 12.5 s.
  sink_.emit(event(cell::EventKind::operation_start));
  align(sink_, cell::OperationPhase::pick, 2, 30, true);
  align(sink_, cell::OperationPhase::place, 0, 40, true);
  auto end = event(cell::EventKind::operation_end);
  end.outcome = "ok";
  end.duration_s = 12.5;
  sink_.emit(end);
  // Operation 2: not found at the look pose once (a retry announced), then for good.
  auto start = event(cell::EventKind::operation_start);
  start.operation = 1;
  sink_.emit(start);
  auto retry = event(cell::EventKind::step, cell::OperationPhase::pick);
  retry.outcome = "marker_not_found";
  sink_.emit(retry);
  end.outcome = "marker_not_found";
  end.duration_s = 3;
  sink_.emit(end);

  const auto s = now();
  EXPECT_EQ(s.at(R"(parapick_operations_total{outcome="ok",part="bolt",target="tray"})"), 1);
  EXPECT_EQ(
      s.at(R"(parapick_operations_total{outcome="marker_not_found",part="bolt",target="tray"})"),
      1);
  EXPECT_EQ(s.at(R"(parapick_alignments_total{phase="pick"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_alignments_total{phase="place"})"), 1);
  // 3 stops seen at the pick (look, 2 steps, aligned: 4 detections), 2 at the place.
  EXPECT_EQ(s.at(R"(parapick_detections_total{result="found"})"), 6);
  EXPECT_EQ(s.at(R"(parapick_detections_total{result="marker_not_found"})"), 2);
  EXPECT_EQ(s.at(R"(parapick_moves_per_alignment_count{phase="pick"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_moves_per_alignment_sum{phase="pick"})"), 3);
  EXPECT_EQ(s.at(R"(parapick_moves_per_alignment_bucket{phase="pick",le="2"})"), 0);
  EXPECT_EQ(s.at(R"(parapick_moves_per_alignment_bucket{phase="pick",le="3"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_moves_per_alignment_sum{phase="place"})"), 1);
  EXPECT_EQ(s.at("parapick_cycle_time_seconds_count"), 2);
  EXPECT_EQ(s.at("parapick_cycle_time_seconds_sum"), 15.5);
  EXPECT_EQ(s.at("parapick_detection_seconds_count"), 6);
  EXPECT_NEAR(s.at("parapick_detection_seconds_sum"), 0.02 * 2 + 0.01 * 4, 1e-12);
  EXPECT_EQ(s.at(R"(parapick_coarse_correction_mm{phase="pick",station="bolt"})"), 30);
  EXPECT_EQ(s.at(R"(parapick_coarse_correction_mm{phase="place",station="tray"})"), 40);
  EXPECT_EQ(s.at(R"(parapick_coarse_correction_deg{phase="pick",station="bolt"})"), 0);
  // The truth, as the simulation gave it; the depth error's size.
  EXPECT_EQ(s.at(R"(parapick_final_lateral_error_mm_sum{phase="pick",source="truth"})"), 0.125);
  EXPECT_EQ(s.at(R"(parapick_final_depth_error_mm_sum{phase="pick",source="truth"})"), 0.5);
  EXPECT_EQ(s.at("parapick_job_cycle"), 1);
  EXPECT_EQ(s.at("parapick_job_operation"), 1);
}

TEST_F(Metrics, WithoutTheTruthTheFinalErrorIsTheMeasuredResidualAtTheGoalDepth) {
  align(sink_, cell::OperationPhase::pick, 0, 10, false);
  align(sink_, cell::OperationPhase::place, 0, 10, false);
  const auto s = now();
  // 5 px at 200 mm through a 1000 px focal length: 1 mm; at the target's 100 mm: 0.5 mm.
  EXPECT_DOUBLE_EQ(s.at(R"(parapick_final_lateral_error_mm_sum{phase="pick",source="measured"})"),
                   1.0);
  EXPECT_DOUBLE_EQ(s.at(R"(parapick_final_lateral_error_mm_sum{phase="place",source="measured"})"),
                   0.5);
  EXPECT_EQ(s.at(R"(parapick_final_depth_error_mm_sum{phase="pick",source="measured"})"), 0.25);
  EXPECT_EQ(s.count(R"(parapick_final_lateral_error_mm_sum{phase="pick",source="truth"})"), 0u);
}

/// Moves twice, then refuses with a fault.
class ScriptedRobot final : public ports::Robot {
 public:
  geometry::Pose base_T_tool() override { return geometry::Pose::Identity(); }
  void move_ptp(const geometry::Pose&, std::chrono::milliseconds) override {
    if (++moves > 2) throw ports::RobotError(ports::RobotError::Kind::fault, "alarm 12");
  }
  void set_gripper(bool, std::chrono::milliseconds) override {
    throw ports::RobotError(ports::RobotError::Kind::timeout, "gripper");
  }
  void stop() noexcept override {}
  void release() noexcept override {}
  ports::RobotStatus status() override { return {}; }
  int moves = 0;
};

TEST_F(Metrics, TheRobotDecoratorCountsMovesAndFaultsAndPassesTheErrorOn) {
  ScriptedRobot arm;
  cell::MeteredRobot metered(arm, prom_);
  const std::chrono::milliseconds t(100);
  metered.move_ptp(geometry::Pose::Identity(), t);
  metered.move_ptp(geometry::Pose::Identity(), t);
  EXPECT_THROW(metered.move_ptp(geometry::Pose::Identity(), t), ports::RobotError);
  EXPECT_THROW(metered.set_gripper(true, t), ports::RobotError);
  prom_.robot_reconnect();
  prom_.robot_link(true);
  const auto s = now();
  EXPECT_EQ(s.at("parapick_robot_moves_total"), 3);  // commanded, the refused one included
  EXPECT_EQ(s.at(R"(parapick_robot_faults_total{kind="fault"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_robot_faults_total{kind="timeout"})"), 1);
  EXPECT_EQ(s.at("parapick_robot_reconnects_total"), 1);
  EXPECT_EQ(s.at("parapick_robot_link_up"), 1);
  EXPECT_EQ(arm.moves, 3);
}

TEST_F(Metrics, OneSeriesPerModeWithOneForTheCurrentAndTheBuildInfo) {
  auto s = now();
  for (const char* m : {"idle", "ready", "running"})
    EXPECT_EQ(s.at(std::string(R"(parapick_mode{mode=")") + m + "\"}"), 0) << m;
  prom_.mode("ready");
  prom_.mode("running");
  prom_.mode("stopping");  // not announced: added when first seen
  s = now();
  EXPECT_EQ(s.at(R"(parapick_mode{mode="stopping"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_mode{mode="running"})"), 0);
  EXPECT_EQ(s.at(R"(parapick_mode{mode="ready"})"), 0);
  EXPECT_EQ(s.at(R"(parapick_build_info{detector="subpixel",strategy="fast",version="0.1.0"})"), 1);
  prom_.abort_latch(true);
  prom_.camera_frame_age(0.25);
  prom_.modbus_request(0.0015);
  prom_.control_request("status");
  prom_.control_request("status");
  s = now();
  EXPECT_EQ(s.at("parapick_abort_latched"), 1);
  EXPECT_EQ(s.at("parapick_camera_frame_age_seconds"), 0.25);
  EXPECT_EQ(s.at(R"(parapick_modbus_request_seconds_bucket{le="0.002"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_modbus_request_seconds_bucket{le="0.001"})"), 0);
  EXPECT_EQ(s.at(R"(parapick_control_requests_total{command="status"})"), 2);
}

TEST(PrometheusMetrics, AnnouncedLabelValuesHaveTheirSeriesAtZeroFromTheStart) {
  metrics::MetricsOptions o;
  o.fault_kinds = {"fault", "link_lost"};
  o.detection_results = {"found", "marker_not_found"};
  o.phases = {"pick", "place"};
  o.commands = {"status", "abort"};
  metrics::PrometheusMetrics prom(o);
  auto s = samples(prom.exposition());
  for (const char* series : {R"(parapick_robot_faults_total{kind="link_lost"})",
                             R"(parapick_detections_total{result="marker_not_found"})",
                             R"(parapick_alignments_total{phase="place"})",
                             R"(parapick_moves_per_alignment_count{phase="pick"})",
                             R"(parapick_moves_per_alignment_bucket{phase="pick",le="+Inf"})",
                             R"(parapick_control_requests_total{command="abort"})"})
    EXPECT_EQ(s.count(series) ? s.at(series) : -1.0, 0.0) << series;
  // Reported later, into the same series; one not announced is added.
  prom.robot_fault("link_lost");
  prom.robot_fault("timeout");
  prom.control_request("abort");
  s = samples(prom.exposition());
  EXPECT_EQ(s.at(R"(parapick_robot_faults_total{kind="link_lost"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_robot_faults_total{kind="timeout"})"), 1);
  EXPECT_EQ(s.at(R"(parapick_robot_faults_total{kind="fault"})"), 0);
  EXPECT_EQ(s.at(R"(parapick_control_requests_total{command="abort"})"), 1);
}

/// Every call of the port once: a family is exported once it has a series (a labelled one has none
/// until its first label set is seen).
void every_call(metrics::PrometheusMetrics& prom) {
  cell::MetricsEventSink sink(prom, job(), camera());
  align(sink, cell::OperationPhase::pick, 1, 5, true);
  align(sink, cell::OperationPhase::pick, 1, 5, false);
  auto end = event(cell::EventKind::operation_end);
  end.outcome = "ok";
  end.duration_s = 1;
  sink.emit(end);
  sink.emit(event(cell::EventKind::operation_start));
  prom.robot_move();
  prom.robot_fault("fault");
  prom.robot_reconnect();
  prom.robot_link(true);
  prom.modbus_request(0.001);
  prom.control_request("status");
  prom.mode("running");
  prom.abort_latch(false);
  prom.camera_frame_age(0.1);
}

TEST_F(Metrics, EveryNameStartsWithParapickAndCarriesItsUnit) {
  every_call(prom_);
  const std::string text = prom_.exposition();
  EXPECT_THAT(text, HasSubstr("# TYPE parapick_operations_total counter"));
  EXPECT_THAT(text, HasSubstr("# TYPE parapick_cycle_time_seconds histogram"));
  EXPECT_THAT(text, HasSubstr("# TYPE parapick_mode gauge"));
  // A unit where there is one; counts and states are named for what they count.
  const auto names = families(text);
  for (const auto& f : names) {
    bool named = f == "parapick_mode";
    for (const char* tail : {"_total", "_seconds", "_mm", "_deg", "_info", "_up", "_latched",
                             "_cycle", "_operation", "_per_alignment"})
      named = named || ends_with(f, tail);
    EXPECT_TRUE(f.rfind("parapick_", 0) == 0 && named) << f;
  }
  EXPECT_EQ(names.size(), 22u);  // 7 counters, 6 histograms, 9 gauges
}

TEST(Dashboard, EveryMetricItNamesIsExported) {
  // The registry with every series present: what a daemon that has run a job exports.
  metrics::PrometheusMetrics prom({});
  every_call(prom);
  std::set<std::string> exported;
  for (const auto& [series, value] : samples(prom.exposition()))
    exported.insert(series.substr(0, series.find('{')));
  for (const auto& f : families(prom.exposition())) exported.insert(f);

  const std::string path = std::string(PARAPICK_SOURCE_DIR) + "/config/grafana/parapick.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  // Each query of the dashboard (a panel's "expr", a variable's "query" and "definition"), and in
  // it each parapick_ name.
  const std::string dashboard = text.str();
  int expressions = 0, names = 0;
  for (const char* key : {"expr", "query", "definition"})
    for (const auto& q : string_values(dashboard, key)) {
      ++expressions;
      for (const auto& n : names_in(q)) {
        ++names;
        EXPECT_TRUE(exported.count(n)) << n << " in " << q;
      }
    }
  EXPECT_GE(expressions, 5);  // success rate, cycle time, moves, drift, faults at least
  EXPECT_GE(names, 10);
  // A name outside the expressions would not be checked: there must be none.
  const int anywhere = static_cast<int>(names_in(dashboard).size());
  EXPECT_EQ(anywhere, names) << "a parapick_ name outside a query";
}

}  // namespace
}  // namespace parapick
