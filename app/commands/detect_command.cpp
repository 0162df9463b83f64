// parapick detect FRAME.png --cell CELL.yaml --job JOB.yaml --marker NAME [--json] [--overlay
// OUT.png]
#include <fmt/format.h>

#include <iostream>
#include <optional>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "drivers/camera/recorded_camera.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/vision/overlay.hpp"
#include "lib/vision/report.hpp"

namespace parapick::app {

namespace {

struct DetectOptions {
  std::string frame;
  std::string cell;
  std::string job;
  std::string marker;
  bool json = false;
  std::string overlay;
  std::optional<double> goal_depth_mm;
  std::optional<double> goal_angle_deg;
};

void print_human(const vision::FrameReport& r) {
  const auto& res = r.result;
  if (!res.found()) {
    std::cout << fmt::format("{}: not found: {}{}\n", r.marker, vision::to_string(res.failure),
                             res.detail.empty() ? "" : " (" + res.detail + ")");
    return;
  }
  const auto& d = res.markers.front();
  std::cout << fmt::format("{}: found in {:.2f} ms ({} in view)\n", r.marker, r.time_ms,
                           res.markers.size());
  for (int i = 0; i < 4; ++i)
    std::cout << fmt::format("  p{}  ({:9.3f}, {:9.3f}) px\n", i + 1, d.corners_px[i].x(),
                             d.corners_px[i].y());
  const auto& t = r.cam_T_marker.translation();
  std::cout << fmt::format(
      "  cam_T_marker t = ({:.2f}, {:.2f}, {:.2f}) mm, depth by area {:.2f} mm\n", t.x(), t.y(),
      t.z(), r.depth_mm);
  const auto& e = r.errors;
  std::cout << fmt::format(
      "  e1 {:+.2f} px  e2 {:+.2f} px  e3 {:+.2f} px  e4 {:+.2f} px  e5 {:+.2f} deg  e6 {:+.2f} "
      "mm\n",
      e.e1, e.e2, e.e3, e.e4, geometry::rad_to_deg(e.e5), e.e6);
  std::cout << fmt::format(
      "  quality: area {:.0f} px^2, shape residual {:.4f}, line RMS {:.3f} px, contrast {:.0f}\n",
      d.quality.area_px2, d.quality.shape_residual, d.quality.line_rms_px, d.quality.edge_contrast);
}

int run_detect(const DetectOptions& opt) {
  // A recorded camera source that gives no frame is bad input, not an unreachable camera.
  return guard_command("parapick detect", Blame::input, [&] {
    const config::CellConfig cell = load_cell(opt.cell);
    const config::JobConfig job = config::load_job_file(opt.job);
    const config::MarkerEntry* entry = job.find_marker(opt.marker);
    if (!entry) {
      std::cerr << fmt::format("parapick detect: {}: markers: '{}' is not defined: known are {}\n",
                               opt.job, opt.marker, job.marker_names());
      return kExitBadInput;
    }
    vision::AlignmentGoal goal = entry->goal;
    if (opt.goal_depth_mm) goal.depth_mm = *opt.goal_depth_mm;
    if (opt.goal_angle_deg) goal.angle_rad = geometry::deg_to_rad(*opt.goal_angle_deg);
    const vision::Detector detector(cell.camera, cell.detector);
    // One image, or every frame of a recorded source (images:DIR, video:FILE).
    const bool many = opt.frame.rfind("images:", 0) == 0 || opt.frame.rfind("video:", 0) == 0;
    std::unique_ptr<ports::Camera> source;
    if (many) {
      config::CaptureConfig capture = cell.capture;
      capture.source = opt.frame;
      source = drivers::open_camera(capture);
      if (!opt.overlay.empty()) {
        std::cerr << "parapick detect: --overlay takes one image, not " << opt.frame << "\n";
        return kExitBadInput;
      }
    }
    int frames = 0, found = 0;
    for (;;) {
      cv::Mat frame;
      if (!many)
        frame = drivers::read_frame(opt.frame);
      else {
        try {
          frame =
              source->frame_after(std::chrono::steady_clock::now(), std::chrono::seconds(5)).bgr;
        } catch (const ports::CameraError&) {
          if (frames == 0) throw;
          break;  // the recorded frames are used up
        }
      }
      const std::string name = many ? fmt::format("{} frame {}", opt.frame, frames + 1) : opt.frame;
      if (frame.cols != cell.camera.width_px || frame.rows != cell.camera.height_px) {
        std::cerr << fmt::format(
            "parapick detect: {}: {}x{} px does not match camera.image_size_px [{}, {}] in {}\n",
            name, frame.cols, frame.rows, cell.camera.width_px, cell.camera.height_px, opt.cell);
        return kExitBadInput;
      }
      const vision::FrameReport report = vision::analyse_frame(detector, frame, entry->spec, goal);
      ++frames;
      found += report.result.found();
      if (!opt.overlay.empty())
        drivers::write_image(opt.overlay,
                             vision::draw_overlay(frame, report, cell.camera, entry->spec));
      if (opt.json) {
        auto j = vision::to_json(report);
        if (many) j.set("frame", frames);
        std::cout << j.dump(many ? -1 : 2) << "\n";  // several frames: one JSON object per line
      } else {
        if (many) std::cout << fmt::format("frame {}: ", frames);
        print_human(report);
      }
      if (!many) break;
    }
    if (many && !opt.json) std::cout << fmt::format("found in {} of {} frames\n", found, frames);
    return found == frames ? kExitOk : kExitNotFound;
  });
}

}  // namespace

void add_detect_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<DetectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Find a marker in an image: corners, pose, depth and the six errors of the paper.\n"
      "Example: parapick detect frame.png --cell config/cell.yaml --job config/jobs/demo.yaml "
      "--marker square --overlay overlay.png");
  cmd->add_option("frame", opt->frame,
                  "Image file (PNG, JPEG, ...) of the camera's size; or images:DIR or video:FILE "
                  "for every frame of a "
                  "recording (one line, or one JSON object per line, per frame)")
      ->required();
  cmd->add_option("--cell", opt->cell, "Cell file (YAML) with the camera section")->required();
  cmd->add_option("--job", opt->job, "Job file (YAML) defining the markers")->required();
  cmd->add_option("--marker", opt->marker, "Name of the marker to find, as in the job file")
      ->required();
  cmd->add_flag("--json", opt->json, "Print the result as JSON (keys in the README)");
  cmd->add_option("--overlay", opt->overlay,
                  "Write the frame with corners, edges, axes and errors drawn on it");
  cmd->add_option("--goal-depth-mm", opt->goal_depth_mm,
                  "h_g for e6 (default: the marker's goal in the job)")
      ->check(CLI::Range(10.0, 5000.0));
  cmd->add_option("--goal-angle-deg", opt->goal_angle_deg,
                  "theta_g for e5 (default: the marker's goal in the job)")
      ->check(CLI::Range(-180.0, 180.0));
  cmd->callback([opt, &exit_code] { exit_code = run_detect(*opt); });
}

}  // namespace parapick::app
