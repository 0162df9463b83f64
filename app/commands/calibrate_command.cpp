// parapick calibrate camera --board chessboard:COLSxROWS:SQUARE_MM IMAGES... [--json] [--write
// CELL.yaml] parapick calibrate hand-eye --cell CELL.yaml --board B (--samples SAMPLES.yaml |
// --collect POSES.yaml
//                             --out DIR --dry-run [--board-at X,Y,Z,A,B,C]) [--json] [--write]
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "lib/calib/calibration.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/cell_file_edit.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/samples_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::app {

namespace {

using common::Json;

struct CalibrateOptions {
  std::string board;
  std::vector<std::string> images;
  bool json = false;
  std::string write;
  std::string cell;
  std::string samples;
  std::string collect;
  std::string out;
  bool dry_run = false;
  std::vector<double> board_at;
  bool write_cell = false;
};

Json pose_json(const geometry::Pose& p) {
  const auto x = geometry::xyzabc_from_pose(p);
  Json j = Json::object();
  j.set("xyz_mm", Json::array({x.x_mm, x.y_mm, x.z_mm}))
      .set("abc_deg", Json::array({x.a_deg, x.b_deg, x.c_deg}));
  return j;
}

std::string pose_text(const geometry::Pose& p) {
  const auto x = geometry::xyzabc_from_pose(p);
  return fmt::format("xyz_mm [{:.3f}, {:.3f}, {:.3f}], abc_deg [{:.4f}, {:.4f}, {:.4f}]", x.x_mm,
                     x.y_mm, x.z_mm, x.a_deg, x.b_deg, x.c_deg);
}

int calibrate_camera(const CalibrateOptions& opt) {
  const bool charuco = opt.board.rfind("charuco:", 0) == 0;
  const calib::Chessboard board = charuco ? calib::Chessboard{} : calib::parse_board(opt.board);
  const calib::Charuco charuco_board = charuco ? calib::parse_charuco(opt.board) : calib::Charuco{};
  std::vector<calib::View> views;
  std::vector<std::string> missed;
  int width = 0, height = 0;
  for (const auto& path : opt.images) {
    const cv::Mat image = drivers::read_frame(path);
    if (width == 0) width = image.cols, height = image.rows;
    if (image.cols != width || image.rows != height) {
      std::cerr << fmt::format(
          "parapick calibrate camera: {}: {}x{} px, but the first image is {}x{} px: one camera, "
          "one size\n",
          path, image.cols, image.rows, width, height);
      return kExitBadInput;
    }
    if (charuco) {
      if (auto v = calib::find_charuco(image, charuco_board))
        views.push_back({path, v->corners, v->object, image, 0.0});
      else
        missed.push_back(path);
    } else if (auto corners = calib::find_chessboard(image, board)) {
      views.push_back({path, *corners, {}, image, 0.3});
    } else {
      missed.push_back(path);
    }
  }
  if (views.size() < 3) {
    std::cerr << fmt::format(
        "parapick calibrate camera: the board {} was found in {} of {} images: at least 3 are "
        "needed\n",
        opt.board, views.size(), opt.images.size());
    return kExitNotFound;
  }
  const calib::IntrinsicsResult r = calib::calibrate_intrinsics(views, board, width, height);
  std::vector<std::string> warnings = r.warnings;
  for (const auto& m : missed)
    warnings.push_back(m + ": the board was not found (whole board in view, in focus?)");

  if (!opt.write.empty()) {
    const std::string text = config::with_camera_calibration(
        opt.write, common::read_file(opt.write), r.camera, r.response.has_value());
    common::write_file_atomically(opt.write, text);
  }
  if (opt.json) {
    Json j = Json::object();
    Json d = Json::array();
    for (double v : r.camera.distortion) d.push(v);
    Json per = Json::array();
    for (std::size_t i = 0; i < views.size(); ++i) {
      Json v = Json::object();
      v.set("image", views[i].name).set("rms_px", r.view_rms_px[i]);
      per.push(v);
    }
    Json w = Json::array();
    for (const auto& s : warnings) w.push(s);
    j.set("image_size_px", Json::array({double(width), double(height)}));
    j.set("ku", r.camera.ku)
        .set("kv", r.camera.kv)
        .set("gamma", r.camera.gamma)
        .set("u0", r.camera.u0)
        .set("v0", r.camera.v0);
    j.set("distortion", d)
        .set("rms_px", r.rms_px)
        .set("views", per)
        .set("views_used", static_cast<int>(views.size()));
    j.set("coverage", r.coverage).set("tilt_spread_deg", r.tilt_spread_deg).set("warnings", w);
    if (r.response) {
      const auto& e = *r.response;
      if (e.response.kind == vision::Response::Kind::gamma)
        j.set("response", Json::object().set("gamma", e.response.gamma));
      else
        j.set("response", config::response_yaml(e.response));
      j.set("response_fit", Json::object()
                                .set("gamma", e.gamma)
                                .set("edges", e.edges)
                                .set("residual_px", e.residual_px)
                                .set("linear_offset_px", e.linear_offset_px));
    }
    if (!opt.write.empty()) j.set("written_to", opt.write);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout
        << fmt::format("camera from {} of {} images ({}x{} px), RMS reprojection error {:.3f} px\n",
                       views.size(), opt.images.size(), width, height, r.rms_px)
        << fmt::format(
               "  intrinsics: {{ku: {:.3f}, kv: {:.3f}, gamma: {:.4f}, u0: {:.3f}, v0: {:.3f}}}\n",
               r.camera.ku, r.camera.kv, r.camera.gamma, r.camera.u0, r.camera.v0);
    std::cout << "  distortion: [";
    for (std::size_t i = 0; i < r.camera.distortion.size(); ++i)
      std::cout << (i ? ", " : "") << fmt::format("{:.6f}", r.camera.distortion[i]);
    std::cout << fmt::format("]\n  coverage {:.0f} % of the image, tilt spread {:.1f} degrees\n",
                             100 * r.coverage, r.tilt_spread_deg);
    if (r.response)
      std::cout << fmt::format(
          "  response: {} (best single gamma {:.2f}, from {} edges; read as linear they were "
          "{:+.3f} px off, now {:+.3f} px)\n",
          config::response_yaml(r.response->response), r.response->gamma, r.response->edges,
          r.response->linear_offset_px, r.response->residual_px);
    for (std::size_t i = 0; i < views.size(); ++i)
      std::cout << fmt::format("  {:.3f} px  {}\n", r.view_rms_px[i], views[i].name);
    for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
    if (!opt.write.empty()) std::cout << "written to " << opt.write << " (camera section)\n";
  }
  return kExitOk;
}

/// Drives the robot through the poses and stores an image and the controller's pose at each:
/// DIR/NNN.png and DIR/samples.yaml. In a dry run the simulated cell gets a board on its table.
std::vector<config::PoseSample> collect(const config::CellConfig& cell, const CalibrateOptions& opt,
                                        const calib::Chessboard& board,
                                        std::shared_ptr<sim::SimWorld>& world_out) {
  const auto poses = config::load_poses_file(opt.collect);
  for (std::size_t i = 0; i < poses.size(); ++i) {  // every pose checked before the first move
    const auto& p = poses[i].translation();
    if (!cell.limits.in_workspace(p))
      throw std::invalid_argument(fmt::format(
          "{}: poses[{}] at [{:.1f}, {:.1f}, {:.1f}] mm is outside the workspace box of {}",
          opt.collect, i, p.x(), p.y(), p.z(), cell.source));
  }
  config::JobConfig nothing;
  nothing.source = "(calibration)";
  CellWiring w = wire_cell(cell, nothing, opt.dry_run, "");
  if (w.world) {
    const geometry::Pose base_T_board =
        opt.board_at.empty()
            ? geometry::pose_from_xyzabc({500, -80, 0, 180, 0, 90})
            : geometry::pose_from_xyzabc({opt.board_at[0], opt.board_at[1], opt.board_at[2],
                                          opt.board_at[3], opt.board_at[4], opt.board_at[5]});
    w.world->add_scenery(
        sim::chessboard_patches(board.cols, board.rows, board.square_mm, base_T_board));
  }
  std::filesystem::create_directories(opt.out);
  std::vector<config::PoseSample> samples;
  for (const auto& pose : poses) {
    w.robot->move_ptp(pose, cell.robot.move_timeout);
    const auto frame = w.camera->frame_after(std::chrono::steady_clock::now() + cell.robot.settle,
                                             cell.limits.frame_timeout);
    const std::string name = fmt::format("{:03d}.png", samples.size());
    drivers::write_image((std::filesystem::path(opt.out) / name).string(), frame.bgr);
    samples.push_back({name, w.robot->base_T_tool()});  // where the controller says it is
  }
  common::write_file_atomically((std::filesystem::path(opt.out) / "samples.yaml").string(),
                                config::samples_file_text(samples));
  for (auto& s : samples) s.image = (std::filesystem::path(opt.out) / s.image).string();
  world_out = w.world;
  return samples;
}

int calibrate_hand_eye(const CalibrateOptions& opt) {
  const calib::Chessboard board = calib::parse_board(opt.board);
  const config::CellConfig cell = load_cell(opt.cell);
  if (opt.samples.empty() == opt.collect.empty()) {
    std::cerr << "parapick calibrate hand-eye: give --samples SAMPLES.yaml, or --collect "
                 "POSES.yaml --out DIR\n";
    return kExitBadInput;
  }
  if (!opt.collect.empty() && opt.out.empty()) {
    std::cerr << "parapick calibrate hand-eye: --collect needs --out DIR for the images and "
                 "samples.yaml\n";
    return kExitBadInput;
  }
  if (!opt.collect.empty())
    if (const std::string why = wiring_refusal(cell, opt.cell, opt.dry_run, ""); !why.empty()) {
      std::cerr << "parapick calibrate hand-eye: " << why << "\n";
      return kExitBadInput;
    }
  std::shared_ptr<sim::SimWorld> world;
  config::CellConfig run_cell = cell;
  if (opt.dry_run) run_cell.robot.settle = std::chrono::milliseconds(0);
  const auto samples = opt.collect.empty() ? config::load_samples_file(opt.samples)
                                           : collect(run_cell, opt, board, world);
  std::vector<calib::HandEyeSample> found;
  std::vector<std::string> missed;
  for (const auto& s : samples) {
    const cv::Mat image = drivers::read_frame(s.image);
    if (auto corners = calib::find_chessboard(image, board))
      found.push_back({s.image, s.base_T_tool, *corners});
    else
      missed.push_back(s.image);
  }
  if (found.size() < 3) {
    std::cerr << fmt::format(
        "parapick calibrate hand-eye: the board was found in {} of {} images: at least 3 are "
        "needed\n",
        found.size(), samples.size());
    return kExitNotFound;
  }
  const calib::HandEyeResult r = calib::calibrate_hand_eye(found, board, cell.camera);
  std::vector<std::string> warnings = r.warnings;
  for (const auto& m : missed) warnings.push_back(m + ": the board was not found");
  // In a dry run the simulation knows the truth: say how close the answer is.
  std::optional<std::pair<double, double>> truth_error;
  if (world) {
    const geometry::Pose truth = world->params().tool_T_cam_true;
    truth_error = std::make_pair((r.tool_T_cam.translation() - truth.translation()).norm(),
                                 geometry::rad_to_deg(geometry::rotation_angle_between(
                                     r.tool_T_cam.rotation(), truth.rotation())));
  }
  if (opt.write_cell)
    common::write_file_atomically(
        opt.cell, config::with_hand_eye(opt.cell, common::read_file(opt.cell), r.tool_T_cam));
  if (opt.json) {
    Json j = Json::object();
    j.set("tool_T_cam", pose_json(r.tool_T_cam)).set("method", r.method);
    Json sols = Json::array();
    for (const auto& s : r.solutions) {
      Json o = Json::object();
      o.set("method", s.method).set("tool_T_cam", pose_json(s.tool_T_cam));
      sols.push(o);
    }
    Json per = Json::array();
    for (std::size_t i = 0; i < found.size(); ++i) {
      Json o = Json::object();
      o.set("image", found[i].name)
          .set("residual_mm", r.residual_mm[i])
          .set("residual_deg", r.residual_deg[i]);
      per.push(o);
    }
    Json w = Json::array();
    for (const auto& s : warnings) w.push(s);
    j.set("solutions", sols)
        .set("disagreement_mm", r.disagreement_mm)
        .set("disagreement_deg", r.disagreement_deg);
    j.set("samples", per).set("base_T_board", pose_json(r.base_T_board)).set("warnings", w);
    if (truth_error)
      j.set("sim_truth_error_mm", truth_error->first)
          .set("sim_truth_error_deg", truth_error->second);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("tool_T_cam from {} of {} samples ({}):\n  {}\n", found.size(),
                             samples.size(), r.method, pose_text(r.tool_T_cam));
    std::cout << fmt::format(
        "closed-form solvers disagree with it by up to {:.3f} mm, {:.4f} degrees:\n",
        r.disagreement_mm, r.disagreement_deg);
    for (const auto& s : r.solutions)
      std::cout << fmt::format("  {:<11} {}\n", s.method, pose_text(s.tool_T_cam));
    std::cout << "the fixed board through each sample, against their mean:\n";
    for (std::size_t i = 0; i < found.size(); ++i)
      std::cout << fmt::format("  {:.3f} mm {:.4f} deg  {}\n", r.residual_mm[i], r.residual_deg[i],
                               found[i].name);
    if (truth_error)
      std::cout << fmt::format(
          "dry run: {:.3f} mm and {:.4f} degrees from the simulated cell's true tool_T_cam\n",
          truth_error->first, truth_error->second);
    for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
    if (opt.write_cell) std::cout << "written to " << opt.cell << " (hand_eye.tool_T_cam)\n";
  }
  return kExitOk;
}

template <typename F>
int guarded(const char* what, F&& f) {
  const std::string prefix = fmt::format("parapick calibrate {}", what);
  try {
    return guard_command(prefix, Blame::robot_and_camera, f);
  } catch (const std::invalid_argument& e) {  // a board or sample set the calibration refused
    return command_failed(prefix, e, Blame::input);
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the camera (intrinsics, distortion) and the hand-eye transform tool_T_cam");
  cmd->require_subcommand(1);
  const char* board_help =
      "The board: chessboard:COLSxROWS:SQUARE_MM, inner corners as OpenCV counts them (e.g. "
      "chessboard:9x6:20)";

  CLI::App* cam = cmd->add_subcommand("camera",
                                      "Intrinsics and distortion from 10 or more chessboard "
                                      "images; RMS and per-image residuals, coverage warnings.\n"
                                      "Example: parapick calibrate camera --board "
                                      "chessboard:9x6:20 shots/*.png --write config/cell.yaml");
  cam->add_option(
         "--board", opt->board,
         std::string(board_help) +
             "; or charuco:COLSxROWS:SQUARE_MM:MARKER_MM[:DICT] (squares; OpenCV contrib's aruco" +
             (calib::have_charuco() ? ", present" : ", not in this build") + ")")
      ->required();
  cam->add_option("images", opt->images, "Chessboard images (PNG, JPEG), one camera, one size")
      ->required();
  cam->add_flag("--json", opt->json,
                "Print JSON: ku, kv, gamma (skew), u0, v0, distortion (OpenCV order), response "
                "(linear, srgb or {gamma: G}, "
                "estimated from the board's edges) and response_fit, rms_px, views, warnings");
  cam->add_option("--write", opt->write,
                  "Write the result into this cell file's camera section (other lines kept)");
  cam->callback(
      [opt, &exit_code] { exit_code = guarded("camera", [&] { return calibrate_camera(*opt); }); });

  CLI::App* he =
      cmd->add_subcommand("hand-eye",
                          "tool_T_cam from robot poses with images of a fixed chessboard, with "
                          "every OpenCV solver and a\n"
                          "reprojection refinement; per-sample residuals and solver disagreement.\n"
                          "Example: parapick calibrate hand-eye --cell config/cell.yaml --board "
                          "chessboard:9x6:20 --collect "
                          "config/calibration/hand-eye-poses.yaml --out /tmp/he --dry-run");
  he->add_option("--cell", opt->cell,
                 "Cell file: its camera model (calibrate the camera first) and limits")
      ->required();
  he->add_option("--board", opt->board, board_help)->required();
  he->add_option("--samples", opt->samples,
                 "Samples file: {image, base_T_tool} per sample (see README)");
  he->add_option("--collect", opt->collect,
                 "Poses file: drive the robot through these poses and take the samples");
  he->add_option("--out", opt->out, "With --collect: where the images and samples.yaml go");
  he->add_flag("--dry-run", opt->dry_run,
               "With --collect: the simulated cell of the cell file, a board on its table "
               "(without: the real arm and camera)");
  he->add_option("--board-at", opt->board_at,
                 "With --dry-run: the simulated board's pose X,Y,Z,A,B,C (default "
                 "500,-80,0,180,0,90: centred at 550,0 under the camera at home)")
      ->delimiter(',')
      ->expected(6);
  he->add_flag("--json", opt->json,
               "Print JSON: tool_T_cam, method, solutions, samples' residuals, warnings");
  he->add_flag("--write", opt->write_cell,
               "Write tool_T_cam into the cell file's hand_eye section (other lines kept)");
  he->callback([opt, &exit_code] {
    exit_code = guarded("hand-eye", [&] { return calibrate_hand_eye(*opt); });
  });
}

}  // namespace parapick::app
