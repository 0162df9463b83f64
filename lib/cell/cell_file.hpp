// The cell file: how this cell's hardware is configured. For now its camera (the configured model,
// which may differ from the true lens) and the detector's options; the robot, gripper, strategy,
// limits and recovery sections arrive with the alignment loop.
#pragma once

#include <string>

#include "lib/vision/camera_model.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::cell {

struct CellConfig {
  std::string source;  ///< the file it was read from
  vision::CameraModel camera;
  vision::DetectorOptions detector;
};

/// Reads and validates a cell file. Throws ConfigError naming file, line, column and key.
CellConfig load_cell_file(const std::string& path);

}  // namespace parapick::cell
