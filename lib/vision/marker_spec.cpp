#include "lib/vision/marker_spec.hpp"

#include <fmt/format.h>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace parapick::vision {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

std::string fmt_point(const Eigen::Vector2d& p) {
  return fmt::format("[{:g}, {:g}]", p.x(), p.y());
}

// Distance from p to the segment's line (the spec's sides are straight, so lines suffice here).
double distance_to_line(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  return std::abs(cross2(d, p - a));
}

}  // namespace

std::array<Eigen::Vector2d, 4> MarkerSpec::corners_from_size(double width_mm, double height_mm,
                                                             double skew_deg) {
  const double s = height_mm * std::tan(skew_deg * std::numbers::pi / 180.0);
  const double w = width_mm / 2.0;
  const double h = height_mm / 2.0;
  return {Eigen::Vector2d(-w - s / 2, -h), Eigen::Vector2d(w - s / 2, -h),
          Eigen::Vector2d(w + s / 2, h), Eigen::Vector2d(-w + s / 2, h)};
}

double MarkerSpec::area_mm2() const {
  double a = 0.0;
  for (int i = 0; i < 4; ++i) a += cross2(corners_mm[i], corners_mm[(i + 1) % 4]);
  return a / 2.0;
}

double MarkerSpec::symmetry_rad() const {
  return symmetry_deg * std::numbers::pi / 180.0;
}

Eigen::Vector2d key_place_mm(const MarkerSpec& spec, int shift) {
  const auto& p = spec.corners_mm;
  const int s = ((shift % 4) + 4) % 4;
  Eigen::Matrix2d from, to;
  from << p[1] - p[0], p[3] - p[0];
  to << p[(s + 1) % 4] - p[s], p[(s + 3) % 4] - p[s];
  return p[s] + to * from.inverse() * (spec.key->centre_mm - p[0]);
}

double smaller_width_mm(const MarkerSpec& spec) {
  const auto& p = spec.corners_mm;
  const double area = std::abs(spec.area_mm2());
  const double a = (p[1] - p[0]).norm(), b = (p[2] - p[1]).norm();
  return a > 0 && b > 0 ? std::min(area / a, area / b) : 0.0;
}

std::array<Eigen::Vector2d, 4> content_corners_mm(const MarkerSpec& spec) {
  if (!(spec.border_mm > 0)) return spec.corners_mm;
  // A parallelogram's sides each move inward by B: corner i moves along both of its sides' inward
  // normals' sum, which for sides a (into it) and b (out of it) is B * (u_b - u_a) / sin(angle).
  const auto& p = spec.corners_mm;
  std::array<Eigen::Vector2d, 4> out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d u_in =
        (p[i] - p[(i + 3) % 4]).normalized();  // along the side arriving at i
    const Eigen::Vector2d u_out = (p[(i + 1) % 4] - p[i]).normalized();  // along the side leaving i
    const double s = cross2(u_in, u_out);  // sin of the turn; positive for the spec's order
    out[i] = p[i] + spec.border_mm * (u_out - u_in) / s;
  }
  return out;
}

std::vector<SpecProblem> validate(const MarkerSpec& spec) {
  std::vector<SpecProblem> out;
  const auto& p = spec.corners_mm;
  for (const auto& c : p)
    if (!c.allFinite()) {
      out.push_back({"corners_mm", "a corner is not a finite number"});
      return out;
    }

  double size = 0.0;
  for (int i = 0; i < 4; ++i) size = std::max(size, (p[i] - p[(i + 1) % 4]).norm());
  const double tol = std::max(0.05, 1e-3 * size);
  const Eigen::Vector2d closure = p[0] - p[1] + p[2] - p[3];
  if (std::abs(closure.x()) > tol || std::abs(closure.y()) > tol)
    out.push_back({"corners_mm",
                   fmt::format("{} {} {} {} is not a parallelogram: x1-x2+x3-x4 = {:.3g} mm and "
                               "y1-y2+y3-y4 = {:.3g} mm, allowed within {:.3g} mm of 0",
                               fmt_point(p[0]), fmt_point(p[1]), fmt_point(p[2]), fmt_point(p[3]),
                               closure.x(), closure.y(), tol)});

  const double area = spec.area_mm2();
  if (!(std::abs(area) > 1e-9)) {
    out.push_back(
        {"corners_mm", fmt::format("area {:.3g} mm^2 is not allowed: must be > 0", area)});
  } else if (area < 0) {
    out.push_back({"corners_mm",
                   "corners run the wrong way round: list p1 top-left, p2 top-right, p3 "
                   "bottom-right, p4 bottom-left as seen by the camera in the goal view (x along "
                   "p1->p2, y along p2->p3)"});
  }

  for (int i = 0; i < 4; ++i) {
    const double len = (p[(i + 1) % 4] - p[i]).norm();
    if (!(len >= 1.0 && len <= 2000.0))
      out.push_back(
          {"corners_mm", fmt::format("side p{}->p{} is {:.3g} mm long: allowed 1 to 2000 mm", i + 1,
                                     (i + 1) % 4 + 1, len)});
  }
  if (area > 0) {
    const Eigen::Vector2d a = (p[1] - p[0]).normalized();
    const Eigen::Vector2d b = (p[2] - p[1]).normalized();
    const double angle = std::acos(std::clamp(-a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    if (angle < 15.0 || angle > 165.0)
      out.push_back({"corners_mm",
                     fmt::format("corner angle {:.3g} degrees is not allowed: 15 to 165", angle)});
  }
  const Eigen::Vector2d centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
  if (centre.norm() > tol)
    out.push_back(
        {"corners_mm", fmt::format("corners are centred on {} mm: the marker frame's origin "
                                   "is the parallelogram's centre, so they must average to [0, 0]",
                                   fmt_point(centre))});

  if (spec.appearance == Appearance::colour_range) {
    const auto& c = spec.colour;
    auto in01 = [](double v) { return v >= 0.0 && v <= 1.0; };
    if (!(c.hue_lo_deg >= 0 && c.hue_lo_deg <= 360 && c.hue_hi_deg >= 0 && c.hue_hi_deg <= 360))
      out.push_back({"appearance.colour.hue_deg",
                     fmt::format("[{:g}, {:g}] is not allowed: each end 0 to 360 degrees",
                                 c.hue_lo_deg, c.hue_hi_deg)});
    else if (c.hue_lo_deg == c.hue_hi_deg)
      out.push_back(
          {"appearance.colour.hue_deg",
           fmt::format("[{:g}, {:g}] is an empty range: give lo != hi (lo > hi wraps through 0)",
                       c.hue_lo_deg, c.hue_hi_deg)});
    if (!(in01(c.saturation_lo) && in01(c.saturation_hi) && c.saturation_lo < c.saturation_hi))
      out.push_back({"appearance.colour.saturation",
                     fmt::format("[{:g}, {:g}] is not allowed: 0 <= lo < hi <= 1", c.saturation_lo,
                                 c.saturation_hi)});
    if (!(in01(c.value_lo) && in01(c.value_hi) && c.value_lo < c.value_hi))
      out.push_back(
          {"appearance.colour.value",
           fmt::format("[{:g}, {:g}] is not allowed: 0 <= lo < hi <= 1", c.value_lo, c.value_hi)});
  }

  if (spec.symmetry_deg != 90 && spec.symmetry_deg != 180 && spec.symmetry_deg != 360) {
    out.push_back({"symmetry_deg", fmt::format("{} is not allowed: 90 (square), 180 (any "
                                               "parallelogram) or 360 (with a key)",
                                               spec.symmetry_deg)});
  } else if (spec.symmetry_deg == 90 && area > 0) {
    const Eigen::Vector2d a = p[1] - p[0];
    const Eigen::Vector2d b = p[2] - p[1];
    const double len_ratio = std::abs(a.norm() / b.norm() - 1.0);
    const double cosang = std::abs(a.normalized().dot(b.normalized()));
    if (len_ratio > 0.01 || cosang > 0.01)
      out.push_back(
          {"symmetry_deg", "90 is only for a square marker; this one has sides " +
                               fmt::format("{:.3g} and {:.3g} mm", a.norm(), b.norm()) + " at " +
                               fmt::format("{:.3g}", std::acos(cosang) * 180 / std::numbers::pi) +
                               " degrees: use 180"});
  } else if (spec.symmetry_deg == 360 && !spec.key) {
    out.push_back({"symmetry_deg",
                   "360 needs an orientation key (key: {centre_mm, radius_mm}) to "
                   "tell p1 from p3; without one use 180"});
  }

  const double width = area > 0 ? smaller_width_mm(spec) : 0.0;
  if (!(spec.border_mm >= 0.0) || (spec.border_mm > 0 && area > 0 && !(spec.border_mm < width / 2)))
    out.push_back(
        {"border_mm",
         fmt::format("{:g} is not allowed: 0 < border_mm < {:.3g} mm (half the marker's smaller "
                     "width), or absent for a solid marker",
                     spec.border_mm, width / 2)});

  if (spec.key) {
    const auto& k = *spec.key;
    if (spec.symmetry_deg != 360)
      out.push_back({"symmetry_deg", fmt::format("{} is not allowed with a key: a key makes the "
                                                 "orientation unique, so set 360",
                                                 spec.symmetry_deg)});
    if (!(k.radius_mm > 0.0))
      out.push_back(
          {"key.radius_mm", fmt::format("{:g} is not allowed: must be > 0", k.radius_mm)});
    else if (area > 0) {
      // A bordered marker's key is in the content: clear of the band by a little more than its
      // radius, at its own place and at the three places the detector compares it with (on a
      // rectangle those are not its turns: the map that takes p_i to p_i+1 stretches).
      const bool bordered = spec.border_mm > 0 && spec.border_mm < width / 2;
      double clearance = 1e9;
      for (int shift = 0; shift < (bordered ? 4 : 1); ++shift) {
        const Eigen::Vector2d c = shift == 0 ? k.centre_mm : key_place_mm(spec, shift);
        for (int i = 0; i < 4; ++i) {
          const double inside = cross2(p[(i + 1) % 4] - p[i], c - p[i]);
          const double d = distance_to_line(c, p[i], p[(i + 1) % 4]);
          clearance = std::min(clearance, inside >= 0 ? d : -d);
        }
      }
      const double needed =
          bordered ? spec.border_mm + 1.5 * k.radius_mm : k.radius_mm + 0.1 * std::sqrt(area);
      if (clearance < needed)
        out.push_back(
            {"key.centre_mm",
             fmt::format("{} is {:.3g} mm from the marker's edge{}: the key must sit at least "
                         "{:.3g} mm inside ({}) so edge fitting never sees it",
                         fmt_point(k.centre_mm), clearance,
                         bordered ? " at its nearest place in any orientation" : "", needed,
                         bordered ? "the border plus 1.5 times its radius"
                                  : "its radius plus 10 % of the marker's size")});
    }
  }
  return out;
}

}  // namespace parapick::vision
