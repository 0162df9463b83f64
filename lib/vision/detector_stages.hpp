// The stages of the sub-pixel detector (detector.hpp, "How"), one function each, and what the
// paper method shares with them. Private to lib/vision: Detector::detect_in runs them in order,
// coarse -> fine -> order, and collects every candidate's rejection in the order it happened.
//
// Frames: "raw px" are pixels of the full frame as the camera sent it (lens distortion in),
// "undistorted px" the same pixels with the distortion removed (CameraModel::undistort).
// Thread-safety: pure functions of their arguments; none keeps state between calls.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "lib/vision/camera_model.hpp"
#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::vision::detail {

/// A blob of the marker's appearance that is a convex quadrilateral, before any sub-pixel work.
struct Candidate {
  Corners coarse;          ///< raw px, clockwise on screen; good to about one decimation cell
  Eigen::Vector2d centre;  ///< the blob's centroid, raw px: where a rejection of it is reported
};

/// The pixels of the marker's appearance (spec.appearance) in `img` (CV_8UC3, any size): a CV_8U
/// mask of the same size, 255 on the marker, 0 elsewhere. For the grey appearances the split is
/// Otsu's, which divides any image in two: when the two classes' mean grey levels differ by less
/// than `min_contrast` the mask is all 0 rather than half the table. Never fails.
cv::Mat appearance_mask(const cv::Mat& img, const MarkerSpec& spec, double min_contrast);

/// Step 1, coarse: segments `roi` of `bgr` sampled at one pixel per options.decimation cell,
/// which is what keeps the search of a whole frame cheap. Returns the blobs that are candidates
/// (raw px of the full frame), in findContours' order. Blobs of the right appearance that cannot
/// be this marker are appended to `rejected` with their centre: touching_border (the blob reaches
/// the image border; a region hint's edge is not a border), too_small (area below
/// options.min_area_px2) and not_a_parallelogram (solidity below options.min_solidity, or no
/// four-vertex polygon). Specks smaller than 4 cells and a quarter of min_area_px2 are neither.
/// `roi` must lie in `bgr` and span at least 4 x 4 cells (detect_in checks: "search region too
/// small").
std::vector<Candidate> find_candidates(const cv::Mat& bgr, const MarkerSpec& spec,
                                       const cv::Rect& roi, const DetectorOptions& options,
                                       std::vector<Rejection>& rejected);

/// The blob's four corners from its convex hull (cells, in hull order), or nullopt when no four
/// points describe it. Douglas-Peucker first (at 4, 6, 2.5 and 8 % of the perimeter, the first to
/// give four vertices). A four-vertex result can still cut a corner and keep a point along a side,
/// depending on where the decimated hull's points fall: a clean frontal frame of a parallelogram
/// lost a side that way ("too few clean edge points", bench/RESULTS.md). So when that quadrilateral
/// covers under kQuadOfHullArea of the hull, the four hull points of largest area are taken if
/// they cover kQuadOfHullGain of it more. (Taken whenever larger, 14 cases of the long detector
/// grids failed, steep and blurred views among them; why was not found.) Counter-clockwise in the
/// image's axes (clockwise on screen).
inline constexpr double kQuadOfHullArea = 0.95;
inline constexpr double kQuadOfHullGain = 0.05;
std::optional<std::array<cv::Point2f, 4>> quad_of_hull(const std::vector<cv::Point>& hull);

/// A candidate's four sides located to sub-pixel and fitted with straight lines (in undistorted px,
/// where a lens-curved edge is straight).
struct RefinedSides {
  Corners raw_px;          ///< the lines' intersections, distorted back into the frame
  Corners undistorted_px;  ///< the lines' intersections, in the candidate's (coarse) corner order
  double contrast = 0.0;   ///< marker minus background, encoded grey levels (quality.edge_contrast)
  int edge_points = 0;     ///< edge points used in the four line fits
  double line_rms_px = 0.0;  ///< RMS distance of those points from their lines
  /// About 1 on the marker and 0 on the background at raw px p, in the channel the edges were
  /// measured in (for the orientation key). Refers to the `bgr` refine_sides() was given: call it
  /// only while that frame lives.
  std::function<double(const Eigen::Vector2d&)> marker_level;
};

/// Step 2, fine: at full resolution, every side's edge at each pixel column (or row) along it,
/// first along the coarse corners' straight sides, then once more along the fitted lines as the
/// lens curves them. `linear` is camera.response decoded per 8-bit level (Detector::linear_). The
/// result, or nullopt with `why` set in full (reason, detail, the candidate's centre):
/// too_small (a bordered marker's band too thin for a profile: come nearer or print wider),
/// not_a_parallelogram (edge contrast below options.min_contrast, a side with too few clean
/// edge points or less straight than options.max_line_rms_px, adjacent sides parallel) or
/// touching_border (a refined corner within options.border_margin_px of the image border).
std::optional<RefinedSides> refine_sides(const cv::Mat& bgr, const Candidate& cand,
                                         const MarkerSpec& spec, const CameraModel& camera,
                                         const std::array<float, 256>& linear,
                                         const DetectorOptions& options, Rejection& why);

/// Step 3 and the checks after it, the same for both methods: which corner is p1, among the
/// orderings whose homography is a rigid view of the spec (options.max_shape_residual). `und` are
/// the corners undistorted, `raw` in the frame, in the same (any cyclic) order. `marker_level(p)`
/// is about 1 on the marker and 0 on the background at raw px p (for the key). Returns the
/// detection with corners reordered and quality's geometric fields set (edge_contrast,
/// line_rms_px and edge_points are the caller's), or nullopt with `why`'s reason and detail set
/// (not its centre): not_a_parallelogram (folded over, or no rigid view), ambiguous (the key not
/// seen clearly) or too_small (undistorted area below options.min_area_px2).
std::optional<MarkerDetection> order_and_check(
    const Corners& raw, const Corners& und, const MarkerSpec& spec, const DetectionHints& hints,
    const CameraModel& camera, const DetectorOptions& options,
    const std::function<double(const Eigen::Vector2d&)>& marker_level, Rejection& why);

/// Sorts result.markers nearest the principal point first and sets result.failure and
/// result.detail from them and result.rejected: none, ambiguous (two markers within
/// options.ambiguity_margin_px of centre offset), the rejection nearest the principal point, or
/// no_marker when there was nothing at all.
void rank(DetectionResult& result, const MarkerSpec& spec, const CameraModel& camera,
          const DetectorOptions& options);

}  // namespace parapick::vision::detail
