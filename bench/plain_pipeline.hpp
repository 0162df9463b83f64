// The baseline the issue measures against: the paper's own image processing (colour threshold,
// findContours, approxPolyDP), giving integer contour vertices. Only for the accuracy table.
#pragma once

#include <optional>
#include <opencv2/core.hpp>

#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::bench {

std::optional<vision::Corners> plain_pipeline_corners(const cv::Mat& bgr, const vision::MarkerSpec& spec);

}  // namespace parapick::bench
