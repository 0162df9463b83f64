// `parapick check`: is the calibration still good? The camera views a reference marker fixed in
// the cell from a stored tool pose; the marker's pose in the camera is compared with the one
// stored when the cell was last calibrated. A camera knocked on its mount, a slipped hand-eye or a
// refocused lens shows up as a difference in position or angle.
//
// The cell file's `check:` section:
//   check:
//     marker: {name: reference, size_mm: {width: 40, height: 40}, appearance: dark_on_light, symmetry_deg: 90}
//     view_pose: {xyz_mm: [...], abc_deg: [...]}     # tool pose to view it from
//     expected_cam_T_marker: {R: [[...], [...], [...]], t_mm: [...]}   # written by --store
//     tolerance: {mm: 0.3, deg: 0.2}
// In dry runs the simulated cell puts the marker at sim.reference_marker_at.
#pragma once

#include <optional>
#include <string>

#include "lib/cell/job_file.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/robot.hpp"

namespace parapick::cell {

struct CellConfig;

struct CheckConfig {
  MarkerEntry marker;
  geometry::Pose view_pose = geometry::Pose::Identity();  ///< base_T_tool to look from
  std::optional<geometry::Pose> expected_cam_T_marker;    ///< none until --store
  double tolerance_mm = 0.3, tolerance_deg = 0.2;
};

struct CheckResult {
  geometry::Pose observed_cam_T_marker = geometry::Pose::Identity();
  std::optional<double> off_mm, off_deg;  ///< against the stored observation
  bool within = false;
  std::string detail;                     ///< a sentence for the operator
};

/// Moves to the view pose, takes a frame after the settle time, finds the marker and compares.
/// Throws ports::RobotError or ports::CameraError; a marker not found is a result with detail.
CheckResult run_check(const CellConfig& cell, const CheckConfig& check, ports::Robot& robot, ports::Camera& camera);

}  // namespace parapick::cell
