// The `logging:` section of the cell file: where the event log goes, how its files are cut and
// capped, and how many failure snapshots are kept. Pure data; read by lib/config (cell_file.cpp),
// used by the event log (lib/cell/event_log.hpp) and the snapshots (drivers/record/snapshot.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace parapick::config {

struct SnapshotPolicy {
  int max_files = 200;  ///< failure snapshots kept (the oldest go first)
  std::uint64_t max_total_bytes = 200ull << 20;
  int last_events = 50;  ///< events saved with each snapshot
};

struct LogPolicy {
  std::string dir;         ///< empty: no event log unless a command names one
  bool per_shift = false;  ///< one file per shift instead of per day
  std::vector<int> shift_starts_min{360, 840, 1320};  ///< local time of day, minutes, ascending
  std::uint64_t max_total_bytes = 1000ull << 20;      ///< all events-*.jsonl files together
  SnapshotPolicy snapshots;
};

}  // namespace parapick::config
