// `parapick check`: is the calibration still good? The camera views a reference marker fixed in
// the cell from a stored tool pose; the marker's pose in the camera is compared with the one
// stored when the cell was last calibrated. A camera knocked on its mount, a slipped hand-eye or a
// refocused lens shows up as a difference in position or angle.
//
// What to look at and from where (the cell file's `check:` section): lib/config/check_config.hpp.
// In dry runs the simulated cell puts the marker at sim.reference_marker_at.
#pragma once

#include <optional>
#include <string>

#include "lib/config/check_config.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/robot.hpp"

namespace parapick::config {
struct CellConfig;
}  // namespace parapick::config

namespace parapick::cell {

struct CheckResult {
  geometry::Pose observed_cam_T_marker = geometry::Pose::Identity();
  std::optional<double> off_mm, off_deg;  ///< against the stored observation
  bool within = false;
  std::string detail;  ///< a sentence for the operator
};

/// Moves to the view pose, takes a frame after the settle time, finds the marker and compares.
/// Throws ports::RobotError or ports::CameraError; a marker not found is a result with detail.
CheckResult run_check(const config::CellConfig& cell, const config::CheckConfig& check,
                      ports::Robot& robot, ports::Camera& camera);

}  // namespace parapick::cell
