// Step 1 of the sub-pixel detector: the frame decimated, segmented by the marker's appearance, and
// every blob that is a convex quadrilateral a candidate (detector_stages.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "lib/vision/detector_stages.hpp"

namespace parapick::vision::detail {

using Eigen::Vector2d;

namespace {

double signed_area(const std::vector<cv::Point2f>& q) {
  double a = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto& p = q[i];
    const auto& r = q[(i + 1) % q.size()];
    a += p.x * r.y - r.x * p.y;
  }
  return a / 2;
}

double area_of(const std::vector<cv::Point>& h, std::size_t a, std::size_t b, std::size_t c) {
  const double abx = h[b].x - h[a].x, aby = h[b].y - h[a].y;
  const double acx = h[c].x - h[a].x, acy = h[c].y - h[a].y;
  return 0.5 * std::abs(abx * acy - aby * acx);
}

// The four hull points that span the largest quadrilateral: for each diagonal (i, k), the point of
// each side of it farthest from it. O(n^3); a decimated marker's hull has tens of points, a larger
// one is thinned to kMaxPoints first.
std::vector<cv::Point2f> largest_quad(const std::vector<cv::Point>& full) {
  constexpr std::size_t kMaxPoints = 64;
  std::vector<cv::Point> h;
  const std::size_t step = (full.size() + kMaxPoints - 1) / kMaxPoints;
  for (std::size_t i = 0; i < full.size(); i += std::max<std::size_t>(step, 1))
    h.push_back(full[i]);
  const std::size_t n = h.size();
  std::vector<cv::Point2f> best;
  if (n < 4) return best;
  double best_area = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 2; k < n; ++k) {
      if (i == 0 && k == n - 1) continue;  // adjacent around the hull: no point beyond
      std::size_t j = i + 1, l = k + 1 < n ? k + 1 : 0;
      double aj = 0, al = 0;
      for (std::size_t m = i + 1; m < k; ++m)
        if (const double a = area_of(h, i, m, k); a > aj) aj = a, j = m;
      for (std::size_t m = (k + 1) % n; m != i; m = (m + 1) % n)
        if (const double a = area_of(h, k, m, i); a > al) al = a, l = m;
      if (aj + al > best_area) {
        best_area = aj + al;
        best = {cv::Point2f(h[i]), cv::Point2f(h[j]), cv::Point2f(h[k]), cv::Point2f(h[l])};
      }
    }
  return best;
}

}  // namespace

std::optional<std::array<cv::Point2f, 4>> quad_of_hull(const std::vector<cv::Point>& hull) {
  std::vector<cv::Point2f> quad;
  const double perimeter = cv::arcLength(hull, true);
  for (double eps : {0.04, 0.06, 0.025, 0.08}) {
    std::vector<cv::Point> approx;
    cv::approxPolyDP(hull, approx, eps * perimeter, true);
    if (approx.size() == 4) {
      for (const auto& p : approx)
        quad.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
      break;
    }
  }
  if (quad.size() != 4) return std::nullopt;
  const double hull_area = cv::contourArea(hull);
  if (std::abs(signed_area(quad)) < kQuadOfHullArea * hull_area) {
    const auto largest = largest_quad(hull);
    if (largest.size() == 4 &&
        std::abs(signed_area(largest)) > std::abs(signed_area(quad)) + kQuadOfHullGain * hull_area)
      quad = largest;
  }
  if (signed_area(quad) < 0) std::reverse(quad.begin(), quad.end());
  return std::array<cv::Point2f, 4>{quad[0], quad[1], quad[2], quad[3]};
}

cv::Mat appearance_mask(const cv::Mat& img, const MarkerSpec& spec, double min_contrast) {
  const int sw = img.cols, sh = img.rows;
  cv::Mat mask;
  if (spec.appearance == Appearance::colour_range) {
    // The HSV test in integers on BGR: most pixels are the grey table and fail on saturation before
    // any hue is computed.
    const auto& cr = spec.colour;
    const int v_lo = static_cast<int>(std::ceil(cr.value_lo * 255));
    const int v_hi = static_cast<int>(std::floor(cr.value_hi * 255));
    const int s_lo = static_cast<int>(std::ceil(cr.saturation_lo * 255));
    const int s_hi = static_cast<int>(std::floor(cr.saturation_hi * 255));
    const bool wraps = cr.hue_lo_deg > cr.hue_hi_deg;
    mask.create(sh, sw, CV_8U);
    for (int j = 0; j < sh; ++j) {
      const cv::Vec3b* px = img.ptr<cv::Vec3b>(j);
      uchar* m = mask.ptr<uchar>(j);
      for (int i = 0; i < sw; ++i) {
        const int b = px[i][0], g = px[i][1], r = px[i][2];
        const int mx = std::max(b, std::max(g, r));
        const int mn = std::min(b, std::min(g, r));
        const int c = mx - mn;
        m[i] = 0;
        if (mx < v_lo || mx > v_hi || c * 255 < s_lo * mx || c * 255 > s_hi * mx || c == 0)
          continue;
        double h;
        if (mx == r)
          h = 60.0 * (g - b) / c;
        else if (mx == g)
          h = 120.0 + 60.0 * (b - r) / c;
        else
          h = 240.0 + 60.0 * (r - g) / c;
        if (h < 0) h += 360.0;
        const bool in = wraps ? (h >= cr.hue_lo_deg || h <= cr.hue_hi_deg)
                              : (h >= cr.hue_lo_deg && h <= cr.hue_hi_deg);
        m[i] = in ? 255 : 0;
      }
    }
  } else {
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    const int type =
        spec.appearance == Appearance::dark_on_light ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY;
    double t = cv::threshold(grey, mask, 0, 255, type | cv::THRESH_OTSU);
    if (spec.border_mm > 0) {
      // A printed label has three levels: the band, the background and the label's ground (white
      // paper on a grey table, for dark on light). Otsu may split the paper from the rest, so the
      // marker's class holds the background too; then the split that matters is inside that
      // class: Otsu again on its pixels only.
      const bool dark = spec.appearance == Appearance::dark_on_light;
      const cv::Mat marker_side = dark ? (grey <= t) : (grey > t);
      if (static_cast<std::size_t>(cv::countNonZero(marker_side)) > grey.total() / 2) {
        std::vector<uchar> values;
        values.reserve(grey.total());
        for (int j = 0; j < grey.rows; ++j) {
          const uchar* g = grey.ptr<uchar>(j);
          const uchar* m = marker_side.ptr<uchar>(j);
          for (int i = 0; i < grey.cols; ++i)
            if (m[i]) values.push_back(g[i]);
        }
        cv::Mat sub;
        t = cv::threshold(cv::Mat(values).reshape(1, 1), sub, 0, 255,
                          cv::THRESH_BINARY | cv::THRESH_OTSU);
        cv::threshold(grey, mask, t, 255, type);
      }
    }
    // Otsu splits any image in two; without a real marker the two halves differ by little more
    // than the table's texture.
    const cv::Scalar below = cv::mean(grey, grey <= t);
    const cv::Scalar above = cv::mean(grey, grey > t);
    if (above[0] - below[0] < min_contrast) mask.setTo(0);
  }
  return mask;
}

std::vector<Candidate> find_candidates(const cv::Mat& bgr, const MarkerSpec& spec,
                                       const cv::Rect& roi, const DetectorOptions& options,
                                       std::vector<Rejection>& rejected) {
  const int dec = options.decimation;
  const int sw = roi.width / dec;
  const int sh = roi.height / dec;
  // One pixel from the centre of each dec x dec cell. Noise on single pixels is removed below by
  // opening the mask; the fine stage works at full resolution anyway.
  const int off = dec / 2;
  cv::Mat small(sh, sw, CV_8UC3);
  for (int j = 0; j < sh; ++j) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(roi.y + j * dec + off) + roi.x + off;
    cv::Vec3b* o = small.ptr<cv::Vec3b>(j);
    for (int i = 0; i < sw; ++i) o[i] = row[i * dec];
  }
  const double cell_offset = off;
  auto to_full = [&](double i, double j) {
    return Vector2d(roi.x + i * dec + cell_offset, roi.y + j * dec + cell_offset);
  };

  cv::Mat mask = appearance_mask(small, spec, options.min_contrast);
  // A printed band is a ring a few cells wide: opening, which removes noise specks, would break it
  // where a steep view narrows it, and a broken ring's outline is not the marker's. For a bordered
  // marker, closing instead bridges the breaks; specks stay, too small to be candidates, and the
  // content inside is never one (only outer outlines are).
  cv::morphologyEx(mask, mask, spec.border_mm > 0 ? cv::MORPH_CLOSE : cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);

  const double cell_area = static_cast<double>(dec) * dec;
  std::vector<Candidate> candidates;
  auto reject = [&](DetectionFailure why, std::string detail, const Vector2d& c) {
    rejected.push_back({why, std::move(detail), c});
  };
  for (const auto& contour : contours) {
    const double area = cv::contourArea(contour) * cell_area;
    // Specks (noise, texture) are not candidates, nor worth a "too small".
    if (area < std::max(4.0 * cell_area, options.min_area_px2 / 4.0)) continue;
    const cv::Rect bb = cv::boundingRect(contour);
    const cv::Moments mo = cv::moments(contour);
    const Vector2d centre = mo.m00 > 0 ? to_full(mo.m10 / mo.m00, mo.m01 / mo.m00)
                                       : to_full(bb.x + bb.width / 2.0, bb.y + bb.height / 2.0);
    const bool at_left = bb.x <= 0 && roi.x == 0;
    const bool at_top = bb.y <= 0 && roi.y == 0;
    const bool at_right = bb.x + bb.width >= sw && roi.x + sw * dec >= bgr.cols - dec;
    const bool at_bottom = bb.y + bb.height >= sh && roi.y + sh * dec >= bgr.rows - dec;
    if (at_left || at_top || at_right || at_bottom) {
      reject(DetectionFailure::touching_border, "the blob reaches the image border", centre);
      continue;
    }
    if (area < options.min_area_px2) {
      reject(DetectionFailure::too_small,
             fmt::format("area {:.0f} px^2, smaller than the minimum {:.0f} px^2", area,
                         options.min_area_px2),
             centre);
      continue;
    }
    std::vector<cv::Point> hull;
    cv::convexHull(contour, hull);
    const double hull_area = cv::contourArea(hull) * cell_area;
    const double solidity = hull_area > 0 ? area / hull_area : 0;
    if (solidity < options.min_solidity) {
      reject(DetectionFailure::not_a_parallelogram,
             fmt::format("blob is not convex (solidity {:.2f}, minimum {:.2f}): partly hidden?",
                         solidity, options.min_solidity),
             centre);
      continue;
    }
    const auto quad = quad_of_hull(hull);
    if (!quad) {
      reject(DetectionFailure::not_a_parallelogram, "blob is not a quadrilateral", centre);
      continue;
    }
    Candidate cand;
    for (int i = 0; i < 4; ++i) cand.coarse[i] = to_full((*quad)[i].x, (*quad)[i].y);
    cand.centre = centre;
    candidates.push_back(cand);
  }
  return candidates;
}

}  // namespace parapick::vision::detail
