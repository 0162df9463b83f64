// Step 3 of both detection methods: which corner is p1, then the checks on the ordered corners and
// the ranking of a frame's markers (detector_stages.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lib/geometry/pose.hpp"
#include "lib/vision/detector_stages.hpp"

namespace parapick::vision::detail {

using Eigen::Vector2d;

std::optional<MarkerDetection> order_and_check(
    const Corners& raw, const Corners& und, const MarkerSpec& spec, const DetectionHints& hints,
    const CameraModel& camera, const DetectorOptions& options,
    const std::function<double(const Vector2d&)>& marker_level, Rejection& why) {
  const Eigen::Matrix3d intrinsic = camera.intrinsic_matrix();
  auto reject = [&](DetectionFailure reason, std::string detail) {
    why.reason = reason;
    why.detail = std::move(detail);
    return std::nullopt;
  };
  if (image_area_px2(und) <= 0)
    return reject(DetectionFailure::not_a_parallelogram, "refined corners fold over");
  struct Ordering {
    int shift;
    double residual;
  };
  std::vector<Ordering> valid;
  double best_residual = 1e9;
  for (int k = 0; k < 4; ++k) {
    Corners c;
    for (int i = 0; i < 4; ++i) c[i] = und[(i + k) % 4];
    const double r = shape_residual(homography_from_corners(spec.corners_mm, c), intrinsic);
    best_residual = std::min(best_residual, r);
    if (r <= options.max_shape_residual) valid.push_back({k, r});
  }
  if (valid.empty())
    return reject(DetectionFailure::not_a_parallelogram,
                  fmt::format("the quadrilateral is not a view of marker '{}' (shape residual "
                              "{:.3f}, allowed {:.3f})",
                              spec.name, best_residual, options.max_shape_residual));
  int chosen = -1;
  // The level at the key's place for ordering `shift`: a 3 x 3 patch across its middle.
  auto level_at_key = [&](int shift) {
    Corners c;
    for (int i = 0; i < 4; ++i) c[i] = und[(i + shift) % 4];
    const Eigen::Matrix3d h = homography_from_corners(spec.corners_mm, c);
    double sum = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Vector2d q = spec.key->centre_mm + 0.4 * spec.key->radius_mm * Vector2d(dx, dy);
        sum += marker_level(camera.distort((h * q.homogeneous()).hnormalized()));
      }
    return sum / 9;
  };
  if (spec.key && spec.border_mm > 0) {
    // A bordered marker's key is a disc of the band's appearance on the content's plain ground.
    // The ground's level is unknown (paper, not the table), so it is the median of the key's four
    // places, three of which are ground: the right ordering is the one whose place differs.
    std::array<double, 4> at;
    for (int k = 0; k < 4; ++k) at[k] = level_at_key(k);
    std::array<double, 4> sorted = at;
    std::sort(sorted.begin(), sorted.end());
    const double ground = 0.5 * (sorted[1] + sorted[2]);
    std::vector<std::pair<double, int>> scores;
    scores.reserve(valid.size());
    for (const auto& o : valid) scores.emplace_back(std::abs(at[o.shift] - ground), o.shift);
    std::sort(scores.rbegin(), scores.rend());
    const double best = scores[0].first;
    const double second = scores.size() > 1 ? scores[1].first : 0.0;
    chosen = scores[0].second;
    if (best < 0.5 || second > 0.35)
      return reject(
          DetectionFailure::ambiguous,
          fmt::format(
              "orientation key not seen clearly in the content (best {:.2f}, next {:.2f}): is "
              "content printed where the key would be in another orientation?",
              best, second));
  } else if (spec.key) {
    // The key is a disc of background inside the marker: the right ordering finds background there.
    std::vector<std::pair<double, int>> scores;  // (score, shift)
    for (const auto& o : valid) {
      Corners c;
      for (int i = 0; i < 4; ++i) c[i] = und[(i + o.shift) % 4];
      const Eigen::Matrix3d h = homography_from_corners(spec.corners_mm, c);
      // Against the level at the marker's centre: ~1 where the key is, ~0 on plain marker.
      const double at_centre =
          marker_level(camera.distort((h * Eigen::Vector3d(0, 0, 1)).hnormalized()));
      scores.emplace_back(at_centre - level_at_key(o.shift), o.shift);
    }
    std::sort(scores.rbegin(), scores.rend());
    const double best = scores[0].first;
    const double second = scores.size() > 1 ? scores[1].first : -1.0;
    chosen = scores[0].second;
    if (best < 0.5 || second > 0.35)
      return reject(
          DetectionFailure::ambiguous,
          fmt::format("orientation key not seen clearly (best {:.2f}, next {:.2f})", best, second));
  } else if (hints.previous) {
    double best = 1e18;
    for (const auto& o : valid) {
      const double d = (raw[o.shift] - hints.previous->corners_px[0]).squaredNorm();
      if (d < best) {
        best = d;
        chosen = o.shift;
      }
    }
  } else {
    double best = 1e18;
    for (const auto& o : valid) {
      const Vector2d& p1 = und[o.shift];
      const Vector2d& p2 = und[(o.shift + 1) % 4];
      const double e5 =
          geometry::wrap_angle(std::atan2(p2.y() - p1.y(), p2.x() - p1.x()) - hints.goal_angle_rad);
      if (std::abs(e5) < best - 1e-12) {
        best = std::abs(e5);
        chosen = o.shift;
      }
    }
  }

  MarkerDetection det;
  for (int i = 0; i < 4; ++i) {
    det.corners_px[i] = raw[(i + chosen) % 4];
    det.corners_undistorted_px[i] = und[(i + chosen) % 4];
  }
  const auto& cu = det.corners_undistorted_px;
  det.quality.area_px2 = image_area_px2(cu);
  det.quality.shape_residual =
      shape_residual(homography_from_corners(spec.corners_mm, cu), intrinsic);
  det.quality.parallelism_px = std::max(std::abs(cu[0].x() - cu[1].x() + cu[2].x() - cu[3].x()),
                                        std::abs(cu[0].y() - cu[1].y() + cu[2].y() - cu[3].y()));
  const Vector2d mean = (cu[0] + cu[1] + cu[2] + cu[3]) / 4.0;
  det.centre_offset_px = (mean - Vector2d(camera.u0, camera.v0)).norm();
  if (det.quality.area_px2 < options.min_area_px2)
    return reject(DetectionFailure::too_small,
                  fmt::format("area {:.0f} px^2, smaller than the minimum {:.0f} px^2",
                              det.quality.area_px2, options.min_area_px2));
  return det;
}

void rank(DetectionResult& result, const MarkerSpec& spec, const CameraModel& camera,
          const DetectorOptions& options) {
  std::sort(result.markers.begin(), result.markers.end(),
            [](const MarkerDetection& a, const MarkerDetection& b) {
              return a.centre_offset_px < b.centre_offset_px;
            });
  if (result.markers.empty()) {
    if (result.rejected.empty()) {
      result.failure = DetectionFailure::no_marker;
      result.detail = fmt::format("no blob of marker '{}''s appearance in view", spec.name);
    } else {
      // Report the most telling rejection: the one nearest the principal point.
      const Vector2d pp(camera.u0, camera.v0);
      const auto it =
          std::min_element(result.rejected.begin(), result.rejected.end(),
                           [&](const Rejection& a, const Rejection& b) {
                             return (a.centre_px - pp).norm() < (b.centre_px - pp).norm();
                           });
      result.failure = it->reason;
      result.detail = it->detail;
    }
  } else if (result.markers.size() > 1 &&
             result.markers[1].centre_offset_px - result.markers[0].centre_offset_px <
                 options.ambiguity_margin_px) {
    result.failure = DetectionFailure::ambiguous;
    result.detail = fmt::format(
        "{} markers '{}' in view, the two nearest the centre within {:.0f} px of each other",
        result.markers.size(), spec.name, options.ambiguity_margin_px);
  } else {
    result.failure = DetectionFailure::none;
  }
}

}  // namespace parapick::vision::detail
