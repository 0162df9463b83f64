#include "app/commands/metrics_setup.hpp"

#include "lib/common/log.hpp"
#include "lib/control/alignment.hpp"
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
  auto m = std::make_unique<metrics::PrometheusMetrics>(o);
  m->listen(cell.metrics.listen);
  metrics_log->info("serving http://{}/metrics", cell.metrics.listen);
  return m;
}

}  // namespace parapick::app
