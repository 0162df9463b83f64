#include "app/commands/metrics_setup.hpp"

#include "lib/cell/event_vocabulary.hpp"
#include "lib/cell/metrics_sink.hpp"
#include "lib/common/log.hpp"
#include "lib/control/alignment.hpp"
#include "lib/service/control_request.hpp"
#include "lib/vision/detector.hpp"

namespace {
const parapick::log::Part metrics_log("metrics");  // lib/common/log.hpp
}  // namespace

namespace parapick::app {

std::unique_ptr<metrics::PrometheusMetrics> start_metrics(const config::CellConfig& cell,
                                                          std::vector<std::string> modes) {
  if (cell.metrics.listen.empty()) return nullptr;
  metrics::MetricsOptions o;
  o.version = PARAPICK_VERSION;
  o.strategy = std::string(control::to_string(cell.alignment.strategy));
  o.detector = std::string(vision::to_string(cell.detector.method));
  o.modes = std::move(modes);
  for (const auto& [kind, name] : cell::kRobotErrorKinds.entries) o.fault_kinds.emplace_back(name);
  o.detection_results = {"found"};
  for (const auto out : cell::kDetectionFailures)
    o.detection_results.emplace_back(config::to_string(out));
  for (const auto& [phase, name] : cell::kOperationPhases.entries) o.phases.emplace_back(name);
  for (const auto& [cmd, name] : service::kControlCommands.entries) o.commands.emplace_back(name);
  auto m = std::make_unique<metrics::PrometheusMetrics>(o);
  m->listen(cell.metrics.listen);
  metrics_log->info("serving http://{}/metrics", cell.metrics.listen);
  return m;
}

}  // namespace parapick::app
