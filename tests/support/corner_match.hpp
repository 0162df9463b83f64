// Comparing detected corners with the renderer's truth, modulo the marker's symmetry.
#pragma once

#include <cmath>

#include "lib/geometry/pose.hpp"
#include "lib/vision/marker_pose.hpp"

namespace parapick::testing {

/// The smallest RMS corner error over the cyclic orderings that the symmetry makes equivalent;
/// `shift` receives which one (0 = the truth's own order).
inline double corner_rms(const vision::Corners& found, const vision::Corners& truth,
                         int symmetry_deg, int* shift = nullptr) {
  const int step = symmetry_deg / 90;
  double best = 1e18;
  for (int s = 0; s < 4; s += step) {
    double e = 0;
    for (int i = 0; i < 4; ++i) e += (found[i] - truth[(i + s) % 4]).squaredNorm();
    if (e < best) {
      best = e;
      if (shift) *shift = s;
    }
  }
  return std::sqrt(best / 4);
}

/// Which truth corner the detected p1 is (the nearest one).
inline int truth_index_of_p1(const vision::Corners& found, const vision::Corners& truth) {
  int idx = 0;
  for (int i = 1; i < 4; ++i)
    if ((found[0] - truth[i]).norm() < (found[0] - truth[idx]).norm()) idx = i;
  return idx;
}

/// The truth pose turned by the symmetry step matching the detected order.
inline geometry::Pose matched_truth_pose(const geometry::Pose& cam_T_marker, int shift) {
  return cam_T_marker *
         geometry::make_pose(geometry::rot_z(geometry::deg_to_rad(90.0 * shift)), {0, 0, 0});
}

/// Tilt error bound for a 60 mm marker: tilt is the weakest-determined part of a planar pose and
/// worsens with the square of the distance (the marker shrinks and its perspective flattens).
inline double tilt_bound_deg(double distance_mm) {
  return 0.1 + 0.1 * (distance_mm / 200.0) * (distance_mm / 200.0);
}

}  // namespace parapick::testing
