#include "lib/config/scene_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "lib/config/job_file.hpp"
#include "lib/config/yaml_sections.hpp"

namespace parapick::config {

namespace {

geometry::Pose read_camera_pose(const detail::Node& n) {
  if (n.has("xyz_mm")) return detail::read_pose(n);
  n.only_keys({"look_from_mm", "look_at_mm", "roll_deg", "down_hint"});
  const auto from = n.at("look_from_mm").numbers(3);
  const auto at = n.at("look_at_mm").numbers(3);
  const auto hint =
      n.find("down_hint") ? n.at("down_hint").numbers(3) : std::vector<double>{0, -1, 0};
  const double roll = n.find("roll_deg") ? n.at("roll_deg").number_in(-360, 360, "degrees") : 0.0;
  try {
    return geometry::look_at({from[0], from[1], from[2]}, {at[0], at[1], at[2]},
                             {hint[0], hint[1], hint[2]}, geometry::deg_to_rad(roll));
  } catch (const std::invalid_argument& e) {
    n.fail(std::string(e.what()) +
           ": look_from_mm must differ from look_at_mm and down_hint must not be along the view");
  }
}

}  // namespace

SceneConfig load_scene_file(const std::string& path) {
  const auto root = detail::Node::load_file(path);
  root.only_keys(
      {"markers_from", "camera", "camera_pose", "table", "effects", "objects", "samples_per_axis"});
  SceneConfig cfg;
  cfg.source = path;
  cfg.camera = detail::read_camera(root.at("camera"));
  cfg.world_T_cam = read_camera_pose(root.at("camera_pose"));
  if (const auto s = root.find("samples_per_axis")) cfg.samples_per_axis = s->int_in(1, 32);

  if (const auto t = root.find("table")) cfg.scene.table = detail::read_table(*t);
  if (const auto e = root.find("effects")) cfg.effects = detail::read_effects(*e);

  JobConfig markers;
  if (const auto m = root.find("markers_from")) {
    const std::filesystem::path job = std::filesystem::path(path).parent_path() / m->as_string();
    markers = load_job_file(job.lexically_normal().string());
  }
  const auto objects = root.at("objects");
  objects.require_sequence();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto o = objects.at(i);
    o.only_keys({"marker", "distractor", "chessboard", "polygon_mm", "colour_bgr", "key_colour_bgr",
                 "pose"});
    const geometry::Pose pose = detail::read_pose(o.at("pose"));
    if (int(o.has("marker")) + int(o.has("distractor")) + int(o.has("chessboard")) != 1)
      o.fail(
          "give exactly one of marker: NAME, distractor: NAME or chessboard: {inner_corners: "
          "[COLS, ROWS], square_mm: S}");
    if (const auto cb = o.find("chessboard")) {
      cb->only_keys({"inner_corners", "square_mm"});
      const auto n = cb->at("inner_corners").numbers(2);
      for (double v : n)
        if (v < 2 || v > 40 || v != std::floor(v))
          cb->at("inner_corners").fail("inner corners must be whole numbers 2 to 40");
      const double square = cb->at("square_mm").number_in(1, 200, "mm");
      for (auto& p :
           sim::chessboard_patches(static_cast<int>(n[0]), static_cast<int>(n[1]), square, pose))
        cfg.scene.patches.push_back(std::move(p));
      continue;
    }
    if (o.has("marker")) {
      const std::string name = o.at("marker").as_string();
      const MarkerEntry* entry = markers.find_marker(name);
      if (!entry)
        o.at("marker").fail(
            markers.markers.empty()
                ? fmt::format("'{}' is not known: set markers_from: to a job file that defines it",
                              name)
                : fmt::format("'{}' is not a marker of {}: known are {}", name, markers.source,
                              markers.marker_names()));
      const cv::Vec3d colour = o.has("colour_bgr") ? detail::read_colour_bgr(o.at("colour_bgr"))
                                                   : cv::Vec3d(40, 40, 200);
      const cv::Vec3d key = o.has("key_colour_bgr")
                                ? detail::read_colour_bgr(o.at("key_colour_bgr"))
                                : cfg.scene.table.colour_bgr;
      for (auto& patch : sim::marker_patches(entry->spec, pose, colour, key))
        cfg.scene.patches.push_back(std::move(patch));
    } else {
      sim::Patch p;
      p.name = o.at("distractor").as_string();
      p.world_T_patch = pose;
      const auto poly = o.at("polygon_mm");
      poly.require_sequence();
      if (poly.size() < 3) poly.fail("a polygon needs at least 3 corners");
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const auto xy = poly.at(k).numbers(2);
        p.polygon_mm.emplace_back(xy[0], xy[1]);
      }
      // Convex and listed with positive orientation, as markers are.
      for (std::size_t k = 0; k < p.polygon_mm.size(); ++k) {
        const auto& a = p.polygon_mm[k];
        const auto& b = p.polygon_mm[(k + 1) % p.polygon_mm.size()];
        const auto& c = p.polygon_mm[(k + 2) % p.polygon_mm.size()];
        const double cross = (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
        if (cross <= 0)
          poly.fail(
              "the polygon must be convex with its corners in the markers' order (positive turn)");
      }
      p.colour_bgr =
          o.has("colour_bgr") ? detail::read_colour_bgr(o.at("colour_bgr")) : cv::Vec3d(90, 90, 90);
      cfg.scene.patches.push_back(std::move(p));
    }
  }
  return cfg;
}

}  // namespace parapick::config
