// The hand-eye samples file: robot poses, each with the image the camera took there of a board
// that did not move. Written by `parapick calibrate hand-eye --collect`, read by
// `parapick calibrate hand-eye --samples`.
//   samples:
//     - {image: 000.png, base_T_tool: {xyz_mm: [x, y, z], abc_deg: [A, B, C]}}
// Image paths are relative to the samples file.
#pragma once

#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"

namespace parapick::config {

struct PoseSample {
  std::string image;  ///< resolved against the file's directory
  geometry::Pose base_T_tool = geometry::Pose::Identity();
};

/// Throws ConfigError naming file, line and key.
std::vector<PoseSample> load_samples_file(const std::string& path);
/// The file's text for `samples` whose images are named relative to the file.
std::string samples_file_text(const std::vector<PoseSample>& samples);

/// A poses file for --collect: `poses: [{xyz_mm, abc_deg}, ...]`. Throws ConfigError.
std::vector<geometry::Pose> load_poses_file(const std::string& path);

}  // namespace parapick::config
