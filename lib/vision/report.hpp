// Everything `detect` says about one frame, computed once: the ranked detections, and for the first
// (the one the controller would align to) both pose estimates, the depth and the six errors. Also
// its JSON form, whose keys scripts rely on (README, "detect --json").
#pragma once

#include <string>

#include "lib/common/json.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::vision {

struct FrameReport {
  std::string marker;
  DetectionResult result;
  // Valid when result.found():
  geometry::Pose cam_T_marker = geometry::Pose::Identity();        ///< the better estimator (IPPE)
  geometry::Pose cam_T_marker_paper = geometry::Pose::Identity();  ///< eq. 4-6
  double depth_mm = 0.0;                                           ///< eq. 3
  ImageErrors errors;
  double time_ms = 0.0;  ///< detection and pose, wall clock
};

/// Runs detection and pose on one frame.
FrameReport analyse_frame(const Detector& detector, const cv::Mat& bgr, const MarkerSpec& spec,
                          const AlignmentGoal& goal);

/// {found, reason, detail, marker, corners_px, corners_undistorted_px, cam_T_marker {R, t_mm},
///  cam_T_marker_paper, depth_mm, errors {e1..e4 px, e5 rad, e5_deg, e6 mm}, quality, candidates,
///  rejected, time_ms}. Units are in the key names or listed in the README.
common::Json to_json(const FrameReport& report);

common::Json pose_json(const geometry::Pose& pose);
common::Json corners_json(const Corners& corners);

}  // namespace parapick::vision
