#include "lib/vision/detector.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace parapick::vision {

using Eigen::Vector2d;

std::string_view to_string(DetectionMethod m) { return m == DetectionMethod::paper ? "paper" : "subpixel"; }

std::string_view to_string(DetectionFailure f) {
  switch (f) {
    case DetectionFailure::none: return "none";
    case DetectionFailure::no_marker: return "no_marker";
    case DetectionFailure::ambiguous: return "ambiguous";
    case DetectionFailure::touching_border: return "touching_border";
    case DetectionFailure::too_small: return "too_small";
    case DetectionFailure::not_a_parallelogram: return "not_a_parallelogram";
  }
  return "?";
}

namespace {

// A scalar view of the frame in which the marker is bright and the background dark, linear in how
// much of a pixel the marker covers, so that the area rule below holds. Two forms:
//
// Colour: the channels decoded through the camera's response (`linear`, 256 entries), then
// weighted along the marker's colour difference in linear light, s = w . lin(bgr).
//
// Luma: webcams send chroma at half resolution (MJPG 4:2:0, YUYV 4:2:2), blurred and coarsely
// quantised in encoded values, so the decoded colour of an edge pixel mixes its neighbours'
// non-linearly: at MJPG 85 the chroma alone gave corners 0.14 px RMS of error and depth a -0.18 mm
// bias, the luma's own compression 0.018 px (bench/RESULTS.md, "Camera response"). Luma is sent at
// full resolution, and Y' = 0.299 R' + 0.587 G' + 0.114 B' of the decoded frame is the luma the
// camera sent, up to the decoder's rounding and clipping (the chroma terms cancel). It is not
// linear in coverage itself; but an edge
// pixel's light is lin_out + c (lin_in - lin_out) per channel, so Y'(c) is known from the two sides'
// colours, and a table inverts it: c from Y', per candidate.
class ContrastChannel {
 public:
  static ContrastChannel colour(const cv::Vec3f& weights, const std::array<float, 256>& linear) {
    ContrastChannel ch;
    for (std::size_t i = 0; i < 256; ++i)
      ch.blue_[i] = weights[0] * linear[i], ch.green_[i] = weights[1] * linear[i], ch.red_[i] = weights[2] * linear[i];
    return ch;
  }
  // The luma form for an edge between `lin_in` and `lin_out` (BGR, linear light); the output is
  // c * `contrast`, c = 0 outside and 1 inside. nullopt when the two sides' lumas differ by less
  // than `min_step` (encoded levels) or not monotonically in c: then only the colour form sees the
  // edge well (a saturated colour of about the background's brightness, say).
  static std::optional<ContrastChannel> luma(const cv::Vec3f& lin_in, const cv::Vec3f& lin_out, const Response& response,
                                             double contrast, double min_step) {
    constexpr std::array<double, 3> w = {0.114, 0.587, 0.299};  // BT.601, as JPEG and YUYV
    // Y' over c in [-0.5, 1.5]: profiles' ends carry noise beyond the two sides' means.
    constexpr int n = 801;
    std::array<double, n> c{}, y{};
    for (int i = 0; i < n; ++i) {
      c[i] = -0.5 + 2.0 * i / (n - 1);
      double v = 0;
      for (int k = 0; k < 3; ++k) v += w[k] * response.to_encoded(lin_out[k] + c[i] * (lin_in[k] - lin_out[k]));
      y[i] = v;
    }
    const int i0 = n / 4, i1 = 3 * n / 4;  // c = 0 and c = 1
    const double sign = y[i1] >= y[i0] ? 1.0 : -1.0;
    if (sign * (y[i1] - y[i0]) < min_step) return std::nullopt;
    // The monotone stretch around [0, 1]; beyond it (a channel clipped at 0 or 255) c is held.
    int lo = i0, hi = i1;
    for (int i = i0; i < i1; ++i)
      if (sign * (y[i + 1] - y[i]) <= 0) return std::nullopt;
    while (lo > 0 && sign * (y[lo] - y[lo - 1]) > 0) --lo;
    while (hi < n - 1 && sign * (y[hi + 1] - y[hi]) > 0) ++hi;
    ContrastChannel ch;
    ch.luma_ = true;
    for (std::size_t i = 0; i < 256; ++i)
      ch.blue_[i] = static_cast<float>(w[0] * i), ch.green_[i] = static_cast<float>(w[1] * i), ch.red_[i] = static_cast<float>(w[2] * i);
    int j = sign > 0 ? lo : hi;  // walks Y' upwards
    for (std::size_t t = 0; t < ch.to_c_.size(); ++t) {
      const double target = static_cast<double>(t) / kStepsPerLevel;
      if (sign > 0) {
        while (j < hi && y[j + 1] <= target) ++j;
      } else {
        while (j > lo && y[j - 1] <= target) --j;
      }
      const int k = sign > 0 ? std::min(j + 1, hi) : std::max(j - 1, lo);
      double cc = c[j];
      if (k != j && (target - y[j]) * (y[k] - y[j]) > 0) cc += (c[k] - c[j]) * std::min(1.0, (target - y[j]) / (y[k] - y[j]));
      ch.to_c_[t] = static_cast<float>(cc * contrast);
    }
    return ch;
  }

  float at(const cv::Mat& img, int x, int y) const {
    const cv::Vec3b& p = img.ptr<cv::Vec3b>(y)[x];
    const float v = blue_[p[0]] + green_[p[1]] + red_[p[2]];
    if (!luma_) return v;
    const float f = std::clamp(v * static_cast<float>(kStepsPerLevel), 0.0f, static_cast<float>(to_c_.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(f), to_c_.size() - 2);
    const float t = f - static_cast<float>(i);
    return to_c_[i] + t * (to_c_[i + 1] - to_c_[i]);
  }
  // Bilinear, for the few samples that are not on the pixel grid (key check, colour means).
  float sample(const cv::Mat& img, double x, double y) const {
    const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, img.cols - 2);
    const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, img.rows - 2);
    const float fx = static_cast<float>(std::clamp(x - x0, 0.0, 1.0));
    const float fy = static_cast<float>(std::clamp(y - y0, 0.0, 1.0));
    const float a = at(img, x0, y0), b = at(img, x0 + 1, y0);
    const float c = at(img, x0, y0 + 1), d = at(img, x0 + 1, y0 + 1);
    return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  }

 private:
  ContrastChannel() = default;
  static constexpr int kStepsPerLevel = 4;  // the luma table's resolution, per encoded grey level
  // Per channel, the weight times the (decoded, for colour) level of each 8-bit value.
  std::array<float, 256> blue_{}, green_{}, red_{};
  bool luma_ = false;
  std::array<float, 255 * kStepsPerLevel + 1> to_c_{};  // luma form: c * contrast per Y' step
};

const cv::Vec3b& bgr_at(const cv::Mat& img, const Vector2d& p) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, img.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, img.rows - 1);
  return img.ptr<cv::Vec3b>(y)[x];
}
cv::Vec3f encoded(const cv::Vec3b& v) { return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])}; }
cv::Vec3f decoded(const cv::Vec3b& v, const float* linear) { return {linear[v[0]], linear[v[1]], linear[v[2]]}; }

struct Line {  // n . p = c, |n| = 1, in undistorted pixels
  Vector2d n{0, 1};
  double c = 0;
  double rms = 0;
  int count = 0;
};

// Total-least-squares line with two rounds of rejecting points far from the fit (a bite out of a
// side, a speck on the edge).
std::optional<Line> fit_line(std::vector<Vector2d> pts, int min_points) {
  Line line;
  for (int round = 0; round < 3; ++round) {
    if (static_cast<int>(pts.size()) < min_points) return std::nullopt;
    Vector2d mean = Vector2d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    line.n = es.eigenvectors().col(0);  // smallest eigenvalue: the normal
    line.c = line.n.dot(mean);
    std::vector<double> res(pts.size());
    double ss = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      res[i] = line.n.dot(pts[i]) - line.c;
      ss += res[i] * res[i];
    }
    line.rms = std::sqrt(ss / static_cast<double>(pts.size()));
    line.count = static_cast<int>(pts.size());
    if (round == 2) break;
    std::vector<double> absres(res.size());
    for (std::size_t i = 0; i < res.size(); ++i) absres[i] = std::abs(res[i]);
    std::nth_element(absres.begin(), absres.begin() + absres.size() / 2, absres.end());
    const double limit = std::max(3.0 * 1.4826 * absres[absres.size() / 2], 0.25);
    std::vector<Vector2d> kept;
    kept.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (std::abs(res[i]) <= limit) kept.push_back(pts[i]);
    if (kept.size() == pts.size()) break;
    pts.swap(kept);
  }
  return line;
}

std::optional<Vector2d> intersect(const Line& a, const Line& b) {
  const double det = a.n.x() * b.n.y() - a.n.y() * b.n.x();
  if (std::abs(det) < 1e-9) return std::nullopt;
  return Vector2d((a.c * b.n.y() - b.c * a.n.y()) / det, (a.n.x() * b.c - b.n.x() * a.c) / det);
}

struct SideSamples {
  std::vector<Vector2d> raw_points;
  std::vector<float> rise_px;  // per profile: samples strictly between 10 % and 90 % of the step
  // The edge's blur as a Gaussian sigma along the profile, from the median rise (a Gaussian edge
  // rises from 10 % to 90 % over 2.563 sigma); 0 when there were no profiles.
  double sigma_px() {
    if (rise_px.empty()) return 0.0;
    std::nth_element(rise_px.begin(), rise_px.begin() + rise_px.size() / 2, rise_px.end());
    return rise_px[rise_px.size() / 2] / 2.563;
  }
};

// Locates the edge at every pixel column (or row) along `curve` — the expected edge in raw pixels,
// a polyline from corner a to corner b that follows the lens — skipping `skip_a_px` and
// `skip_b_px` at the ends so that no profile reaches another side. The marker lies on the side of
// `inside`. Each profile spans 2*half+1 pixels across the edge; because every pixel holds the
// area-weighted mix of marker and background, the sum of the normalised profile is the distance
// from the profile's inner end to the edge: exact, for any blur, as long as the profile's two ends
// are pure marker and pure background.
SideSamples sample_side(const cv::Mat& img, const ContrastChannel& ch, const std::vector<Vector2d>& curve,
                        const Vector2d& inside, int half, double skip_a_px, double skip_b_px, double min_step) {
  SideSamples out;
  const Vector2d a = curve.front();
  const Vector2d b = curve.back();
  const Vector2d d = b - a;
  const bool horizontal = std::abs(d.x()) >= std::abs(d.y());
  const int along = horizontal ? 0 : 1;
  const int across = 1 - along;
  const double per_px = std::abs(d[along]) / d.norm();  // along-axis length per px of side
  const double dir = d[along] >= 0 ? 1.0 : -1.0;
  const double start = a[along] + dir * skip_a_px * per_px;
  const double stop = b[along] - dir * skip_b_px * per_px;
  const double lo = std::min(start, stop), hi = std::max(start, stop);
  if ((stop - start) * dir <= 0) return out;
  const bool inside_positive = (inside - (a + b) / 2.0)[across] > 0;
  const int limit_along = horizontal ? img.cols : img.rows;
  const int limit_across = horizontal ? img.rows : img.cols;
  const int n = 2 * half + 1;
  std::vector<float> prof(static_cast<std::size_t>(n));
  std::size_t seg = 0;
  out.raw_points.reserve(static_cast<std::size_t>(hi - lo + 1));
  // Walk in the direction of the curve so the segment search only moves forward.
  const int k0 = dir > 0 ? static_cast<int>(std::ceil(lo)) : static_cast<int>(std::floor(hi));
  const int k1 = dir > 0 ? static_cast<int>(std::floor(hi)) : static_cast<int>(std::ceil(lo));
  const int step_k = dir > 0 ? 1 : -1;
  for (int k = k0; dir > 0 ? k <= k1 : k >= k1; k += step_k) {
    if (k < 0 || k >= limit_along) continue;
    while (seg + 2 < curve.size() && (curve[seg + 1][along] - k) * dir < 0) ++seg;
    const Vector2d& p = curve[seg];
    const Vector2d& q = curve[seg + 1];
    const double span = q[along] - p[along];
    const double t = std::abs(span) > 1e-12 ? (k - p[along]) / span : 0.0;
    const double expected = p[across] + t * (q[across] - p[across]);
    const int c = static_cast<int>(std::lround(expected));
    const int first = c - half;
    const int last = c + half;
    if (first < 0 || last >= limit_across) continue;
    for (int j = first; j <= last; ++j) prof[j - first] = horizontal ? ch.at(img, k, j) : ch.at(img, j, k);
    const float end_lo = 0.5f * (prof[0] + prof[1]);
    const float end_hi = 0.5f * (prof[n - 1] + prof[n - 2]);
    const float in_level = inside_positive ? end_hi : end_lo;
    const float out_level = inside_positive ? end_lo : end_hi;
    const float step = in_level - out_level;
    if (step < min_step) continue;  // hidden edge, or a profile not across this edge
    float sum = 0;
    int rising = 0;
    const float inv = 1.0f / step;
    for (float v : prof) {
      const float f = (v - out_level) * inv;
      sum += f;
      rising += (f > 0.1f && f < 0.9f) ? 1 : 0;
    }
    out.rise_px.push_back(static_cast<float>(rising));
    const double edge = inside_positive ? (last + 0.5) - sum : (first - 0.5) + sum;
    Vector2d e;
    e[along] = k;
    e[across] = edge;
    out.raw_points.push_back(e);
  }
  return out;
}

// Interior angle at corner i of a quadrilateral, radians.
double corner_angle(const Corners& q, int i) {
  const Vector2d u = (q[(i + 3) % 4] - q[i]).normalized();
  const Vector2d v = (q[(i + 1) % 4] - q[i]).normalized();
  return std::acos(std::clamp(u.dot(v), -1.0, 1.0));
}

struct Candidate {
  Corners coarse;  // raw px, clockwise on screen
  Vector2d centre;
};

double signed_area(const std::vector<cv::Point2f>& q) {
  double a = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto& p = q[i];
    const auto& r = q[(i + 1) % q.size()];
    a += p.x * r.y - r.x * p.y;
  }
  return a / 2;
}

// The pixels of the marker's appearance: 255 on the marker, 0 elsewhere. `min_contrast` (grey
// levels) keeps an Otsu split of a frame without a marker empty.
cv::Mat appearance_mask(const cv::Mat& img, const MarkerSpec& spec, double min_contrast) {
  const int sw = img.cols, sh = img.rows;
  cv::Mat mask;
  if (spec.appearance == Appearance::colour_range) {
    // The HSV test in integers on BGR: most pixels are the grey table and fail on saturation before
    // any hue is computed.
    const auto& cr = spec.colour;
    const int v_lo = static_cast<int>(std::ceil(cr.value_lo * 255)), v_hi = static_cast<int>(std::floor(cr.value_hi * 255));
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
        if (mx < v_lo || mx > v_hi || c * 255 < s_lo * mx || c * 255 > s_hi * mx || c == 0) continue;
        double h;
        if (mx == r) h = 60.0 * (g - b) / c;
        else if (mx == g) h = 120.0 + 60.0 * (b - r) / c;
        else h = 240.0 + 60.0 * (r - g) / c;
        if (h < 0) h += 360.0;
        const bool in = wraps ? (h >= cr.hue_lo_deg || h <= cr.hue_hi_deg) : (h >= cr.hue_lo_deg && h <= cr.hue_hi_deg);
        m[i] = in ? 255 : 0;
      }
    }
  } else {
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    const int type = spec.appearance == Appearance::dark_on_light ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY;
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
        t = cv::threshold(cv::Mat(values).reshape(1, 1), sub, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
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

// Step 3 and the checks after it, the same for both methods: which corner is p1, among the
// orderings whose homography is a rigid view of the spec. `und` are the corners undistorted,
// `raw` in the frame. `marker_level(p)` is about 1 on the marker and 0 on the background at raw
// pixel p (for the key). The detection, or nullopt with `why` set (but for its centre).
std::optional<MarkerDetection> order_and_check(const Corners& raw, const Corners& und, const MarkerSpec& spec,
                                               const DetectionHints& hints, const CameraModel& camera,
                                               const DetectorOptions& options,
                                               const std::function<double(const Vector2d&)>& marker_level, Rejection& why) {
  const Eigen::Matrix3d intrinsic = camera.intrinsic_matrix();
  auto reject = [&](DetectionFailure reason, std::string detail) {
    why.reason = reason;
    why.detail = std::move(detail);
    return std::nullopt;
  };
  if (image_area_px2(und) <= 0) return reject(DetectionFailure::not_a_parallelogram, "refined corners fold over");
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
                  fmt::format("the quadrilateral is not a view of marker '{}' (shape residual {:.3f}, allowed {:.3f})", spec.name,
                              best_residual, options.max_shape_residual));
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
    for (const auto& o : valid) scores.emplace_back(std::abs(at[o.shift] - ground), o.shift);
    std::sort(scores.rbegin(), scores.rend());
    const double best = scores[0].first;
    const double second = scores.size() > 1 ? scores[1].first : 0.0;
    chosen = scores[0].second;
    if (best < 0.5 || second > 0.35)
      return reject(DetectionFailure::ambiguous,
                    fmt::format("orientation key not seen clearly in the content (best {:.2f}, next {:.2f}): is content "
                                "printed where the key would be in another orientation?",
                                best, second));
  } else if (spec.key) {
    // The key is a disc of background inside the marker: the right ordering finds background there.
    std::vector<std::pair<double, int>> scores;  // (score, shift)
    for (const auto& o : valid) {
      Corners c;
      for (int i = 0; i < 4; ++i) c[i] = und[(i + o.shift) % 4];
      const Eigen::Matrix3d h = homography_from_corners(spec.corners_mm, c);
      // Against the level at the marker's centre: ~1 where the key is, ~0 on plain marker.
      scores.emplace_back(marker_level(camera.distort((h * Eigen::Vector3d(0, 0, 1)).hnormalized())) - level_at_key(o.shift),
                          o.shift);
    }
    std::sort(scores.rbegin(), scores.rend());
    const double best = scores[0].first;
    const double second = scores.size() > 1 ? scores[1].first : -1.0;
    chosen = scores[0].second;
    if (best < 0.5 || second > 0.35)
      return reject(DetectionFailure::ambiguous,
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
      const Vector2d p1 = und[o.shift];
      const Vector2d p2 = und[(o.shift + 1) % 4];
      const double e5 = geometry::wrap_angle(std::atan2(p2.y() - p1.y(), p2.x() - p1.x()) - hints.goal_angle_rad);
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
  det.quality.shape_residual = shape_residual(homography_from_corners(spec.corners_mm, cu), intrinsic);
  det.quality.parallelism_px = std::max(std::abs(cu[0].x() - cu[1].x() + cu[2].x() - cu[3].x()),
                                        std::abs(cu[0].y() - cu[1].y() + cu[2].y() - cu[3].y()));
  const Vector2d mean = (cu[0] + cu[1] + cu[2] + cu[3]) / 4.0;
  det.centre_offset_px = (mean - Vector2d(camera.u0, camera.v0)).norm();
  if (det.quality.area_px2 < options.min_area_px2)
    return reject(DetectionFailure::too_small, fmt::format("area {:.0f} px^2, smaller than the minimum {:.0f} px^2",
                                                           det.quality.area_px2, options.min_area_px2));
  return det;
}

// Ranks the accepted markers (nearest the principal point first) and names the outcome.
void rank(DetectionResult& result, const MarkerSpec& spec, const CameraModel& camera, const DetectorOptions& options) {
  std::sort(result.markers.begin(), result.markers.end(),
            [](const MarkerDetection& a, const MarkerDetection& b) { return a.centre_offset_px < b.centre_offset_px; });
  if (result.markers.empty()) {
    if (result.rejected.empty()) {
      result.failure = DetectionFailure::no_marker;
      result.detail = fmt::format("no blob of marker '{}''s appearance in view", spec.name);
    } else {
      // Report the most telling rejection: the one nearest the principal point.
      const Vector2d pp(camera.u0, camera.v0);
      const auto it = std::min_element(result.rejected.begin(), result.rejected.end(), [&](const Rejection& a, const Rejection& b) {
        return (a.centre_px - pp).norm() < (b.centre_px - pp).norm();
      });
      result.failure = it->reason;
      result.detail = it->detail;
    }
  } else if (result.markers.size() > 1 &&
             result.markers[1].centre_offset_px - result.markers[0].centre_offset_px < options.ambiguity_margin_px) {
    result.failure = DetectionFailure::ambiguous;
    result.detail = fmt::format("{} markers '{}' in view, the two nearest the centre within {:.0f} px of each other",
                                result.markers.size(), spec.name, options.ambiguity_margin_px);
  } else {
    result.failure = DetectionFailure::none;
  }
}

}  // namespace

Detector::Detector(CameraModel camera, DetectorOptions options)
    : camera_(std::move(camera)), options_(options), linear_(camera_.response.linear_table()) {
  const auto problems = camera_.problems();
  if (!problems.empty()) throw std::invalid_argument("camera: " + problems.front());
  if (options_.decimation < 1 || options_.decimation > 8)
    throw std::invalid_argument(fmt::format("detector.decimation: {} is not allowed: 1 to 8", options_.decimation));
  if (options_.edge_half_window_px != 0 && (options_.edge_half_window_px < 2 || options_.edge_half_window_px > 30))
    throw std::invalid_argument(
        fmt::format("detector.edge_half_window_px: {} is not allowed: 0 (auto) or 2 to 30", options_.edge_half_window_px));
}

DetectionResult Detector::detect(const cv::Mat& bgr, const MarkerSpec& spec, const DetectionHints& hints) const {
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument("frame: expected an 8-bit 3-channel BGR image");
  if (bgr.cols != camera_.width_px || bgr.rows != camera_.height_px)
    throw std::invalid_argument(fmt::format("frame: {}x{} px does not match the camera's {}x{} px",
                                            bgr.cols, bgr.rows, camera_.width_px, camera_.height_px));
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

DetectionResult Detector::detect_paper_in(const cv::Mat& bgr, const MarkerSpec& spec, const DetectionHints& hints,
                                          const cv::Rect& roi) const {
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
  const cv::Mat mask = appearance_mask(view, spec, options_.min_contrast);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const auto level = [&](const Vector2d& p) {
    const int x = static_cast<int>(std::lround(p.x())) - roi.x, y = static_cast<int>(std::lround(p.y())) - roi.y;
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
                                (at_right && roi.x + roi.width >= bgr.cols) || (at_bottom && roi.y + roi.height >= bgr.rows);
      if (image_border) result.rejected.push_back({DetectionFailure::touching_border, "the blob reaches the image border", centre});
      continue;  // else cut by the region hint: the whole frame is searched next
    }
    std::vector<cv::Point> approx;
    cv::approxPolyDP(contour, approx, 0.02 * cv::arcLength(contour, true), true);
    if (approx.size() != 4 || !cv::isContourConvex(approx)) {
      result.rejected.push_back({DetectionFailure::not_a_parallelogram,
                                 fmt::format("the blob's polygon has {} vertices, not a convex 4", approx.size()), centre});
      continue;
    }
    Corners raw, und;
    for (int i = 0; i < 4; ++i) raw[i] = Vector2d(roi.x + approx[i].x, roi.y + approx[i].y);
    if (image_area_px2(raw) < 0) std::swap(raw[1], raw[3]);  // clockwise on screen, as the spec's order
    bool inside = true;
    for (int i = 0; i < 4; ++i) {
      inside = inside && camera_.contains(raw[i], options_.border_margin_px);
      const Vector2d n = camera_.undistort_to_normalised(raw[i]);
      und[i] = Vector2d(camera_.ku * n.x() + camera_.gamma * n.y() + camera_.u0, camera_.kv * n.y() + camera_.v0);
    }
    if (!inside) {
      result.rejected.push_back({DetectionFailure::touching_border, "a corner lies on or beyond the image border", centre});
      continue;
    }
    Rejection why_not;
    auto det = order_and_check(raw, und, spec, hints, camera_, paper_options, level, why_not);
    if (!det) {
      why_not.centre_px = centre;
      result.rejected.push_back(std::move(why_not));
      continue;
    }
    result.markers.push_back(*det);
  }
  rank(result, spec, camera_, options_);
  return result;
}

DetectionResult Detector::detect_in(const cv::Mat& bgr, const MarkerSpec& spec, const DetectionHints& hints,
                                    const cv::Rect& roi) const {
  if (options_.method == DetectionMethod::paper) return detect_paper_in(bgr, spec, hints, roi);
  DetectionResult result;
  const int dec = options_.decimation;
  const int sw = roi.width / dec;
  const int sh = roi.height / dec;
  if (sw < 4 || sh < 4) {
    result.detail = "search region too small";
    return result;
  }
  // 1. Coarse: one pixel from the centre of each dec x dec cell. Noise on single pixels is removed
  // below by opening the mask; the fine stage works at full resolution anyway.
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

  cv::Mat mask = appearance_mask(small, spec, options_.min_contrast);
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
    result.rejected.push_back({why, std::move(detail), c});
  };
  for (const auto& contour : contours) {
    const double area = cv::contourArea(contour) * cell_area;
    // Specks (noise, texture) are not candidates, nor worth a "too small".
    if (area < std::max(4.0 * cell_area, options_.min_area_px2 / 4.0)) continue;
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
    if (area < options_.min_area_px2) {
      reject(DetectionFailure::too_small,
             fmt::format("area {:.0f} px^2, smaller than the minimum {:.0f} px^2", area, options_.min_area_px2),
             centre);
      continue;
    }
    std::vector<cv::Point> hull;
    cv::convexHull(contour, hull);
    const double hull_area = cv::contourArea(hull) * cell_area;
    const double solidity = hull_area > 0 ? area / hull_area : 0;
    if (solidity < options_.min_solidity) {
      reject(DetectionFailure::not_a_parallelogram,
             fmt::format("blob is not convex (solidity {:.2f}, minimum {:.2f}): partly hidden?", solidity,
                         options_.min_solidity),
             centre);
      continue;
    }
    std::vector<cv::Point2f> quad;
    const double perimeter = cv::arcLength(hull, true);
    for (double eps : {0.04, 0.06, 0.025, 0.08}) {
      std::vector<cv::Point> approx;
      cv::approxPolyDP(hull, approx, eps * perimeter, true);
      if (approx.size() == 4) {
        for (const auto& p : approx) quad.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
        break;
      }
    }
    if (quad.size() != 4) {
      reject(DetectionFailure::not_a_parallelogram, "blob is not a quadrilateral", centre);
      continue;
    }
    if (signed_area(quad) < 0) std::reverse(quad.begin(), quad.end());
    Candidate cand;
    for (int i = 0; i < 4; ++i) cand.coarse[i] = to_full(quad[i].x, quad[i].y);
    cand.centre = centre;
    candidates.push_back(cand);
  }

  // 2. Fine: sub-pixel lines per side.
  for (const auto& cand : candidates) {
    // The contrast channel from colours just inside and just outside each side's middle half.
    cv::Vec3f in_sum(0, 0, 0), out_sum(0, 0, 0), in_lin(0, 0, 0), out_lin(0, 0, 0);
    int samples = 0;
    const Vector2d centre = (cand.coarse[0] + cand.coarse[1] + cand.coarse[2] + cand.coarse[3]) / 4.0;
    // A bordered marker is measured within its band only: the band's width in pixels across each
    // side, from the candidate's distance to the opposite side (so a steep view's foreshortened
    // sides get their own, thinner band) over the spec's width between opposite sides. 0.9 of it
    // leaves room for the perspective, which makes the farther part of a side thinner still.
    std::array<double, 4> band_px;
    band_px.fill(std::numeric_limits<double>::infinity());
    if (spec.border_mm > 0) {
      const auto& pm = spec.corners_mm;
      // Which image side is which spec side is not known yet (a steep view can make the longer
      // side look the shorter): the wider of the spec's two widths gives the thinner band, safe
      // for either.
      const double area = std::abs(spec.area_mm2());
      const double width_mm = std::max(area / (pm[1] - pm[0]).norm(), area / (pm[2] - pm[1]).norm());
      for (int s = 0; s < 4; ++s) {
        const Vector2d a = cand.coarse[s], b = cand.coarse[(s + 1) % 4];
        const Vector2d m = 0.5 * (cand.coarse[(s + 2) % 4] + cand.coarse[(s + 3) % 4]);
        const Vector2d d = (b - a).normalized();
        const double across_px = std::abs(d.x() * (m - a).y() - d.y() * (m - a).x());
        band_px[s] = 0.9 * spec.border_mm * across_px / width_mm;
      }
    }
    std::array<int, 4> band_half;
    for (int s = 0; s < 4; ++s)
      band_half[s] = std::isfinite(band_px[s]) ? static_cast<int>(std::floor(band_px[s])) - dec - 1 : 1 << 20;
    if (const int thinnest = static_cast<int>(std::min_element(band_half.begin(), band_half.end()) - band_half.begin());
        band_half[thinnest] < 2) {
      reject(DetectionFailure::too_small,
             fmt::format("the border is {:.1f} px wide here, too thin to measure (at least {:.1f} px): come nearer, or "
                         "print a wider band",
                         band_px[thinnest] / 0.9, (dec + 3) / 0.9),
             cand.centre);
      continue;
    }
    for (int s = 0; s < 4; ++s) {
      const Vector2d a = cand.coarse[s];
      const Vector2d b = cand.coarse[(s + 1) % 4];
      Vector2d nrm(-(b - a).y(), (b - a).x());
      nrm.normalize();
      if (nrm.dot(centre - a) < 0) nrm = -nrm;
      const double probe = std::min(2.0 * dec + 3.0, 0.5 * band_px[s]);
      for (int k = 1; k <= 7; ++k) {
        const Vector2d p = a + (b - a) * (0.25 + 0.5 * k / 8.0);
        const cv::Vec3b& in = bgr_at(bgr, p + probe * nrm);
        const cv::Vec3b& out = bgr_at(bgr, p - probe * nrm);
        in_sum += encoded(in), out_sum += encoded(out);
        in_lin += decoded(in, linear_.data()), out_lin += decoded(out, linear_.data());
        ++samples;
      }
    }
    const cv::Vec3f diff = (in_sum - out_sum) / static_cast<float>(samples);
    const double contrast = cv::norm(diff);
    if (contrast < options_.min_contrast) {
      reject(DetectionFailure::not_a_parallelogram,
             fmt::format("edge contrast {:.1f} grey levels, below the minimum {:.1f}", contrast, options_.min_contrast),
             cand.centre);
      continue;
    }
    // The threshold above is on encoded levels (as the job's colours are); the edges are measured
    // in linear light, along the colour difference there.
    const cv::Vec3f lin_diff = (in_lin - out_lin) / static_cast<float>(samples);
    const double lin_contrast = std::max(cv::norm(lin_diff), 1e-6);
    std::optional<ContrastChannel> luma;
    if (options_.edge_channel == EdgeChannel::luma)
      luma = ContrastChannel::luma(in_lin / static_cast<float>(samples), out_lin / static_cast<float>(samples), camera_.response,
                                   lin_contrast, std::max(0.5 * options_.min_contrast, 0.15 * contrast));
    const ContrastChannel ch = luma ? *luma : ContrastChannel::colour(lin_diff / static_cast<float>(lin_contrast), linear_);
    const double edge_contrast = lin_contrast;

    Corners raw = cand.coarse;
    Corners und_corners;
    std::array<Line, 4> lines;
    bool ok = true;
    std::string why;
    constexpr int kPasses = 2;  // coarse lines, then one fine pass along the lens-curved edge
    std::array<int, 4> coarse_half;
    for (int s = 0; s < 4; ++s) coarse_half[s] = std::min(2 * dec + 3, band_half[s]);
    // The fine profile spans the blurred edge and then some: fixed by the options, or measured per
    // side in the coarse pass (so a soft lens or a slanted edge gets a longer profile).
    std::array<int, 4> fine_half;
    for (int s = 0; s < 4; ++s)
      fine_half[s] = std::min(options_.edge_half_window_px > 0 ? options_.edge_half_window_px : 5,
                              std::isfinite(band_px[s]) ? std::max(2, static_cast<int>(std::floor(band_px[s])) - 2) : 1 << 20);
    for (int pass = 0; pass < kPasses && ok; ++pass) {
      const double corner_error = pass == 0 ? dec : 1.0;
      // A profile near a corner must not reach the adjacent side: the sharper the corner, the more
      // to skip. Profiles run along pixel columns or rows, so count their full length.
      std::array<double, 4> skip;
      for (int i = 0; i < 4; ++i) {
        const double ang = std::min(corner_angle(raw, i), std::numbers::pi / 2);
        const int half_here = pass == 0 ? std::max(coarse_half[i], coarse_half[(i + 3) % 4]) : std::max(fine_half[i], fine_half[(i + 3) % 4]);
        skip[i] = half_here * (0.5 + 1.0 / std::tan(std::max(ang, 0.2))) + corner_error + 1.0;
      }
      std::array<Line, 4> new_lines;
      for (int s = 0; s < 4 && ok; ++s) {
        const int e = (s + 1) % 4;
        const double len = (raw[e] - raw[s]).norm();
        std::vector<Vector2d> curve;
        if (pass == 0 || !camera_.has_distortion()) {
          curve = {raw[s], raw[e]};
        } else {
          // Follow the lens-curved edge: the last pass's straight line, distorted.
          for (int k = 0; k <= 16; ++k) curve.push_back(camera_.distort(und_corners[s] + (und_corners[e] - und_corners[s]) * (k / 16.0)));
        }
        const int half = pass == 0 ? coarse_half[s] : fine_half[s];
        SideSamples ss = sample_side(bgr, ch, curve, centre, half, skip[s], skip[e], 0.5 * edge_contrast);
        if (pass == 0 && options_.edge_half_window_px == 0)
          fine_half[s] = std::clamp(static_cast<int>(std::ceil(3.0 * ss.sigma_px() + 2.0)), std::min(3, coarse_half[s]), coarse_half[s]);
        std::vector<Vector2d> und;
        und.reserve(ss.raw_points.size());
        // Neighbouring edge points are a pixel apart: each one's solution starts the next one's.
        Vector2d guess(0, 0);
        bool have_guess = false;
        for (const auto& p : ss.raw_points) {
          const Vector2d n = have_guess ? camera_.undistort_to_normalised(p, guess) : camera_.undistort_to_normalised(p);
          guess = n;
          have_guess = true;
          und.emplace_back(camera_.ku * n.x() + camera_.gamma * n.y() + camera_.u0, camera_.kv * n.y() + camera_.v0);
        }
        const int min_points = std::max(6, static_cast<int>(0.1 * len));
        const auto line = fit_line(std::move(und), min_points);
        if (!line) {
          ok = false;
          why = fmt::format("side p{}-p{} has too few clean edge points", s + 1, e + 1);
        } else if (line->rms > options_.max_line_rms_px) {
          ok = false;
          why = fmt::format("side p{}-p{} is not straight (RMS {:.2f} px, allowed {:.2f} px)", s + 1, e + 1, line->rms,
                            options_.max_line_rms_px);
        } else {
          new_lines[s] = *line;
        }
      }
      if (!ok) break;
      lines = new_lines;
      for (int i = 0; i < 4 && ok; ++i) {
        const auto p = intersect(lines[(i + 3) % 4], lines[i]);
        if (!p) {
          ok = false;
          why = "adjacent sides are parallel";
        } else {
          und_corners[i] = *p;
        }
      }
      if (!ok) break;
      for (int i = 0; i < 4; ++i) raw[i] = camera_.distort(und_corners[i]);
    }
    if (!ok) {
      reject(DetectionFailure::not_a_parallelogram, why, cand.centre);
      continue;
    }
    bool inside = true;
    for (const auto& p : raw) inside = inside && camera_.contains(p, options_.border_margin_px);
    if (!inside) {
      reject(DetectionFailure::touching_border, "a corner lies on or beyond the image border", cand.centre);
      continue;
    }
    const auto level = [&](const Vector2d& p) { return ch.sample(bgr, p.x(), p.y()) / edge_contrast; };
    Rejection why_not;
    auto det = order_and_check(raw, und_corners, spec, hints, camera_, options_, level, why_not);
    if (!det) {
      why_not.centre_px = cand.centre;
      result.rejected.push_back(std::move(why_not));
      continue;
    }
    det->quality.edge_contrast = contrast;
    double ss = 0;
    int n = 0;
    for (const auto& l : lines) {
      ss += l.rms * l.rms * l.count;
      n += l.count;
    }
    det->quality.edge_points = n;
    det->quality.line_rms_px = n > 0 ? std::sqrt(ss / n) : 0;
    result.markers.push_back(*det);
  }
  rank(result, spec, camera_, options_);
  return result;
}

Corners mean_corners(const std::vector<MarkerDetection>& seen) {
  Corners mean{};
  for (auto& c : mean) c.setZero();
  for (const auto& d : seen)
    for (int i = 0; i < 4; ++i) mean[i] += d.corners_undistorted_px[i] / static_cast<double>(seen.size());
  return mean;
}

}  // namespace parapick::vision
