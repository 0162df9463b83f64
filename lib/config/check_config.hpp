// The cell file's `check:` section: the reference marker `parapick check` views, from where, and
// what it saw when the cell was last calibrated (lib/cell/calibration_check.hpp runs the check).
//   check:
//     marker: {name: reference, size_mm: {width: 40, height: 40}, appearance: dark_on_light,
//     symmetry_deg: 90} view_pose: {xyz_mm: [...], abc_deg: [...]}     # tool pose to view it from
//     expected_cam_T_marker: {R: [[...], [...], [...]], t_mm: [...]}   # written by --store
//     tolerance: {mm: 0.3, deg: 0.2}
// Pure data; read by lib/config (cell_file.cpp).
#pragma once

#include <optional>

#include "lib/config/job_file.hpp"
#include "lib/geometry/pose.hpp"

namespace parapick::config {

struct CheckConfig {
  MarkerEntry marker;
  geometry::Pose view_pose = geometry::Pose::Identity();  ///< base_T_tool to look from
  std::optional<geometry::Pose> expected_cam_T_marker;    ///< none until --store
  double tolerance_mm = 0.3, tolerance_deg = 0.2;
};

}  // namespace parapick::config
