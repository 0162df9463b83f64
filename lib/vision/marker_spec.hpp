// What a parallelogram marker looks like: its geometry in its own frame, its appearance in the
// image, its rotational symmetry and an optional orientation key.
//
// Marker frame {w} (DESIGN.md, "Marker corner order"): origin at the parallelogram's centre, in its
// plane z = 0, x along p1->p2, y along p2->p3, z = x cross y pointing away from the camera into the
// part. In the goal view p1 is top-left, p2 top-right, p3 bottom-right, p4 bottom-left on screen.
// Corners are in mm. Plain data; validate() before use.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace parapick::vision {

/// An HSV colour range. Hue in degrees on the colour wheel, 0 to 360; when hue_lo_deg >
/// hue_hi_deg the range wraps through 0 (red: 340 to 20). Saturation and value are fractions, 0..1.
struct ColourRange {
  double hue_lo_deg = 0.0;
  double hue_hi_deg = 360.0;
  double saturation_lo = 0.0;
  double saturation_hi = 1.0;
  double value_lo = 0.0;
  double value_hi = 1.0;
};

enum class Appearance {
  colour_range,   ///< the marker's pixels fall in `colour`, the background's do not
  dark_on_light,  ///< a dark marker on a lighter background
  light_on_dark,  ///< a light marker on a darker background
};

/// A disc of background appearance inside the marker near p1: it makes the orientation unique, so
/// a marker with a key has symmetry 360. On a bordered marker it sits in the content instead, a
/// disc of the band's appearance on the content's plain ground; the three places the marker's
/// other orientations would put it must be kept clear of content.
struct OrientationKey {
  Eigen::Vector2d centre_mm{0.0, 0.0};  ///< in the marker frame
  double radius_mm = 0.0;
};

struct MarkerSpec {
  std::string name;
  std::array<Eigen::Vector2d, 4> corners_mm;  ///< p1..p4 in the marker frame
  Appearance appearance = Appearance::colour_range;
  ColourRange colour;
  int symmetry_deg = 180;  ///< 90 (square), 180 (any parallelogram) or 360 (needs `key`)
  std::optional<OrientationKey> key;
  /// 0: a solid marker. B > 0: a printed band B mm wide along the outline (inward) in the marker's
  /// appearance, around content (a label, a part number, a code) that the detector ignores: it
  /// judges the filled outer outline, measures the edges within the band and takes the corners
  /// from the outer edges only.
  double border_mm = 0.0;

  /// Corners of a parallelogram `width_mm` along x, `height_mm` along y, whose p2->p3 side leans
  /// by `skew_deg` from the y axis towards +x, centred on the origin.
  static std::array<Eigen::Vector2d, 4> corners_from_size(double width_mm, double height_mm,
                                                          double skew_deg);

  double area_mm2() const;
  double symmetry_rad() const;
};

/// One thing wrong with a spec: the key (relative to the marker's entry, e.g. "corners_mm" or
/// "appearance.colour.hue_deg") and a message naming the value seen and what is allowed.
struct SpecProblem {
  std::string key;
  std::string message;
};

/// The corners of the inner edge of a bordered marker's band (each side moved inward by
/// border_mm): the content's outline, p1..p4 as the marker's. The marker's own corners when it is
/// solid.
std::array<Eigen::Vector2d, 4> content_corners_mm(const MarkerSpec& spec);

/// Where the key would be on the marker if its corners were named `shift` places on (corner i
/// taken for corner i + shift): the affine map of the parallelogram onto itself that takes p_i to
/// p_(i+shift), applied to the key's centre. Shift 0 is the key itself. Requires a key.
Eigen::Vector2d key_place_mm(const MarkerSpec& spec, int shift);

/// The smaller distance between opposite sides, mm.
double smaller_width_mm(const MarkerSpec& spec);

/// All problems with `spec`; empty when it is usable. Checks: the parallelogram property
/// x1 - x2 + x3 - x4 = 0 and y1 - y2 + y3 - y4 = 0 (within 0.05 mm or 0.1 % of the size), the
/// corner order (positive area in the marker frame), sane sizes (1 mm to 2 m sides, angles 15..165
/// degrees), centred corners, a non-empty colour range, a symmetry that matches the shape, and a
/// key that lies well inside the marker (inside the content, for a bordered one), and a border
/// under half the smaller width.
std::vector<SpecProblem> validate(const MarkerSpec& spec);

}  // namespace parapick::vision
