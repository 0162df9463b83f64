// The scene file: a simulated view for `parapick render` — the true camera, its pose, the table,
// the markers (by name from a job file) and distractors, and the image effects.
#pragma once

#include <string>

#include "lib/geometry/pose.hpp"
#include "lib/sim/scene.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::config {

struct SceneConfig {
  std::string source;
  vision::CameraModel camera;  ///< the true camera
  geometry::Pose world_T_cam = geometry::Pose::Identity();
  sim::Scene scene;
  sim::ImageEffects effects;
  int samples_per_axis = 16;
};

/// Reads a scene file. `markers_from` inside it is resolved relative to the scene file.
/// Throws ConfigError naming file, line, column and key.
SceneConfig load_scene_file(const std::string& path);

}  // namespace parapick::config
