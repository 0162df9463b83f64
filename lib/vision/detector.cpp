#include "lib/vision/detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <utility>

#include "lib/vision/detector_stages.hpp"

namespace parapick::vision {

using Eigen::Vector2d;

std::string_view to_string(DetectionMethod m) {
  return m == DetectionMethod::paper ? "paper" : "subpixel";
}

std::string_view to_string(DetectionFailure f) {
  switch (f) {
    case DetectionFailure::none:
      return "none";
    case DetectionFailure::no_marker:
      return "no_marker";
    case DetectionFailure::ambiguous:
      return "ambiguous";
    case DetectionFailure::touching_border:
      return "touching_border";
    case DetectionFailure::too_small:
      return "too_small";
    case DetectionFailure::not_a_parallelogram:
      return "not_a_parallelogram";
  }
  return "?";
}

Detector::Detector(CameraModel camera, DetectorOptions options)
    : camera_(std::move(camera)), options_(options), linear_(camera_.response.linear_table()) {
  const auto problems = camera_.problems();
  if (!problems.empty()) throw std::invalid_argument("camera: " + problems.front());
  if (options_.decimation < 1 || options_.decimation > 8)
    throw std::invalid_argument(
        fmt::format("detector.decimation: {} is not allowed: 1 to 8", options_.decimation));
  if (options_.edge_half_window_px != 0 &&
      (options_.edge_half_window_px < 2 || options_.edge_half_window_px > 30))
    throw std::invalid_argument(
        fmt::format("detector.edge_half_window_px: {} is not allowed: 0 (auto) or 2 to 30",
                    options_.edge_half_window_px));
}

DetectionResult Detector::detect(const cv::Mat& bgr, const MarkerSpec& spec,
                                 const DetectionHints& hints) const {
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument("frame: expected an 8-bit 3-channel BGR image");
  if (bgr.cols != camera_.width_px || bgr.rows != camera_.height_px)
    throw std::invalid_argument(fmt::format("frame: {}x{} px does not match the camera's {}x{} px",
                                            bgr.cols, bgr.rows, camera_.width_px,
                                            camera_.height_px));
  const cv::Rect full(0, 0, bgr.cols, bgr.rows);
  if (hints.region_px) {
    cv::Rect r = *hints.region_px;
    const int gx = std::max(r.width / 2, 16);
    const int gy = std::max(r.height / 2, 16);
    r = cv::Rect(r.x - gx, r.y - gy, r.width + 2 * gx, r.height + 2 * gy) & full;
    if (r.area() > 0) {
      DetectionResult res = detect_in(bgr, spec, hints, r);
      if (res.found()) {
        res.used_region_hint = true;
        return res;
      }
    }
  }
  return detect_in(bgr, spec, hints, full);
}

DetectionResult Detector::detect_paper_in(const cv::Mat& bgr, const MarkerSpec& spec,
                                          const DetectionHints& hints, const cv::Rect& roi) const {
  // As the paper's Section 4 did it with OpenCV: segment by colour, find the outer contours, and
  // approximate each by a polygon (approxPolyDP, 2 % of the perimeter); a quadrilateral's integer
  // vertices are the corners. No blur model, no line fit: a vertex is the contour pixel nearest
  // the corner: about 1.5 px RMS here, biased inward by the edge's blur. A blob cut by the search
  // region's edge (a region hint, not the image border) is left to the whole-frame search.
  DetectionResult result;
  // The paper checks no shape. Integer vertices of a 50 mm marker at 470 mm (some 100 px a side)
  // are a rigid view to a residual of 0.15 at worst, so the ordering accepts up to 0.3 here.
  DetectorOptions paper_options = options_;
  paper_options.max_shape_residual = std::max(options_.max_shape_residual, 0.3);
  const cv::Mat view = bgr(roi);
  const cv::Mat mask = detail::appearance_mask(view, spec, options_.min_contrast);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const auto level = [&](const Vector2d& p) {
    const int x = static_cast<int>(std::lround(p.x())) - roi.x,
              y = static_cast<int>(std::lround(p.y())) - roi.y;
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows) return 0.0;
    return mask.at<uchar>(y, x) / 255.0;
  };
  for (const auto& contour : contours) {
    const double area = cv::contourArea(contour);
    if (area < options_.min_area_px2 / 4.0) continue;  // specks
    const cv::Rect bb = cv::boundingRect(contour);
    const Vector2d centre(roi.x + bb.x + bb.width / 2.0, roi.y + bb.y + bb.height / 2.0);
    const bool at_left = bb.x <= 0, at_top = bb.y <= 0;
    const bool at_right = bb.x + bb.width >= mask.cols, at_bottom = bb.y + bb.height >= mask.rows;
    if (at_left || at_top || at_right || at_bottom) {
      const bool image_border = (at_left && roi.x == 0) || (at_top && roi.y == 0) ||
                                (at_right && roi.x + roi.width >= bgr.cols) ||
                                (at_bottom && roi.y + roi.height >= bgr.rows);
      if (image_border)
        result.rejected.push_back(
            {DetectionFailure::touching_border, "the blob reaches the image border", centre});
      continue;  // else cut by the region hint: the whole frame is searched next
    }
    std::vector<cv::Point> approx;
    cv::approxPolyDP(contour, approx, 0.02 * cv::arcLength(contour, true), true);
    if (approx.size() != 4 || !cv::isContourConvex(approx)) {
      result.rejected.push_back(
          {DetectionFailure::not_a_parallelogram,
           fmt::format("the blob's polygon has {} vertices, not a convex 4", approx.size()),
           centre});
      continue;
    }
    Corners raw, und;
    for (int i = 0; i < 4; ++i) raw[i] = Vector2d(roi.x + approx[i].x, roi.y + approx[i].y);
    if (image_area_px2(raw) < 0)
      std::swap(raw[1], raw[3]);  // clockwise on screen, as the spec's order
    bool inside = true;
    for (int i = 0; i < 4; ++i) {
      inside = inside && camera_.contains(raw[i], options_.border_margin_px);
      const Vector2d n = camera_.undistort_to_normalised(raw[i]);
      und[i] = Vector2d(camera_.ku * n.x() + camera_.gamma * n.y() + camera_.u0,
                        camera_.kv * n.y() + camera_.v0);
    }
    if (!inside) {
      result.rejected.push_back({DetectionFailure::touching_border,
                                 "a corner lies on or beyond the image border", centre});
      continue;
    }
    Rejection why_not;
    auto det =
        detail::order_and_check(raw, und, spec, hints, camera_, paper_options, level, why_not);
    if (!det) {
      why_not.centre_px = centre;
      result.rejected.push_back(std::move(why_not));
      continue;
    }
    result.markers.push_back(*det);
  }
  detail::rank(result, spec, camera_, options_);
  return result;
}

DetectionResult Detector::detect_in(const cv::Mat& bgr, const MarkerSpec& spec,
                                    const DetectionHints& hints, const cv::Rect& roi) const {
  if (options_.method == DetectionMethod::paper) return detect_paper_in(bgr, spec, hints, roi);
  DetectionResult result;
  if (roi.width / options_.decimation < 4 || roi.height / options_.decimation < 4) {
    result.detail = "search region too small";
    return result;
  }
  // The steps of detector.hpp's "How" (detector_stages.hpp). rank() reports the first of equally
  // near rejections, so their order is part of the result: the coarse search's come first.
  const std::vector<detail::Candidate> candidates =
      detail::find_candidates(bgr, spec, roi, options_, result.rejected);
  for (const auto& cand : candidates) {
    Rejection why_not;
    const auto sides = detail::refine_sides(bgr, cand, spec, camera_, linear_, options_, why_not);
    if (!sides) {
      result.rejected.push_back(std::move(why_not));
      continue;
    }
    auto det = detail::order_and_check(sides->raw_px, sides->undistorted_px, spec, hints, camera_,
                                       options_, sides->marker_level, why_not);
    if (!det) {
      why_not.centre_px = cand.centre;
      result.rejected.push_back(std::move(why_not));
      continue;
    }
    det->quality.edge_contrast = sides->contrast;
    det->quality.edge_points = sides->edge_points;
    det->quality.line_rms_px = sides->line_rms_px;
    result.markers.push_back(*det);
  }
  detail::rank(result, spec, camera_, options_);
  return result;
}

Corners mean_corners(const std::vector<MarkerDetection>& seen) {
  Corners mean{};
  for (auto& c : mean) c.setZero();
  for (const auto& d : seen)
    for (int i = 0; i < 4; ++i)
      mean[i] += d.corners_undistorted_px[i] / static_cast<double>(seen.size());
  return mean;
}

FrameAgreement frames_that_agree(const std::vector<MarkerDetection>& seen, double floor_px) {
  FrameAgreement a;
  const std::size_t n = seen.size();
  if (n < 3) {
    for (std::size_t f = 0; f < n; ++f) a.kept.push_back(f);
    return a;
  }
  auto median = [](std::vector<double> v) {
    const std::size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
    if (v.size() % 2) return v[h];
    return (v[h] + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h))) / 2.0;
  };
  Corners med{};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 2; ++k) {
      std::vector<double> v;
      v.reserve(n);
      for (const auto& d : seen) v.push_back(d.corners_undistorted_px[i](k));
      med[i](k) = median(std::move(v));
    }
  std::vector<double> distance(n, 0.0);
  for (std::size_t f = 0; f < n; ++f)
    for (int i = 0; i < 4; ++i) {
      const double d = (seen[f].corners_undistorted_px[i] - med[i]).norm();
      if (d > distance[f]) distance[f] = d;
      if (d > a.worst_px) a.worst_px = d, a.worst_frame = f, a.worst_corner = i;
    }
  a.limit_px = std::max(floor_px, 5.0 * median(distance));
  for (std::size_t f = 0; f < n; ++f)
    if (distance[f] <= a.limit_px) a.kept.push_back(f);
  return a;
}

}  // namespace parapick::vision
