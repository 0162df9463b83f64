// Test and benchmark scenes: one marker seen at a chosen distance, tilt and yaw, rendered through
// a true camera. Shared by tests/ and bench/ so that both measure the same thing.
#pragma once

#include <string>

#include "lib/geometry/pose.hpp"
#include "lib/sim/renderer.hpp"
#include "lib/sim/scene.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::testing {

/// The paper's Table 1 camera, 720 x 1280, with a mild lens distortion.
vision::CameraModel paper_camera(bool with_distortion = true);

/// The demo markers, as in config/jobs/demo.yaml.
vision::MarkerSpec square_spec(double side_mm = 60.0);
vision::MarkerSpec rectangle_spec();
vision::MarkerSpec skewed_spec();
vision::MarkerSpec keyed_spec();

struct ViewParams {
  double distance_mm = 250.0;  ///< camera centre to marker centre
  double tilt_deg = 0.0;       ///< angle between the optical axis and the marker's normal
  double tilt_axis_deg = 0.0;  ///< direction in the marker plane about which the view tilts
  double yaw_deg = 0.0;        ///< marker's turn in the image (theta); 0 = upright
  double offset_u_px = 0.0;    ///< where the marker centre appears, relative to (u0, v0)
  double offset_v_px = 0.0;
};

/// world_T_cam for a marker at the world origin (world = marker frame).
geometry::Pose view_pose(const ViewParams& v, const vision::CameraModel& camera);

/// A scene with the table in the marker's plane and the one marker on it.
sim::Scene single_marker_scene(const vision::MarkerSpec& spec,
                               const cv::Vec3d& colour_bgr = {40, 40, 200});

sim::ImageEffects effects(double noise_sigma, double blur_sigma_px, std::uint64_t seed = 1);

}  // namespace parapick::testing
