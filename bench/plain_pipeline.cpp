#include "bench/plain_pipeline.hpp"

#include <opencv2/imgproc.hpp>

namespace parapick::bench {

std::optional<vision::Corners> plain_pipeline_corners(const cv::Mat& bgr, const vision::MarkerSpec& spec) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);  // OpenCV hue 0..180
  const auto& c = spec.colour;
  const cv::Scalar lo_s(0, c.saturation_lo * 255, c.value_lo * 255), hi_s(180, c.saturation_hi * 255, c.value_hi * 255);
  if (c.hue_lo_deg > c.hue_hi_deg) {
    cv::Mat a, b;
    cv::inRange(hsv, cv::Scalar(c.hue_lo_deg / 2, lo_s[1], lo_s[2]), cv::Scalar(180, hi_s[1], hi_s[2]), a);
    cv::inRange(hsv, cv::Scalar(0, lo_s[1], lo_s[2]), cv::Scalar(c.hue_hi_deg / 2, hi_s[1], hi_s[2]), b);
    mask = a | b;
  } else {
    cv::inRange(hsv, cv::Scalar(c.hue_lo_deg / 2, lo_s[1], lo_s[2]), cv::Scalar(c.hue_hi_deg / 2, hi_s[1], hi_s[2]), mask);
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  double best_area = 0;
  std::optional<vision::Corners> out;
  for (const auto& contour : contours) {
    std::vector<cv::Point> approx;
    cv::approxPolyDP(contour, approx, 0.02 * cv::arcLength(contour, true), true);
    const double area = cv::contourArea(approx);
    if (approx.size() != 4 || area < best_area) continue;
    best_area = area;
    vision::Corners q;
    for (int i = 0; i < 4; ++i) q[i] = {approx[i].x, approx[i].y};
    if (vision::image_area_px2(q) < 0) std::swap(q[1], q[3]);  // clockwise on screen, as ours
    out = q;
  }
  return out;
}

}  // namespace parapick::bench
