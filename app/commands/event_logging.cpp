#include "app/commands/event_logging.hpp"

#include <filesystem>

namespace parapick::app {

EventLogging open_event_logging(const config::LogPolicy& policy, const std::string& dir) {
  EventLogging out;
  config::LogPolicy p = policy;
  if (!dir.empty()) p.dir = dir;
  if (p.dir.empty()) return out;
  out.log = std::make_unique<cell::RotatingEventLog>(p);
  out.last_frame = std::make_shared<record::LastFrame>();
  out.snapshots = std::make_unique<record::SnapshotSink>(
      (std::filesystem::path(p.dir) / "snapshots").string(), p.snapshots, out.last_frame);
  return out;
}

}  // namespace parapick::app
