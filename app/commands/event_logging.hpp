// What run and serve write for the shift review: the rotating event log and the failure
// snapshots (lib/cell/event_log.hpp, drivers/record/snapshot.hpp), set up one way for both.
#pragma once

#include <memory>
#include <string>

#include "drivers/record/snapshot.hpp"
#include "lib/cell/event_log.hpp"

namespace parapick::app {

struct EventLogging {
  std::unique_ptr<cell::RotatingEventLog> log;
  std::shared_ptr<record::LastFrame> last_frame;  ///< give it to wire_cell
  std::unique_ptr<record::SnapshotSink> snapshots;
};

/// The policy's directory, or `dir` when given; nothing (all null) when both are empty. Throws
/// std::runtime_error naming the directory when it cannot be created or written.
EventLogging open_event_logging(const config::LogPolicy& policy, const std::string& dir);

}  // namespace parapick::app
