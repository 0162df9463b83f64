#include "lib/cell/cell_file.hpp"

#include "lib/cell/yaml_sections.hpp"

namespace parapick::cell {

CellConfig load_cell_file(const std::string& path) {
  const auto root = detail::Node::load_file(path);
  root.only_keys({"camera", "detector"});
  CellConfig cfg;
  cfg.source = path;
  cfg.camera = detail::read_camera(root.at("camera"));
  if (const auto d = root.find("detector")) {
    d->only_keys({"decimation", "min_area_px2", "max_shape_residual", "max_line_rms_px", "min_solidity",
                  "min_contrast", "border_margin_px", "ambiguity_margin_px", "edge_half_window_px"});
    auto& o = cfg.detector;
    if (d->has("decimation")) o.decimation = d->at("decimation").int_in(1, 8);
    if (d->has("min_area_px2")) o.min_area_px2 = d->at("min_area_px2").number_in(16, 1e8, "px^2");
    if (d->has("max_shape_residual")) o.max_shape_residual = d->at("max_shape_residual").number_in(0.001, 1.0);
    if (d->has("max_line_rms_px")) o.max_line_rms_px = d->at("max_line_rms_px").number_in(0.01, 10, "px");
    if (d->has("min_solidity")) o.min_solidity = d->at("min_solidity").number_in(0.5, 1.0);
    if (d->has("min_contrast")) o.min_contrast = d->at("min_contrast").number_in(1, 255, "grey levels");
    if (d->has("border_margin_px")) o.border_margin_px = d->at("border_margin_px").number_in(0, 100, "px");
    if (d->has("ambiguity_margin_px")) o.ambiguity_margin_px = d->at("ambiguity_margin_px").number_in(0, 1000, "px");
    if (d->has("edge_half_window_px")) {
      const auto n = d->at("edge_half_window_px");
      o.edge_half_window_px = n.as_int();
      if (o.edge_half_window_px != 0 && (o.edge_half_window_px < 2 || o.edge_half_window_px > 30))
        n.fail(n.text() + " is not allowed: 0 (measure the blur) or a whole number 2 to 30");
    }
  }
  return cfg;
}

}  // namespace parapick::cell
