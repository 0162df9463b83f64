#include "lib/config/yaml_sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::config::detail {

vision::Response read_response(const Node& n) {
  constexpr const char* kAllowed = "linear, srgb or {gamma: G} with 1.0 <= G <= 3.0";
  if (n.is_map()) {
    n.only_keys({"gamma"});
    return vision::Response::power(n.at("gamma").number_in(1.0, 3.0));
  }
  if (!n.is_scalar()) n.fail(fmt::format("'{}' is not allowed: {}", n.text(), kAllowed));
  const std::string v = n.as_string();
  if (v == "linear") return vision::Response::linear();
  if (v == "srgb") return vision::Response::srgb();
  n.fail(fmt::format("'{}' is not allowed: {}", v, kAllowed));
}

vision::CameraModel read_camera(const Node& n, const vision::Response& response) {
  n.only_keys({"image_size_px", "intrinsics", "distortion", "response"});
  vision::CameraModel cam;
  cam.response = response;
  const auto size = n.at("image_size_px");
  const auto wh = size.numbers(2);
  cam.width_px = size.at(std::size_t{0}).int_in(16, 20000);
  cam.height_px = size.at(std::size_t{1}).int_in(16, 20000);
  (void)wh;
  const Node in = n.at("intrinsics");
  in.only_keys({"ku", "kv", "gamma", "u0", "v0"});
  cam.ku = in.at("ku").number_in(1, 1e6, "px");
  cam.kv = in.at("kv").number_in(1, 1e6, "px");
  cam.gamma = in.find("gamma") ? in.at("gamma").number_in(-0.1 * cam.ku, 0.1 * cam.ku, "px") : 0.0;
  cam.u0 = in.at("u0").number_in(0, cam.width_px, "px (inside the image width)");
  cam.v0 = in.at("v0").number_in(0, cam.height_px, "px (inside the image height)");
  if (const auto d = n.find("distortion")) {
    cam.distortion = d->numbers_any_of({0, 4, 5, 8});
    for (std::size_t i = 0; i < cam.distortion.size(); ++i) d->at(i).number_in(-100, 100);
  }
  if (const auto r = n.find("response")) cam.response = read_response(*r);
  const auto problems = cam.problems();
  if (!problems.empty()) n.fail(problems.front());
  return cam;
}

geometry::Pose read_pose(const Node& n) {
  n.only_keys({"xyz_mm", "abc_deg"});
  const auto xyz = n.at("xyz_mm").numbers(3);
  const auto abc = n.find("abc_deg") ? n.at("abc_deg").numbers(3) : std::vector<double>{0, 0, 0};
  return geometry::pose_from_xyzabc({xyz[0], xyz[1], xyz[2], abc[0], abc[1], abc[2]});
}

cv::Vec3d read_colour_bgr(const Node& n) {
  const auto c = n.numbers(3);
  for (std::size_t i = 0; i < 3; ++i) n.at(i).number_in(0, 255, "(8-bit BGR)");
  return {c[0], c[1], c[2]};
}

namespace {

vision::ColourRange read_colour_range(const Node& n) {
  n.only_keys({"hue_deg", "saturation", "value"});
  vision::ColourRange r;
  const auto hue = n.at("hue_deg").numbers(2);
  r.hue_lo_deg = hue[0];
  r.hue_hi_deg = hue[1];
  if (const auto s = n.find("saturation")) {
    const auto v = s->numbers(2);
    r.saturation_lo = v[0];
    r.saturation_hi = v[1];
  }
  if (const auto s = n.find("value")) {
    const auto v = s->numbers(2);
    r.value_lo = v[0];
    r.value_hi = v[1];
  }
  return r;
}

}  // namespace

MarkerEntry read_marker(const Node& n) {
  n.only_keys({"name", "corners_mm", "size_mm", "appearance", "symmetry_deg", "key", "border_mm",
               "goal", "colour_bgr"});
  MarkerEntry e;
  auto& s = e.spec;
  s.name = n.at("name").as_string();
  if (s.name.empty()) n.at("name").fail("an empty name is not allowed");
  const bool corners = n.has("corners_mm");
  const bool size = n.has("size_mm");
  if (corners == size)
    n.fail(
        "give exactly one of corners_mm (four [x, y] in mm) or size_mm {width, height, skew_deg}");
  if (corners) {
    const Node c = n.at("corners_mm");
    c.require_sequence();
    if (c.size() != 4)
      c.fail(fmt::format("{} has {} corners: expected 4, p1..p4", c.text(), c.size()));
    for (std::size_t i = 0; i < 4; ++i) {
      const auto xy = c.at(i).numbers(2);
      s.corners_mm[i] = {xy[0], xy[1]};
    }
  } else {
    const Node z = n.at("size_mm");
    z.only_keys({"width", "height", "skew_deg"});
    const double w = z.at("width").as_double();
    const double h = z.at("height").as_double();
    if (!(w > 0))
      z.at("width").fail(fmt::format("{} is not allowed: must be > 0 mm", z.at("width").text()));
    if (!(h > 0))
      z.at("height").fail(fmt::format("{} is not allowed: must be > 0 mm", z.at("height").text()));
    const double skew = z.find("skew_deg") ? z.at("skew_deg").number_in(-75, 75, "degrees") : 0.0;
    s.corners_mm = vision::MarkerSpec::corners_from_size(w, h, skew);
  }
  const Node a = n.at("appearance");
  if (a.is_scalar()) {
    const std::string kind = a.as_string();
    if (kind == "dark_on_light")
      s.appearance = vision::Appearance::dark_on_light;
    else if (kind == "light_on_dark")
      s.appearance = vision::Appearance::light_on_dark;
    else
      a.fail(
          fmt::format("'{}' is not allowed: dark_on_light, light_on_dark, or {{colour: {{hue_deg, "
                      "saturation, value}}}}",
                      kind));
  } else {
    a.only_keys({"colour"});
    s.appearance = vision::Appearance::colour_range;
    s.colour = read_colour_range(a.at("colour"));
  }
  s.symmetry_deg = n.find("symmetry_deg") ? n.at("symmetry_deg").as_int() : 180;
  if (const auto k = n.find("key")) {
    k->only_keys({"centre_mm", "radius_mm"});
    const auto c = k->at("centre_mm").numbers(2);
    s.key = vision::OrientationKey{{c[0], c[1]}, k->at("radius_mm").as_double()};
  }
  if (const auto b = n.find("border_mm")) {
    s.border_mm = b->as_double();
    if (!(s.border_mm > 0))
      b->fail(fmt::format(
          "{} is not allowed: a border is > 0 mm wide (leave border_mm out for a solid marker)",
          b->text()));
  }
  if (const auto g = n.find("goal")) {
    g->only_keys({"depth_mm", "angle_deg"});
    if (g->has("depth_mm")) e.goal.depth_mm = g->at("depth_mm").number_in(10, 5000, "mm");
    if (g->has("angle_deg"))
      e.goal.angle_rad = geometry::deg_to_rad(g->at("angle_deg").number_in(-180, 180, "degrees"));
  }
  const auto problems = vision::validate(s);
  if (!problems.empty()) n.fail_at_key(problems.front().key, problems.front().message);
  // How the simulated cell paints it: the middle of the colour range, or dark or light grey.
  if (s.appearance == vision::Appearance::dark_on_light) {
    e.colour_bgr = {45, 45, 45};
  } else if (s.appearance == vision::Appearance::light_on_dark) {
    e.colour_bgr = {235, 235, 235};
  } else {
    double lo = s.colour.hue_lo_deg, hi = s.colour.hue_hi_deg;
    if (lo > hi) hi += 360.0;
    const double hue = std::fmod((lo + hi) / 2.0, 360.0);
    const double sat =
        std::clamp((s.colour.saturation_lo + s.colour.saturation_hi) / 2.0, 0.55, 0.85);
    const double val = std::clamp((s.colour.value_lo + s.colour.value_hi) / 2.0, 0.6, 0.8);
    cv::Mat hsv(1, 1, CV_32FC3, cv::Scalar(hue, sat, val)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const auto c = bgr.at<cv::Vec3f>(0, 0);
    e.colour_bgr = {c[0] * 255.0, c[1] * 255.0, c[2] * 255.0};
  }
  if (n.has("colour_bgr")) e.colour_bgr = read_colour_bgr(n.at("colour_bgr"));
  return e;
}

sim::ImageEffects read_effects(const Node& e) {
  e.only_keys({"blur_sigma_px", "noise_sigma", "shot_noise", "exposure_drift", "jpeg_quality",
               "focus_mm", "f_number", "focal_length_mm", "gain", "gradient_u", "gradient_v",
               "vignetting", "seed"});
  sim::ImageEffects fx;
  if (e.has("blur_sigma_px")) fx.blur_sigma_px = e.at("blur_sigma_px").number_in(0, 20, "px");
  if (e.has("noise_sigma")) fx.noise_sigma = e.at("noise_sigma").number_in(0, 64, "grey levels");
  if (e.has("shot_noise"))
    fx.shot_noise =
        e.at("shot_noise").number_in(0, 10, "grey levels (variance per level of light)");
  if (e.has("exposure_drift"))
    fx.exposure_drift = e.at("exposure_drift").number_in(0, 0.5, "(relative sigma per frame)");
  if (e.has("jpeg_quality")) fx.jpeg_quality = e.at("jpeg_quality").int_in(0, 100);
  if (e.has("focal_length_mm"))
    fx.focal_length_mm = e.at("focal_length_mm").number_in(0.5, 100, "mm");
  if (e.has("focus_mm")) fx.focus_mm = e.at("focus_mm").number_in(0, 1e5, "mm (0: no defocus)");
  if (fx.focus_mm > 0 && fx.focus_mm <= fx.focal_length_mm)
    e.at("focus_mm")
        .fail(fmt::format("{} is not allowed: 0 (no defocus) or more than focal_length_mm ({} mm)",
                          fx.focus_mm, fx.focal_length_mm));
  if (e.has("f_number")) fx.f_number = e.at("f_number").number_in(0.7, 32);
  if (e.has("gain")) fx.gain = e.at("gain").number_in(0.05, 5);
  if (e.has("gradient_u")) fx.gradient_u = e.at("gradient_u").number_in(-1, 1);
  if (e.has("gradient_v")) fx.gradient_v = e.at("gradient_v").number_in(-1, 1);
  if (e.has("vignetting")) fx.vignetting = e.at("vignetting").number_in(0, 0.9);
  if (e.has("seed")) fx.noise_seed = static_cast<std::uint64_t>(e.at("seed").int_in(0, 1 << 30));
  return fx;
}

sim::Table read_table(const Node& t) {
  t.only_keys({"colour_bgr", "texture", "texture_scale_mm", "seed", "pose"});
  sim::Table table;
  if (t.has("colour_bgr")) table.colour_bgr = read_colour_bgr(t.at("colour_bgr"));
  if (t.has("texture"))
    table.texture_amplitude = t.at("texture").number_in(0, 1, "(relative brightness)");
  if (t.has("texture_scale_mm"))
    table.texture_scale_mm = t.at("texture_scale_mm").number_in(0.5, 1e5, "mm");
  if (t.has("seed"))
    table.texture_seed = static_cast<std::uint32_t>(t.at("seed").int_in(0, 1 << 30));
  if (t.has("pose")) table.world_T_table = read_pose(t.at("pose"));
  return table;
}

std::chrono::milliseconds read_seconds(const Node& n, double lo_s, double hi_s) {
  const double s = n.number_in(lo_s, hi_s, "s");
  return std::chrono::milliseconds(static_cast<long long>(std::llround(s * 1000.0)));
}

Eigen::Vector3d read_vec3(const Node& n) {
  const auto v = n.numbers(3);
  return {v[0], v[1], v[2]};
}

geometry::Pose read_matrix_pose(const Node& n) {
  n.only_keys({"R", "t_mm"});
  const Node r = n.at("R");
  r.require_sequence();
  if (r.size() != 3) r.fail(fmt::format("{} has {} rows: expected 3", r.text(), r.size()));
  Eigen::Matrix3d m;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto row = r.at(i).numbers(3);
    for (int j = 0; j < 3; ++j) m(static_cast<int>(i), j) = row[static_cast<std::size_t>(j)];
  }
  const double off = (m * m.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-3 || m.determinant() < 0)
    r.fail(fmt::format(
        "is not a rotation (|R R^T - I| = {:.2g}, det {:.4g}): rows must be orthonormal to 1e-3 "
        "and det = +1",
        off, m.determinant()));
  return geometry::make_pose(geometry::nearest_rotation(m), read_vec3(n.at("t_mm")));
}

namespace {
constexpr std::size_t kCellNameMax = 64;
bool cell_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}
}  // namespace

std::string read_cell_name(const std::optional<Node>& n) {
  if (!n) {
    char host[256] = {};
    std::string name = ::gethostname(host, sizeof host - 1) == 0 ? host : "";
    if (name.size() > kCellNameMax) name.resize(kCellNameMax);
    for (char& c : name)
      if (!cell_name_char(c)) c = '_';
    return name.empty() ? "cell" : name;
  }
  constexpr const char* kAllowed =
      "1 to 64 letters, digits, '.', '_' or '-' (e.g. cell-07), or leave it out for the host name";
  if (!n->is_scalar()) n->fail(fmt::format("'{}' is not allowed: {}", n->text(), kAllowed));
  std::string v = n->as_string();
  if (v.empty() || v.size() > kCellNameMax || !std::all_of(v.begin(), v.end(), cell_name_char))
    n->fail(fmt::format("'{}' is not allowed: {}", v, kAllowed));
  return v;
}

}  // namespace parapick::config::detail
