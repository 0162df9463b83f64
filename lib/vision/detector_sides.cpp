// Step 2 of the sub-pixel detector: each side's edge located at every pixel column (or row) along
// it by the area under its profile, the points undistorted and a straight line fitted to each
// side; the corners are the lines' intersections (detector_stages.hpp).
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "lib/vision/detector_stages.hpp"

namespace parapick::vision::detail {

using Eigen::Vector2d;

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
// linear in coverage itself; but an edge pixel's light is lin_out + c (lin_in - lin_out) per
// channel, so Y'(c) is known from the two sides' colours, and a table inverts it: c from Y', per
// candidate.
class ContrastChannel {
 public:
  static ContrastChannel colour(const cv::Vec3f& weights, const std::array<float, 256>& linear) {
    ContrastChannel ch;
    for (std::size_t i = 0; i < 256; ++i)
      ch.blue_[i] = weights[0] * linear[i], ch.green_[i] = weights[1] * linear[i],
      ch.red_[i] = weights[2] * linear[i];
    return ch;
  }
  // The luma form for an edge between `lin_in` and `lin_out` (BGR, linear light); the output is
  // c * `contrast`, c = 0 outside and 1 inside. nullopt when the two sides' lumas differ by less
  // than `min_step` (encoded levels) or not monotonically in c: then only the colour form sees the
  // edge well (a saturated colour of about the background's brightness, say).
  static std::optional<ContrastChannel> luma(const cv::Vec3f& lin_in, const cv::Vec3f& lin_out,
                                             const Response& response, double contrast,
                                             double min_step) {
    constexpr std::array<double, 3> w = {0.114, 0.587, 0.299};  // BT.601, as JPEG and YUYV
    // Y' over c in [-0.5, 1.5]: profiles' ends carry noise beyond the two sides' means.
    constexpr int n = 801;
    std::array<double, n> c{}, y{};
    for (int i = 0; i < n; ++i) {
      c[i] = -0.5 + 2.0 * i / (n - 1);
      double v = 0;
      for (int k = 0; k < 3; ++k)
        v += w[k] * response.to_encoded(lin_out[k] + c[i] * (lin_in[k] - lin_out[k]));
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
    for (std::size_t i = 0; i < 256; ++i) {
      ch.blue_[i] = static_cast<float>(w[0] * i);
      ch.green_[i] = static_cast<float>(w[1] * i);
      ch.red_[i] = static_cast<float>(w[2] * i);
    }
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
      if (k != j && (target - y[j]) * (y[k] - y[j]) > 0)
        cc += (c[k] - c[j]) * std::min(1.0, (target - y[j]) / (y[k] - y[j]));
      ch.to_c_[t] = static_cast<float>(cc * contrast);
    }
    return ch;
  }

  float at(const cv::Mat& img, int x, int y) const {
    const cv::Vec3b& p = img.ptr<cv::Vec3b>(y)[x];
    const float v = blue_[p[0]] + green_[p[1]] + red_[p[2]];
    if (!luma_) return v;
    const float f = std::clamp(v * static_cast<float>(kStepsPerLevel), 0.0f,
                               static_cast<float>(to_c_.size() - 1));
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
cv::Vec3f encoded(const cv::Vec3b& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}
cv::Vec3f decoded(const cv::Vec3b& v, const float* linear) {
  return {linear[v[0]], linear[v[1]], linear[v[2]]};
}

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
SideSamples sample_side(const cv::Mat& img, const ContrastChannel& ch,
                        const std::vector<Vector2d>& curve, const Vector2d& inside, int half,
                        double skip_a_px, double skip_b_px, double min_step) {
  SideSamples out;
  const Vector2d& a = curve.front();
  const Vector2d& b = curve.back();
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
    for (int j = first; j <= last; ++j)
      prof[j - first] = horizontal ? ch.at(img, k, j) : ch.at(img, j, k);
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

// A bordered marker is measured within its band only: the band's width in pixels across each side,
// from the candidate's distance to the opposite side (so a steep view's foreshortened sides get
// their own, thinner band) over the spec's width between opposite sides. 0.9 of it leaves room
// for the perspective, which makes the farther part of a side thinner still. A solid marker has
// no band: its widths are infinite and its profiles unbounded by them.
struct Band {
  std::array<double, 4> px;  // across side s (corner s to s + 1), px
  std::array<int, 4> half;   // the longest profile half-length that stays in it; 1 << 20: no band
};

Band band_across_sides(const Corners& coarse, const MarkerSpec& spec, int dec) {
  Band band;
  band.px.fill(std::numeric_limits<double>::infinity());
  if (spec.border_mm > 0) {
    const auto& pm = spec.corners_mm;
    // Which image side is which spec side is not known yet (a steep view can make the longer
    // side look the shorter): the wider of the spec's two widths gives the thinner band, safe
    // for either.
    const double area = std::abs(spec.area_mm2());
    const double width_mm = std::max(area / (pm[1] - pm[0]).norm(), area / (pm[2] - pm[1]).norm());
    for (int s = 0; s < 4; ++s) {
      const Vector2d &a = coarse[s], &b = coarse[(s + 1) % 4];
      const Vector2d m = 0.5 * (coarse[(s + 2) % 4] + coarse[(s + 3) % 4]);
      const Vector2d d = (b - a).normalized();
      const double across_px = std::abs(d.x() * (m - a).y() - d.y() * (m - a).x());
      band.px[s] = 0.9 * spec.border_mm * across_px / width_mm;
    }
  }
  for (int s = 0; s < 4; ++s)
    band.half[s] =
        std::isfinite(band.px[s]) ? static_cast<int>(std::floor(band.px[s])) - dec - 1 : 1 << 20;
  return band;
}

// The colours just inside and just outside each side's middle half, 7 places a side, summed both
// as sent (the job's colours and min_contrast are in encoded levels) and decoded to linear light
// (where the edges are measured). Probes stay within a bordered marker's band.
struct SideColours {
  cv::Vec3f in_sum = cv::Vec3f(0, 0, 0), out_sum = cv::Vec3f(0, 0, 0);
  cv::Vec3f in_lin = cv::Vec3f(0, 0, 0), out_lin = cv::Vec3f(0, 0, 0);
  int samples = 0;
};

SideColours side_colours(const cv::Mat& bgr, const Corners& coarse, const Vector2d& centre,
                         const Band& band, int dec, const std::array<float, 256>& linear) {
  SideColours sc;
  for (int s = 0; s < 4; ++s) {
    const Vector2d& a = coarse[s];
    const Vector2d& b = coarse[(s + 1) % 4];
    Vector2d nrm(-(b - a).y(), (b - a).x());
    nrm.normalize();
    if (nrm.dot(centre - a) < 0) nrm = -nrm;
    const double probe = std::min(2.0 * dec + 3.0, 0.5 * band.px[s]);
    for (int k = 1; k <= 7; ++k) {
      const Vector2d p = a + (b - a) * (0.25 + 0.5 * k / 8.0);
      const cv::Vec3b& in = bgr_at(bgr, p + probe * nrm);
      const cv::Vec3b& out = bgr_at(bgr, p - probe * nrm);
      sc.in_sum += encoded(in), sc.out_sum += encoded(out);
      sc.in_lin += decoded(in, linear.data()), sc.out_lin += decoded(out, linear.data());
      ++sc.samples;
    }
  }
  return sc;
}

// A profile near a corner must not reach the adjacent side: the sharper the corner, the more to
// skip. Profiles run along pixel columns or rows, so count their full length (`half` per side).
// `corner_error_px`: how far the corners `raw` may be from the true ones.
std::array<double, 4> corner_skips(const Corners& raw, const std::array<int, 4>& half,
                                   double corner_error_px) {
  std::array<double, 4> skip;
  for (int i = 0; i < 4; ++i) {
    const double ang = std::min(corner_angle(raw, i), std::numbers::pi / 2);
    const int half_here = std::max(half[i], half[(i + 3) % 4]);
    skip[i] = half_here * (0.5 + 1.0 / std::tan(std::max(ang, 0.2))) + corner_error_px + 1.0;
  }
  return skip;
}

// Edge points (raw px) to undistorted px. Neighbouring edge points are a pixel apart: each one's
// solution starts the next one's.
std::vector<Vector2d> undistort_points(const CameraModel& camera,
                                       const std::vector<Vector2d>& raw) {
  std::vector<Vector2d> und;
  und.reserve(raw.size());
  Vector2d guess(0, 0);
  bool have_guess = false;
  for (const auto& p : raw) {
    const Vector2d n =
        have_guess ? camera.undistort_to_normalised(p, guess) : camera.undistort_to_normalised(p);
    guess = n;
    have_guess = true;
    und.emplace_back(camera.ku * n.x() + camera.gamma * n.y() + camera.u0,
                     camera.kv * n.y() + camera.v0);
  }
  return und;
}

struct FittedSides {
  Corners raw;  // the lines' intersections, distorted into the frame
  Corners und;  // the lines' intersections
  std::array<Line, 4> lines;
};

// Two passes of one line per side: the coarse corners are good to a decimation cell only, so the
// first pass profiles the straight sides between them with long profiles; the second profiles the
// first pass's lines as the lens curves them, with profiles just long enough for the edge's blur.
// nullopt with `why` when a side is not a clean straight edge or two adjacent sides do not meet.
std::optional<FittedSides> fit_sides(const cv::Mat& bgr, const ContrastChannel& ch,
                                     const Corners& coarse, const Vector2d& centre,
                                     const Band& band, double edge_contrast,
                                     const CameraModel& camera, const DetectorOptions& options,
                                     std::string& why) {
  const int dec = options.decimation;
  FittedSides f;
  f.raw = coarse;
  constexpr int kPasses = 2;  // coarse lines, then one fine pass along the lens-curved edge
  std::array<int, 4> coarse_half;
  for (int s = 0; s < 4; ++s) coarse_half[s] = std::min(2 * dec + 3, band.half[s]);
  // The fine profile spans the blurred edge and then some: fixed by the options, or measured per
  // side in the coarse pass (so a soft lens or a slanted edge gets a longer profile).
  std::array<int, 4> fine_half;
  for (int s = 0; s < 4; ++s) {
    const int in_band = std::isfinite(band.px[s])
                            ? std::max(2, static_cast<int>(std::floor(band.px[s])) - 2)
                            : 1 << 20;
    fine_half[s] =
        std::min(options.edge_half_window_px > 0 ? options.edge_half_window_px : 5, in_band);
  }
  for (int pass = 0; pass < kPasses; ++pass) {
    const std::array<int, 4>& half = pass == 0 ? coarse_half : fine_half;
    const std::array<double, 4> skip = corner_skips(f.raw, half, pass == 0 ? dec : 1.0);
    std::array<Line, 4> new_lines;
    for (int s = 0; s < 4; ++s) {
      const int e = (s + 1) % 4;
      const double len = (f.raw[e] - f.raw[s]).norm();
      std::vector<Vector2d> curve;
      if (pass == 0 || !camera.has_distortion()) {
        curve = {f.raw[s], f.raw[e]};
      } else {
        // Follow the lens-curved edge: the last pass's straight line, distorted.
        for (int k = 0; k <= 16; ++k)
          curve.push_back(camera.distort(f.und[s] + (f.und[e] - f.und[s]) * (k / 16.0)));
      }
      SideSamples ss =
          sample_side(bgr, ch, curve, centre, half[s], skip[s], skip[e], 0.5 * edge_contrast);
      if (pass == 0 && options.edge_half_window_px == 0)
        fine_half[s] = std::clamp(static_cast<int>(std::ceil(3.0 * ss.sigma_px() + 2.0)),
                                  std::min(3, coarse_half[s]), coarse_half[s]);
      const int min_points = std::max(6, static_cast<int>(0.1 * len));
      const auto line = fit_line(undistort_points(camera, ss.raw_points), min_points);
      if (!line) {
        why = fmt::format("side p{}-p{} has too few clean edge points", s + 1, e + 1);
        return std::nullopt;
      }
      if (line->rms > options.max_line_rms_px) {
        why = fmt::format("side p{}-p{} is not straight (RMS {:.2f} px, allowed {:.2f} px)", s + 1,
                          e + 1, line->rms, options.max_line_rms_px);
        return std::nullopt;
      }
      new_lines[s] = *line;
    }
    f.lines = new_lines;
    for (int i = 0; i < 4; ++i) {
      const auto p = intersect(f.lines[(i + 3) % 4], f.lines[i]);
      if (!p) {
        why = "adjacent sides are parallel";
        return std::nullopt;
      }
      f.und[i] = *p;
    }
    for (int i = 0; i < 4; ++i) f.raw[i] = camera.distort(f.und[i]);
  }
  return f;
}

}  // namespace

std::optional<RefinedSides> refine_sides(const cv::Mat& bgr, const Candidate& cand,
                                         const MarkerSpec& spec, const CameraModel& camera,
                                         const std::array<float, 256>& linear,
                                         const DetectorOptions& options, Rejection& why) {
  auto reject = [&](DetectionFailure reason, std::string detail) {
    why = {reason, std::move(detail), cand.centre};
    return std::nullopt;
  };
  const int dec = options.decimation;
  const Vector2d centre = (cand.coarse[0] + cand.coarse[1] + cand.coarse[2] + cand.coarse[3]) / 4.0;
  const Band band = band_across_sides(cand.coarse, spec, dec);
  if (const int thinnest = static_cast<int>(std::min_element(band.half.begin(), band.half.end()) -
                                            band.half.begin());
      band.half[thinnest] < 2) {
    return reject(
        DetectionFailure::too_small,
        fmt::format(
            "the border is {:.1f} px wide here, too thin to measure (at least {:.1f} px): come "
            "nearer, or print a wider band",
            band.px[thinnest] / 0.9, (dec + 3) / 0.9));
  }
  // The contrast channel from colours just inside and just outside each side's middle half.
  const SideColours sc = side_colours(bgr, cand.coarse, centre, band, dec, linear);
  const cv::Vec3f diff = (sc.in_sum - sc.out_sum) / static_cast<float>(sc.samples);
  const double contrast = cv::norm(diff);
  if (contrast < options.min_contrast) {
    return reject(DetectionFailure::not_a_parallelogram,
                  fmt::format("edge contrast {:.1f} grey levels, below the minimum {:.1f}",
                              contrast, options.min_contrast));
  }
  // The threshold above is on encoded levels (as the job's colours are); the edges are measured
  // in linear light, along the colour difference there.
  const cv::Vec3f lin_diff = (sc.in_lin - sc.out_lin) / static_cast<float>(sc.samples);
  const double lin_contrast = std::max(cv::norm(lin_diff), 1e-6);
  std::optional<ContrastChannel> luma;
  if (options.edge_channel == EdgeChannel::luma)
    luma = ContrastChannel::luma(
        sc.in_lin / static_cast<float>(sc.samples), sc.out_lin / static_cast<float>(sc.samples),
        camera.response, lin_contrast, std::max(0.5 * options.min_contrast, 0.15 * contrast));
  const ContrastChannel ch =
      luma ? *luma : ContrastChannel::colour(lin_diff / static_cast<float>(lin_contrast), linear);
  const double edge_contrast = lin_contrast;

  std::string failure;
  const auto fitted =
      fit_sides(bgr, ch, cand.coarse, centre, band, edge_contrast, camera, options, failure);
  if (!fitted) return reject(DetectionFailure::not_a_parallelogram, std::move(failure));
  bool inside = true;
  for (const auto& p : fitted->raw) inside = inside && camera.contains(p, options.border_margin_px);
  if (!inside)
    return reject(DetectionFailure::touching_border, "a corner lies on or beyond the image border");

  RefinedSides out;
  out.raw_px = fitted->raw;
  out.undistorted_px = fitted->und;
  out.contrast = contrast;
  double ss = 0;
  int n = 0;
  for (const auto& l : fitted->lines) {
    ss += l.rms * l.rms * l.count;
    n += l.count;
  }
  out.edge_points = n;
  out.line_rms_px = n > 0 ? std::sqrt(ss / n) : 0;
  out.marker_level = [&bgr, ch, edge_contrast](const Vector2d& p) {
    return ch.sample(bgr, p.x(), p.y()) / edge_contrast;
  };
  return out;
}

}  // namespace parapick::vision::detail
