#include "lib/cell/calibration_check.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include "lib/config/cell_file.hpp"
#include "lib/config/cell_file_edit.hpp"
#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"

namespace parapick::cell {

CheckResult run_check(const config::CellConfig& cell, const config::CheckConfig& check,
                      ports::Robot& robot, ports::Camera& camera) {
  CheckResult r;
  robot.move_ptp(check.view_pose, cell.robot.move_timeout);
  const auto after = std::chrono::steady_clock::now() + cell.robot.settle;
  const vision::Detector detector(cell.camera, cell.detector);
  vision::DetectionResult found;
  for (int attempt = 0; attempt < cell.detection_attempts && !found.found(); ++attempt)
    found = detector.detect(camera.frame_after(after, cell.limits.frame_timeout).bgr,
                            check.marker.spec);
  if (!found.found()) {
    r.detail = fmt::format(
        "the reference marker '{}' was not found from the view pose: {} ({}). Is it still there, "
        "unobstructed and lit?",
        check.marker.spec.name, vision::to_string(found.failure), found.detail);
    return r;
  }
  r.observed_cam_T_marker =
      vision::estimate_pose(found.markers.front().corners_undistorted_px, check.marker.spec,
                            cell.camera, vision::PoseMethod::ippe);
  if (!check.expected_cam_T_marker) {
    r.detail = "no stored observation yet: run parapick check --store once the cell is calibrated";
    return r;
  }
  const geometry::Pose& e = *check.expected_cam_T_marker;
  // The marker's pose may equal itself turned by its symmetry: compare with the nearest turn.
  const double sym = check.marker.spec.symmetry_rad();
  double best_deg = 1e9;
  for (int k = 0; k * sym < 2 * M_PI - 1e-9; ++k) {
    const Eigen::Matrix3d turned =
        e.rotation() * Eigen::AngleAxisd(k * sym, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    best_deg = std::min(best_deg, geometry::rad_to_deg(geometry::rotation_angle_between(
                                      turned, r.observed_cam_T_marker.rotation())));
  }
  r.off_mm = (r.observed_cam_T_marker.translation() - e.translation()).norm();
  r.off_deg = best_deg;
  r.within = *r.off_mm <= check.tolerance_mm && *r.off_deg <= check.tolerance_deg;
  r.detail = r.within ? fmt::format(
                            "calibration holds: the reference marker is {:.3f} mm and {:.3f} "
                            "degrees from where it was "
                            "stored (tolerance {} mm, {} degrees)",
                            *r.off_mm, *r.off_deg, check.tolerance_mm, check.tolerance_deg)
                      : fmt::format(
                            "calibration has drifted: the reference marker is {:.3f} mm and {:.3f} "
                            "degrees from where "
                            "it was stored (tolerance {} mm, {} degrees). Check the camera mount "
                            "and focus, then "
                            "recalibrate (README: calibrating a cell) and store a new observation",
                            *r.off_mm, *r.off_deg, check.tolerance_mm, check.tolerance_deg);
  return r;
}

}  // namespace parapick::cell
