#include "lib/vision/overlay.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "lib/vision/marker_pose.hpp"

namespace parapick::vision {

namespace {
cv::Point2d cvp(const Eigen::Vector2d& p) {
  return {p.x(), p.y()};
}
// Sub-pixel drawing: OpenCV takes fixed-point coordinates with `shift` fractional bits.
constexpr int kShift = 4;
cv::Point fp(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * (1 << kShift))),
          static_cast<int>(std::lround(p.y() * (1 << kShift)))};
}
}  // namespace

cv::Mat draw_overlay(const cv::Mat& bgr, const FrameReport& report, const CameraModel& camera,
                     const MarkerSpec& spec) {
  cv::Mat out = bgr.clone();
  const cv::Scalar yellow(0, 230, 255), white(255, 255, 255), black(0, 0, 0);
  const double scale = std::max(0.5, out.cols / 1400.0);
  auto text = [&](const std::string& s, cv::Point at, const cv::Scalar& colour, double size = 1.0) {
    cv::putText(out, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale * size, black, 4, cv::LINE_AA);
    cv::putText(out, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale * size, colour, 1, cv::LINE_AA);
  };
  cv::drawMarker(out, cv::Point(static_cast<int>(camera.u0), static_cast<int>(camera.v0)), white,
                 cv::MARKER_CROSS, 24, 1);
  for (const auto& r : report.result.rejected)
    cv::drawMarker(out, cvp(r.centre_px), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 14, 1);

  const auto& res = report.result;
  for (std::size_t m = 0; m < res.markers.size(); ++m) {
    const auto& c = res.markers[m].corners_px;
    // Edges follow the lens: draw each side as a polyline through distorted points of the ideal
    // line.
    for (int s = 0; s < 4; ++s) {
      const auto& a = res.markers[m].corners_undistorted_px[s];
      const auto& b = res.markers[m].corners_undistorted_px[(s + 1) % 4];
      std::vector<cv::Point> pts;
      for (int k = 0; k <= 16; ++k) pts.push_back(fp(camera.distort(a + (b - a) * (k / 16.0))));
      cv::polylines(out, pts, false, m == 0 ? yellow : cv::Scalar(0, 160, 255), 1, cv::LINE_AA,
                    kShift);
    }
    if (m == 0 && spec.border_mm > 0) {
      // The band's inner edge (the content's outline, which the detector ignores), through the
      // homography of the marker's plane: the band is what lies between it and the sides.
      const Eigen::Matrix3d h =
          homography_from_corners(spec.corners_mm, res.markers[m].corners_undistorted_px);
      const auto inner = content_corners_mm(spec);
      for (int s = 0; s < 4; ++s) {
        std::vector<cv::Point> pts;
        for (int k = 0; k <= 16; ++k) {
          const Eigen::Vector2d q = inner[s] + (inner[(s + 1) % 4] - inner[s]) * (k / 16.0);
          pts.push_back(fp(camera.distort((h * q.homogeneous()).hnormalized())));
        }
        cv::polylines(out, pts, false, cv::Scalar(255, 200, 0), 1, cv::LINE_AA, kShift);
      }
    }
    if (m == 0)
      for (int i = 0; i < 4; ++i) {
        cv::circle(out, fp(c[i]), 3 << kShift, yellow, 1, cv::LINE_AA, kShift);
        text(std::to_string(i + 1),
             cv::Point(static_cast<int>(c[i].x()) + 6, static_cast<int>(c[i].y()) - 6), yellow);
      }
  }
  if (res.found()) {
    // Marker axes: half the marker's size, from the pose.
    const double len = 0.5 * std::sqrt(spec.area_mm2());
    const auto o = camera.project(report.cam_T_marker * Eigen::Vector3d(0, 0, 0));
    const auto x = camera.project(report.cam_T_marker * Eigen::Vector3d(len, 0, 0));
    const auto y = camera.project(report.cam_T_marker * Eigen::Vector3d(0, len, 0));
    cv::arrowedLine(out, fp(o), fp(x), cv::Scalar(0, 0, 255), 2, cv::LINE_AA, kShift, 0.15);
    cv::arrowedLine(out, fp(o), fp(y), cv::Scalar(0, 255, 0), 2, cv::LINE_AA, kShift, 0.15);
    const auto& e = report.errors;
    const std::vector<std::string> lines = {
        fmt::format("{}: depth {:.2f} mm  t = ({:.1f}, {:.1f}, {:.1f}) mm", report.marker,
                    report.depth_mm, report.cam_T_marker.translation().x(),
                    report.cam_T_marker.translation().y(), report.cam_T_marker.translation().z()),
        fmt::format("e1 {:+.2f} px   e2 {:+.2f} px", e.e1, e.e2),
        fmt::format("e3 {:+.2f} px   e4 {:+.2f} px", e.e3, e.e4),
        fmt::format("e5 {:+.2f} deg  e6 {:+.2f} mm", geometry::rad_to_deg(e.e5), e.e6)};
    for (std::size_t i = 0; i < lines.size(); ++i)
      text(lines[i], cv::Point(10, static_cast<int>(28 * scale * (i + 1))), white);
  } else {
    text(fmt::format("{}: not found ({})", report.marker, to_string(res.failure)),
         cv::Point(10, static_cast<int>(28 * scale)), cv::Scalar(80, 80, 255));
    if (!res.detail.empty())
      text(res.detail, cv::Point(10, static_cast<int>(56 * scale)), white, 0.8);
  }
  return out;
}

}  // namespace parapick::vision
