// The job file: what the cell works on. For now its markers (geometry, appearance, symmetry, key and
// alignment goal); parts, place targets and the sequence arrive with the alignment loop.
#pragma once

#include <string>
#include <vector>

#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::cell {

struct MarkerEntry {
  vision::MarkerSpec spec;
  vision::AlignmentGoal goal;  ///< default goal for this marker (theta_g, h_g)
};

struct JobConfig {
  std::string source;
  std::vector<MarkerEntry> markers;

  /// nullptr when there is no marker of that name.
  const MarkerEntry* find_marker(const std::string& name) const;
  std::string marker_names() const;  ///< "a, b, c", for messages
};

/// Reads and validates a job file. Throws ConfigError naming file, line, column and key.
JobConfig load_job_file(const std::string& path);

}  // namespace parapick::cell
