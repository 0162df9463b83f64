// Draws what the detector saw onto a copy of the frame, for people: the quadrilateral's edges, the
// corners numbered 1..4, the marker's x (red) and y (green) axes from the pose, the principal
// point, and the six errors as text; for a bordered marker the band's inner edge (light blue).
// Pure; thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include "lib/vision/report.hpp"

namespace parapick::vision {

cv::Mat draw_overlay(const cv::Mat& bgr, const FrameReport& report, const CameraModel& camera,
                     const MarkerSpec& spec);

}  // namespace parapick::vision
