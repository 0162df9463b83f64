// The parallelogram marker detector: a BGR frame and a marker spec in, the marker's four corners
// out, sub-pixel, in the order of marker_spec.hpp.
//
// How (one file per step: detector_segment.cpp, detector_sides.cpp, detector_ordering.cpp):
//  1. coarse: the frame (or a region around a hint) is decimated, segmented by the spec's
//     appearance, and every blob that is a convex quadrilateral becomes a candidate;
//  2. fine: at full resolution each side's edge is located at every pixel column (or row) along it
//     by the area under the edge profile — exact for anti-aliased, blurred straight edges — the
//     points are undistorted and a straight line is fitted robustly to each side; the corners are
//     the intersections of adjacent lines;
//  3. order: of the four cyclic orderings, those whose homography is a rigid view of the spec's
//     shape are kept; the key (symmetry 360), else the previous detection, else the smallest |e5|
//     picks one, so equivalent orderings never flip from frame to frame.
// Several markers in view are all returned, nearest the principal point first; two nearly equally
// near is "ambiguous". A frame with nothing usable gives a named failure, never a guess.
//
// Thread-safety: a Detector is immutable after construction; detect() may run concurrently.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::vision {

enum class DetectionFailure {
  none,                 ///< found (no failure)
  no_marker,            ///< nothing of the marker's appearance in view
  ambiguous,            ///< several equally good candidates, or the orientation key not seen
  touching_border,      ///< the marker is cut by the image border
  too_small,            ///< a blob of the right appearance, smaller than options.min_area_px2
  not_a_parallelogram,  ///< a blob of the right appearance that is not this marker's shape
};

std::string_view to_string(DetectionFailure f);

struct DetectionQuality {
  double area_px2 = 0.0;        ///< undistorted image area of the quadrilateral
  double shape_residual = 0.0;  ///< rigid-view consistency with the spec (marker_pose.hpp)
  double parallelism_px = 0.0;  ///< max(|e3|, |e4|): 0 for an affine (parallel) view
  double edge_contrast = 0.0;   ///< marker minus background in the contrast channel, grey levels
  double line_rms_px = 0.0;     ///< RMS distance of the edge points from their fitted lines
  int edge_points = 0;          ///< edge points used in the four line fits
  // (method paper: edge_contrast, line_rms_px and edge_points are 0, not measured)
};

struct MarkerDetection {
  Corners corners_px;              ///< raw image pixels
  Corners corners_undistorted_px;  ///< the same corners with lens distortion removed
  DetectionQuality quality;
  double centre_offset_px = 0.0;  ///< |(e1, e2)|: distance of the centroid from (u0, v0)
};

/// The mean of each undistorted corner over detections of one marker in the same corner order
/// (frames of one stop, each detected with the previous as its hint). `seen` must not be empty.
Corners mean_corners(const std::vector<MarkerDetection>& seen);

/// Which frames of one stop show the marker's corners where the others do. Each corner's median
/// over the frames is taken per coordinate; a frame's distance is its largest corner distance from
/// those medians (undistorted px). A frame is left out when its distance exceeds
/// max(floor_px, 5 x the median of the frames' distances): a damaged detection (a corner cut, a
/// point along a side taken for one) moves a corner by tenths of a pixel to pixels, while one
/// frame differs from the next by the image noise, hundredths of a pixel to about 0.25 px in a
/// noisy cell (bench/RESULTS.md, "Frames that disagree"). With fewer than three frames there is
/// no majority to judge by and every frame is kept. Pure; thread-safe.
struct FrameAgreement {
  std::vector<std::size_t> kept;  ///< indices into the frames, in order
  double limit_px = 0.0;          ///< the distance a frame had to be within
  std::size_t worst_frame = 0;    ///< the frame furthest from the medians
  int worst_corner = 0;           ///< its corner furthest from its median (0-based: p1 is 0)
  double worst_px = 0.0;          ///< that distance
};
FrameAgreement frames_that_agree(const std::vector<MarkerDetection>& seen, double floor_px);

struct Rejection {
  DetectionFailure reason = DetectionFailure::no_marker;
  std::string detail;
  Eigen::Vector2d centre_px{0.0, 0.0};
};

/// subpixel: the steps above (ours). paper: the pipeline of the paper's Section 4 — colour
/// segmentation, findContours, approxPolyDP, the polygon's integer vertices as the corners — then
/// step 3 as above, accepting shape residuals up to max(max_shape_residual, 0.3) since integer
/// vertices are no closer to a rigid view. To reproduce the paper, not for production: about
/// 1.5 px RMS of corner error (bench/RESULTS.md).
enum class DetectionMethod { subpixel, paper };
std::string_view to_string(DetectionMethod m);

/// What the sub-pixel edges are measured on. `luma` (the default): the full-resolution luma every
/// webcam sends, linearised per marker; `colour`: all three decoded channels along the marker's
/// colour difference, better only where chroma is at full resolution (a raw sensor, a PNG). A
/// marker whose luma differs too little from its background's (less than half of min_contrast, or
/// than a 0.15 of their colour difference) uses `colour`.
enum class EdgeChannel { luma, colour };

struct DetectorOptions {
  DetectionMethod method = DetectionMethod::subpixel;
  int decimation = 4;               ///< coarse search on every n-th pixel (2..8)
  double min_area_px2 = 600.0;      ///< smaller markers are "too_small", px^2
  double max_shape_residual = 0.1;  ///< see shape_residual(), dimensionless
  double max_line_rms_px = 0.6;     ///< a side that is not straight to this is not an edge, px
  /// The sequencer leaves out a frame whose sub-pixel corners lie further than this (RMS, px)
  /// from a view of the marker (reprojection_rms_px, marker_pose.hpp): a damaged detection.
  /// Clean frames: a few hundredths of a pixel; raise it for a camera whose calibration reports
  /// a larger reprojection error. Not used by method paper (integer corners).
  double max_reprojection_px = 0.2;
  double min_solidity = 0.9;      ///< blob area / convex hull area; lower means partly hidden
  double min_contrast = 20.0;     ///< grey levels between marker and background
  double border_margin_px = 2.0;  ///< corners closer than this to the border are "touching"
  double ambiguity_margin_px =
      10.0;  ///< two candidates nearer than this in centre offset: ambiguous
  /// Half-length of the fine edge profile in px; 0 = measure each side's blur in the coarse pass
  /// and use 3 sigma + 2 (recommended), otherwise a fixed 2..30.
  int edge_half_window_px = 0;
  EdgeChannel edge_channel = EdgeChannel::luma;
};

struct DetectionHints {
  /// Search here first (full-resolution pixels), e.g. the previous detection's bounding box; the
  /// whole frame is searched when nothing is found there.
  std::optional<cv::Rect> region_px;
  /// The previous detection of the same marker: keeps the corner order stable across frames.
  const MarkerDetection* previous = nullptr;
  /// theta_g: the ordering with the smallest |e5| against this angle is preferred.
  double goal_angle_rad = 0.0;
};

struct DetectionResult {
  std::vector<MarkerDetection> markers;  ///< ranked: nearest the principal point first
  DetectionFailure failure = DetectionFailure::no_marker;
  std::string detail;               ///< a sentence for people when failure != none
  std::vector<Rejection> rejected;  ///< candidates that were not accepted, and why
  bool used_region_hint = false;

  bool found() const { return failure == DetectionFailure::none && !markers.empty(); }
};

class Detector {
 public:
  /// Throws std::invalid_argument when the camera or options are unusable.
  explicit Detector(CameraModel camera, DetectorOptions options = {});

  /// `bgr` must be CV_8UC3 with the camera's size (else std::invalid_argument); `spec` must have
  /// passed validate().
  DetectionResult detect(const cv::Mat& bgr, const MarkerSpec& spec,
                         const DetectionHints& hints = {}) const;

  const CameraModel& camera() const { return camera_; }
  const DetectorOptions& options() const { return options_; }

 private:
  DetectionResult detect_paper_in(const cv::Mat& bgr, const MarkerSpec& spec,
                                  const DetectionHints& hints, const cv::Rect& roi) const;
  DetectionResult detect_in(const cv::Mat& bgr, const MarkerSpec& spec, const DetectionHints& hints,
                            const cv::Rect& roi) const;

  CameraModel camera_;
  DetectorOptions options_;
  std::array<float, 256> linear_;  ///< camera_.response decoded, per 8-bit level
};

}  // namespace parapick::vision
