// The cell file's `metrics:` section, set up one way for `run` and `serve`: the Prometheus
// registry with the build's labels, listening where the section says (drivers/metrics).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/metrics/prometheus_metrics.hpp"
#include "lib/config/cell_file.hpp"

namespace parapick::app {

/// nullptr when the cell file has no `metrics:` section. `modes`: the daemon's, each with its
/// series from the start. Throws metrics::MetricsError when it cannot listen.
std::unique_ptr<metrics::PrometheusMetrics> start_metrics(const config::CellConfig& cell,
                                                          std::vector<std::string> modes = {});

}  // namespace parapick::app
