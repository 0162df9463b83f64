// The Truth port: what only a simulation knows, the real poses of the objects named as the job's
// parts and targets. Given to the sequencer by a dry run (drivers/fake/sim_truth.hpp) so that its
// reports carry the real errors; the sequencer never uses it to decide anything.
#pragma once

#include <optional>
#include <string>

#include "lib/geometry/pose.hpp"

namespace parapick::ports {

class Truth {
 public:
  virtual ~Truth() = default;
  /// The marker's pose in the true frame of the camera as it is now.
  virtual std::optional<geometry::Pose> cam_T_marker(const std::string& object) = 0;
  virtual std::optional<geometry::Pose> base_T_marker(const std::string& object) = 0;
};

}  // namespace parapick::ports
