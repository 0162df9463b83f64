// Writing calibration results into a cell file's text without losing anything else: comments,
// order and every other key stay as they were; only the calibrated keys' lines are replaced (or
// added). The result is parsed again and must give back exactly the values written, otherwise
// nothing is returned. Pure functions on text; the caller writes the file atomically.
#pragma once

#include <string>

#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::config {

/// `text` with camera.image_size_px, camera.intrinsics and camera.distortion set to `camera`, and
/// camera.response too when `with_response` (a calibration that estimated it). `name` names the
/// file in errors. Throws ConfigError when the text is not a valid cell file before or after.
std::string with_camera_calibration(const std::string& name, const std::string& text,
                                    const vision::CameraModel& camera, bool with_response = false);

/// The cell file's form of a response: linear, srgb or {gamma: G}.
std::string response_yaml(const vision::Response& r);

/// `text` with hand_eye.tool_T_cam set (the hand_eye section is added when missing).
std::string with_hand_eye(const std::string& name, const std::string& text,
                          const geometry::Pose& tool_T_cam);

/// `text` with check.expected_cam_T_marker set (parapick check --store); the check section must
/// exist.
std::string with_check_observation(const std::string& name, const std::string& text,
                                   const geometry::Pose& cam_T_marker);

/// `text` with strategy.name set (as `parapick run --strategy` overrides it).
std::string with_strategy(const std::string& name, const std::string& text,
                          const std::string& strategy);

}  // namespace parapick::config
