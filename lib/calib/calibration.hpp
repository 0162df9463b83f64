// Camera calibration (intrinsics and distortion) from chessboard views, and hand-eye calibration
// (tool_T_cam) from robot poses with views of a fixed board. Both return their evidence: residuals
// per view or sample and warnings a user can act on. Pure (OpenCV calib3d); thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lib/calib/chessboard.hpp"
#include "lib/calib/response_estimate.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::calib {

struct View {
  std::string name;                  ///< e.g. the image file
  std::vector<cv::Point2f> corners;  ///< raw pixels, as find_chessboard returns them
  std::vector<cv::Point3f> object;   ///< the corners' board positions; empty: the whole chessboard
  cv::Mat image;  ///< the image (8-bit); empty: the view adds nothing to the response estimate
  /// How far across a square's side its profile may reach, as a fraction of the square
  /// (ResponseView::reach): 0.3 for a chessboard; 0 leaves the view out of the response estimate.
  /// ChArUco views are left out: in the simulation their estimate came out at gamma 3.0 for an
  /// sRGB camera, with profiles well clear of the markers, for a reason not yet found.
  double edge_reach = 0.3;
};

struct IntrinsicsResult {
  vision::CameraModel camera;         ///< with distortion k1 k2 p1 p2 k3
  double rms_px = 0;                  ///< over all corners
  std::vector<double> view_rms_px;    ///< per view, in the order given
  double coverage = 0;                ///< fraction of the image's 4x4 cells that hold corners
  double tilt_spread_deg = 0;         ///< largest angle between two views' board normals
  std::vector<std::string> warnings;  ///< coverage, tilt variety, outlier views
  /// The tone response from the views' images (response_estimate.hpp), also in camera.response;
  /// std::nullopt without images or with too few usable edges (camera.response is then the
  /// default).
  std::optional<ResponseEstimate> response;
};

/// Calibrates from at least 3 views (10 or more recommended), and the tone response from their
/// images. `board` gives the object points of views that carry none. Throws std::invalid_argument
/// for fewer views.
IntrinsicsResult calibrate_intrinsics(const std::vector<View>& views, const Chessboard& board,
                                      int width_px, int height_px);

struct HandEyeSample {
  std::string name;
  geometry::Pose base_T_tool = geometry::Pose::Identity();  ///< as the controller reported it
  std::vector<cv::Point2f> corners;                         ///< the fixed board, raw pixels
};

struct HandEyeSolution {
  std::string method;  ///< Tsai, Park, Horaud, Andreff, Daniilidis
  geometry::Pose tool_T_cam = geometry::Pose::Identity();
};

struct HandEyeResult {
  /// The answer: the closed-form solution whose board poses agree best, refined by minimising the
  /// reprojection error of every corner over tool_T_cam and base_T_board together.
  geometry::Pose tool_T_cam = geometry::Pose::Identity();
  std::string method;                      ///< "reprojection (from Tsai)" and the like
  std::vector<HandEyeSolution> solutions;  ///< every solver's answer
  /// The largest difference between any closed-form solver and the answer.
  double disagreement_mm = 0, disagreement_deg = 0;
  /// Per sample: where the board lands in the base frame through this sample, against the mean.
  std::vector<double> residual_mm, residual_deg;
  geometry::Pose base_T_board = geometry::Pose::Identity();  ///< the fixed board, averaged
  std::vector<std::string> warnings;
};

/// Runs every OpenCV hand-eye solver on at least 3 samples (10 or more recommended, with rotations
/// about different axes). Throws std::invalid_argument for fewer samples or a board whose
/// 180-degree turn looks the same (cols + rows even).
HandEyeResult calibrate_hand_eye(const std::vector<HandEyeSample>& samples, const Chessboard& board,
                                 const vision::CameraModel& camera);

}  // namespace parapick::calib
