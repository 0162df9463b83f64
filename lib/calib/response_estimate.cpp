#include "lib/calib/response_estimate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace parapick::calib {

namespace {

constexpr double kStepPx = 0.25;     // along a profile
constexpr double kMinSquarePx = 16;  // smaller squares: the blur reaches across them
constexpr double kMinReachPx = 3;    // the plateaus must lie beyond the blur
constexpr int kPlateauSamples = 4;   // 1 px at each end of a profile
constexpr int kMinEdges = 20;

// A profile sample: the four pixels around it and where it lies between them.
struct Sample {
  std::array<std::uint8_t, 4> v;  // (x, y), (x+1, y), (x, y+1), (x+1, y+1)
  float fx, fy;
};

struct Profile {
  std::vector<Sample> samples;  // from -reach to +reach across the edge, kStepPx apart
  double reach_px;
};

double level(const Sample& s, const std::array<float, 256>& table) {
  const double top = (1 - s.fx) * table[s.v[0]] + s.fx * table[s.v[1]];
  const double bottom = (1 - s.fx) * table[s.v[2]] + s.fx * table[s.v[3]];
  return (1 - s.fy) * top + s.fy * bottom;
}

// Where the area rule puts the edge under this decoding, from the chord the corners give (px,
// positive towards the bright side); NaN for a profile without contrast.
double edge_offset(const Profile& p, const std::array<float, 256>& table) {
  const auto& s = p.samples;
  const std::size_t n = s.size();
  double a = 0, b = 0;
  for (int k = 0; k < kPlateauSamples; ++k) {
    a += level(s[static_cast<std::size_t>(k)], table);
    b += level(s[n - 1 - static_cast<std::size_t>(k)], table);
  }
  a /= kPlateauSamples;
  b /= kPlateauSamples;
  if (b == a) return std::nan("");
  // Trapezoid rule over the normalised profile; for a sharp step at x0 the area is reach - x0.
  double area = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double f = (level(s[k], table) - a) / (b - a);
    area += (k == 0 || k + 1 == n) ? f / 2 : f;
  }
  area *= kStepPx;
  const double at = p.reach_px - area;
  return b > a ? at : -at;
}

double median_offset(const std::vector<Profile>& profiles, const vision::Response& r) {
  const auto table = r.linear_table();
  std::vector<double> v;
  v.reserve(profiles.size());
  for (const auto& p : profiles)
    if (const double o = edge_offset(p, table); std::isfinite(o)) v.push_back(o);
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The straight sides between adjacent corners, each sampled along five lines across it.
// Contrast judged once, on the encoded levels: a test on decoded ones would change with the
// candidate gamma which profiles count (a dim board's would drop out as gamma grows).
bool has_contrast(const Profile& p) {
  double a = 0, b = 0;
  const std::size_t n = p.samples.size();
  for (int k = 0; k < kPlateauSamples; ++k) {
    a += p.samples[static_cast<std::size_t>(k)].v[0];
    b += p.samples[n - 1 - static_cast<std::size_t>(k)].v[0];
  }
  return std::abs(b - a) / kPlateauSamples >= 20;
}

int add_profiles(const ResponseView& view, double square, std::vector<Profile>& out) {
  if (view.image.empty() || view.image.depth() != CV_8U ||
      view.corners.size() != view.object.size())
    return 0;
  cv::Mat grey;
  if (view.image.channels() == 3)
    cv::cvtColor(view.image, grey, cv::COLOR_BGR2GRAY);
  else if (view.image.channels() == 1)
    grey = view.image;
  else
    return 0;
  const std::size_t n = view.corners.size();
  int edges = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (std::abs(cv::norm(view.object[i] - view.object[j]) - square) > 1e-3 * square) continue;
      const cv::Point2d p = view.corners[i], q = view.corners[j];
      const double len = cv::norm(q - p);
      const double reach = view.reach * len;
      if (len < kMinSquarePx || reach < kMinReachPx) continue;
      const cv::Point2d t = (q - p) / len, normal(-t.y, t.x);
      const int steps = static_cast<int>(std::floor(2 * reach / kStepPx));
      bool inside = true;
      std::vector<Profile> lines;
      for (const double along : {-0.15, -0.075, 0.0, 0.075, 0.15}) {
        const cv::Point2d c = (p + q) / 2 + along * len * t;
        Profile prof;
        prof.reach_px = steps * kStepPx / 2;
        for (int k = 0; k <= steps && inside; ++k) {
          const cv::Point2d at = c + (-prof.reach_px + k * kStepPx) * normal;
          const int x = static_cast<int>(std::floor(at.x)), y = static_cast<int>(std::floor(at.y));
          if (x < 0 || y < 0 || x + 1 >= grey.cols || y + 1 >= grey.rows) {
            inside = false;
            break;
          }
          Sample s;
          s.v = {grey.at<std::uint8_t>(y, x), grey.at<std::uint8_t>(y, x + 1),
                 grey.at<std::uint8_t>(y + 1, x), grey.at<std::uint8_t>(y + 1, x + 1)};
          s.fx = static_cast<float>(at.x - x);
          s.fy = static_cast<float>(at.y - y);
          prof.samples.push_back(s);
        }
        lines.push_back(std::move(prof));
      }
      if (!inside || !std::all_of(lines.begin(), lines.end(), has_contrast)) continue;
      for (auto& l : lines) out.push_back(std::move(l));
      ++edges;
    }
  return edges;
}

}  // namespace

std::optional<ResponseEstimate> estimate_response(const std::vector<ResponseView>& views) {
  std::vector<Profile> profiles;
  int edges = 0;
  // The board's square: the smallest spacing of corners over all views (a view alone may hold no
  // two adjacent corners, and would take a diagonal or two squares for one).
  double square = 1e18;
  for (const auto& v : views)
    for (std::size_t i = 0; i < v.object.size(); ++i)
      for (std::size_t j = i + 1; j < v.object.size(); ++j)
        if (const double d = cv::norm(v.object[i] - v.object[j]); d > 1e-6)
          square = std::min(square, d);
  if (square > 1e17) return std::nullopt;
  for (const auto& v : views) edges += add_profiles(v, square, profiles);
  if (edges < kMinEdges) return std::nullopt;

  // The offset shrinks as the decoding's gamma approaches the camera's: bisect for its zero.
  auto offset_of = [&](const vision::Response& r) { return median_offset(profiles, r); };
  auto offset_at = [&](double g) { return offset_of(vision::Response::power(g)); };
  double lo = 1.0, hi = 3.0;
  double f_lo = offset_at(lo), f_hi = offset_at(hi);
  if (!std::isfinite(f_lo) || !std::isfinite(f_hi)) return std::nullopt;
  const double linear_offset = f_lo;  // gamma 1 is the linear response
  double gamma;
  if (f_lo * f_hi > 0) {
    gamma = std::abs(f_lo) <= std::abs(f_hi) ? lo : hi;  // outside 1..3: the nearer bound
  } else {
    for (int it = 0; it < 30; ++it) {
      const double mid = (lo + hi) / 2, f = offset_at(mid);
      if ((f < 0) == (f_lo < 0))
        lo = mid, f_lo = f;
      else
        hi = mid, f_hi = f;
    }
    gamma = (lo + hi) / 2;
  }
  ResponseEstimate e;
  e.gamma = gamma;
  e.edges = edges;
  e.linear_offset_px = linear_offset;
  // sRGB is named when it leaves no more offset than a gamma 0.15 away from the best one does.
  const double band =
      std::abs(offset_at(std::min(3.0, gamma + 0.15)) - offset_at(std::max(1.0, gamma - 0.15))) / 2;
  const double srgb = offset_of(vision::Response::srgb());
  if (gamma < 1.15) {
    e.response = vision::Response::linear();
  } else if (gamma > 1.8 && gamma < 2.8 && std::abs(srgb) <= band) {
    e.response = vision::Response::srgb();
  } else {
    e.response = vision::Response::power(std::round(gamma * 100) / 100);
  }
  e.residual_px = offset_of(e.response);
  return e;
}

}  // namespace parapick::calib
