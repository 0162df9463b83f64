// parapick render SCENE.yaml --out FRAME.png --truth TRUTH.json
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>

#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/config/scene_file.hpp"
#include "lib/sim/renderer.hpp"
#include "lib/vision/report.hpp"

namespace parapick::app {

namespace {

struct RenderOptions {
  std::string scene;
  std::string out;
  std::string truth;
};

common::Json truth_json(const config::SceneConfig& cfg, const sim::Rendered& r,
                        const std::string& image) {
  common::Json o = common::Json::object();
  o.set("schema", "parapick.truth/1");
  o.set("scene", cfg.source);
  o.set("image", image);
  o.set("image_size_px", common::Json::array({static_cast<double>(cfg.camera.width_px),
                                              static_cast<double>(cfg.camera.height_px)}));
  o.set("world_T_cam", vision::pose_json(cfg.world_T_cam));
  common::Json ms = common::Json::array();
  for (const auto& m : r.markers) {
    common::Json j = common::Json::object();
    j.set("name", m.name);
    j.set("corners_px", vision::corners_json(m.corners_px));
    j.set("cam_T_marker", vision::pose_json(m.cam_T_marker));
    j.set("in_view", m.in_view);
    ms.push(j);
  }
  o.set("markers", ms);
  return o;
}

int run_render(const RenderOptions& opt) {
  return guard_command("parapick render", Blame::input, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    const config::SceneConfig cfg = config::load_scene_file(opt.scene);
    const sim::Renderer renderer(cfg.camera, cfg.samples_per_axis);
    const sim::Rendered r = renderer.render(cfg.scene, cfg.world_T_cam, cfg.effects);
    drivers::write_image(opt.out, r.bgr);
    if (!opt.truth.empty())
      common::write_file_atomically(opt.truth, truth_json(cfg, r, opt.out).dump(2) + "\n");
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cout << fmt::format("rendered {} ({}x{} px, {} markers) in {:.0f} ms\n", opt.out,
                             cfg.camera.width_px, cfg.camera.height_px, r.markers.size(), ms);
    for (const auto& m : r.markers) {
      std::cout << fmt::format("  {:<12} {}", m.name, m.in_view ? "in view " : "OUT OF VIEW");
      for (const auto& c : m.corners_px)
        std::cout << fmt::format(" ({:.3f}, {:.3f})", c.x(), c.y());
      std::cout << "\n";
    }
    return kExitOk;
  });
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render a simulated camera frame from a scene file, with its ground truth.\n"
      "Example: parapick render config/scenes/demo.yaml --out frame.png --truth truth.json");
  cmd->add_option("scene", opt->scene,
                  "Scene file (YAML): camera, camera_pose, table, effects, objects")
      ->required();
  cmd->add_option("--out", opt->out, "Image to write (PNG recommended)")->required();
  cmd->add_option("--truth", opt->truth,
                  "Ground truth to write (JSON): markers' corners_px and cam_T_marker");
  cmd->callback([opt, &exit_code] { exit_code = run_render(*opt); });
}

}  // namespace parapick::app
