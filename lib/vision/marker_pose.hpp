// From four marker corners to a homography, a pose, a depth and the six image errors (paper,
// Sections 2 and 3.2).
//
// All image inputs are undistorted pixels (see camera_model.hpp) with corners in the order of
// marker_spec.hpp. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string_view>

#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::vision {

using Corners = std::array<Eigen::Vector2d, 4>;

/// The homography H with w*[u v 1]' = H*[x y 1]' from marker-plane mm to undistorted pixels
/// (eq. 1), from exactly four correspondences (normalised DLT, exact for four points). H(2,2) = 1.
Eigen::Matrix3d homography_from_corners(const Corners& marker_mm, const Corners& image_px);

/// How well the homography agrees with a rigid view of the spec's shape: with B = A^-1 H, the
/// columns b1, b2 of a true view are orthogonal and of equal length. Returns
/// max(| |b1|/|b2| - 1 |, |cos(b1, b2)|): 0 for a perfect view, about 1e-3 with pixel noise, large
/// when the corners do not belong to this marker or are listed in a wrong cyclic order.
double shape_residual(const Eigen::Matrix3d& homography, const Eigen::Matrix3d& intrinsic);

enum class PoseMethod {
  paper,  ///< eq. 4-6: B = A^-1 H, first column scaled to unit length, the paper's
          ///< re-orthonormalisation
  svd,    ///< B = A^-1 H scaled by the mean column norm, [r1 r2 r1 x r2] projected onto SO(3)
  ippe,   ///< OpenCV's IPPE planar solver refined by Levenberg-Marquardt on the reprojection error
};

std::string_view to_string(PoseMethod m);

/// cam_T_marker from the four undistorted corners. t_z > 0 by construction.
geometry::Pose estimate_pose(const Corners& undistorted_px, const MarkerSpec& spec,
                             const CameraModel& camera, PoseMethod method);

/// How far the four undistorted corners are from a view of the spec's shape: the RMS distance,
/// undistorted px, between them and the corners of the best pose (ippe above) projected back. A
/// few hundredths of a pixel for a clean sub-pixel detection (0.11 px at worst in a cell with
/// noise 4 and blur 1.2); tenths of a pixel when one corner is cut or taken along a side
/// (bench/RESULTS.md, "Frames that disagree").
double reprojection_rms_px(const Corners& undistorted_px, const MarkerSpec& spec,
                           const CameraModel& camera);

/// Depth from area (eq. 3): z_c = sqrt(ku * kv * S_xy / S_uv), in mm. Exact only when the view is
/// affine (e3 = e4 = 0). Returns 0 when the image area is not positive.
double depth_from_area_mm(const Corners& undistorted_px, const MarkerSpec& spec,
                          const CameraModel& camera);

/// Signed area of a quadrilateral (positive for p1..p4 running clockwise on screen).
double image_area_px2(const Corners& px);

/// Where the marker should be when aligned: angle in the image and depth (paper's theta_g, h_g).
struct AlignmentGoal {
  double angle_rad = 0.0;
  double depth_mm = 200.0;
};

/// The six image errors of Section 3.2. e1..e4 in px, e5 in radians wrapped into
/// (-symmetry/2, symmetry/2], e6 in mm.
struct ImageErrors {
  double e1 = 0, e2 = 0, e3 = 0, e4 = 0, e5 = 0, e6 = 0;
};

ImageErrors image_errors(const Corners& undistorted_px, const MarkerSpec& spec,
                         const CameraModel& camera, const AlignmentGoal& goal);

}  // namespace parapick::vision
