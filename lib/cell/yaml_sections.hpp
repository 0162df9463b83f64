// Readers for the sections that several files share (camera, pose, colour, marker). Private to
// lib/cell.
#pragma once

#include <opencv2/core.hpp>

#include "lib/cell/job_file.hpp"
#include "lib/cell/yaml_access.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::cell::detail {

vision::CameraModel read_camera(const Node& n);
/// {xyz_mm: [x, y, z], abc_deg: [A, B, C]} (HIWIN convention, R = Rz(C) Ry(B) Rx(A)).
geometry::Pose read_pose(const Node& n);
cv::Vec3d read_colour_bgr(const Node& n);
MarkerEntry read_marker(const Node& n);

}  // namespace parapick::cell::detail
