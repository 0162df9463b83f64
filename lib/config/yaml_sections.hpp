// Readers for the sections that several files share (camera, pose, colour, marker). Private to
// lib/config.
#pragma once

#include <chrono>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "lib/sim/scene.hpp"

#include "lib/config/hiwin_config.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/yaml_access.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::config::detail {

/// `camera.response`: linear, srgb or {gamma: G}, 1.0 <= G <= 3.0.
vision::Response read_response(const Node& n);
/// A `camera` section; `response` when the section gives none (the simulated cell's true camera
/// takes the configured camera's).
vision::CameraModel read_camera(const Node& n,
                                const vision::Response& response = vision::Response::srgb());
/// {xyz_mm: [x, y, z], abc_deg: [A, B, C]} (HIWIN convention, R = Rz(C) Ry(B) Rx(A)).
geometry::Pose read_pose(const Node& n);
cv::Vec3d read_colour_bgr(const Node& n);
MarkerEntry read_marker(const Node& n);
sim::ImageEffects read_effects(const Node& n);
sim::Table read_table(const Node& n);
/// A duration given in seconds, within [lo_s, hi_s].
std::chrono::milliseconds read_seconds(const Node& n, double lo_s, double hi_s);
Eigen::Vector3d read_vec3(const Node& n);
/// {R: 3x3 rows, t_mm: [x, y, z]}; R must be a rotation to 1e-3 (printed matrices are rounded) and
/// is then projected exactly onto SO(3).
geometry::Pose read_matrix_pose(const Node& n);
/// The cell file's `hiwin:` section over the defaults already in `c`.
void read_hiwin(const Node& h, HiwinConfig& c);
/// The cell file's `cell_name` (`n`, absent: the host name): 1 to 64 of the characters
/// [A-Za-z0-9._-], so that it reads the same in the event log, a Prometheus label and a report.
/// A host name is made to fit: other characters become '_', and "cell" stands for none.
std::string read_cell_name(const std::optional<Node>& n);

}  // namespace parapick::config::detail
