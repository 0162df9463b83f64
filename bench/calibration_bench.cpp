// Calibration accuracy against the simulation's truth: intrinsics from rendered chessboard views,
// hand-eye from simulated samples with corner noise (every closed-form solver and our refinement).
// Prints figures; asserts nothing. Usage: parapick_calibration_bench [HAND_EYE_TRIALS]
#include <fmt/format.h>

#include <cstdlib>
#include <map>

#include "lib/calib/calibration.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/calibration_views.hpp"

using namespace parapick;

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 50;
  const calib::Chessboard b{9, 6, 20};
  const auto truth = testing::paper_camera();
  fmt::print(
      "intrinsics: 9x6 board (20 mm), true camera ku {:.2f} kv {:.2f} u0 {:.2f} v0 {:.2f}, k1 "
      "-0.06 k2 0.09\n",
      truth.ku, truth.kv, truth.u0, truth.v0);
  fmt::print("  {:>5} {:>5} {:>10} {:>10} {:>9} {:>9} {:>9}\n", "views", "seed", "dku %", "dkv %",
             "du0 px", "dv0 px", "rms px");
  const sim::Renderer renderer(truth, 16);
  // The realistic camera (issue 14, item 5): sRGB, MJPG 85, and a lens focused at 250 mm, as in the
  // shipped cell's dry runs; the board at 380-460 mm is then defocused (sigma 0.7-0.9 px on top of
  // the 0.7 px blur).
  vision::CameraModel srgb = truth;
  srgb.response = vision::Response::srgb();
  const sim::Renderer realistic_renderer(srgb, 16);
  for (const bool realistic : {false, true}) {
    for (int n : {10, 15}) {
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        std::vector<calib::View> views;
        int i = 0;
        for (const auto& v : testing::calibration_views(n)) {
          auto fx = testing::effects(2, 0.7, seed * 100 + static_cast<std::uint64_t>(++i));
          if (realistic) {
            fx.jpeg_quality = 85;
            fx.focus_mm = 250;
          }
          const auto shot = (realistic ? realistic_renderer : renderer)
                                .render(testing::chessboard_scene(b, testing::centred_board(b)),
                                        testing::view_pose(v, truth), fx);
          if (auto c = calib::find_chessboard(shot.bgr, b))
            views.push_back({"v", *c, {}, shot.bgr, 0.3});
        }
        const auto r = calib::calibrate_intrinsics(views, b, truth.width_px, truth.height_px);
        fmt::print("  {:>5} {:>5} {:>+10.4f} {:>+10.4f} {:>+9.3f} {:>+9.3f} {:>9.4f}{}\n",
                   views.size(), seed, 100 * (r.camera.ku / truth.ku - 1),
                   100 * (r.camera.kv / truth.kv - 1), r.camera.u0 - truth.u0,
                   r.camera.v0 - truth.v0, r.rms_px,
                   realistic ? "   sRGB, MJPG 85, focus 250 mm" : "");
      }
    }
  }

  if (calib::have_charuco()) {
    const calib::Charuco cb = calib::parse_charuco("charuco:5x7:30:22:4X4_50");
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      std::vector<calib::View> views;
      int i = 0;
      for (auto v : testing::calibration_views(15)) {
        v.distance_mm += 60;
        const auto shot = renderer.render(
            testing::charuco_scene(cb, testing::centred_charuco(cb)), testing::view_pose(v, truth),
            testing::effects(2, 0.7, seed * 100 + static_cast<std::uint64_t>(++i)));
        if (auto f = calib::find_charuco(shot.bgr, cb))
          views.push_back({"v", f->corners, f->object, shot.bgr, 0.0});
      }
      const auto r = calib::calibrate_intrinsics(views, b, truth.width_px, truth.height_px);
      fmt::print(
          "  {:>5} {:>5} {:>+10.4f} {:>+10.4f} {:>+9.3f} {:>+9.3f} {:>9.4f}   ChArUco 5x7 30/22 "
          "mm\n",
          views.size(), seed, 100 * (r.camera.ku / truth.ku - 1),
          100 * (r.camera.kv / truth.kv - 1), r.camera.u0 - truth.u0, r.camera.v0 - truth.v0,
          r.rms_px);
    }
  }

  // The tone response from the same kind of views (issue 14, item 3): 10 views each, three seeds.
  fmt::print(
      "\nresponse from 10 views (noise 2, blur 0.7 px; the estimate, its best single gamma, the "
      "edges used, the\n"
      "median side offset read as linear and under the estimate):\n");
  fmt::print("  {:<10} {:>5} {:>5} {:<12} {:>7} {:>6} {:>10} {:>10}\n", "truth", "jpeg", "seed",
             "estimate", "gamma", "edges", "linear px", "after px");
  struct Case {
    vision::Response response;
    int jpeg;
    double blur;
  };
  for (const Case& c :
       {Case{vision::Response::linear(), 0, 0.7}, Case{vision::Response::srgb(), 0, 0.7},
        Case{vision::Response::srgb(), 85, 0.7}, Case{vision::Response::srgb(), 85, 1.5},
        Case{vision::Response::power(1.8), 0, 0.7}, Case{vision::Response::power(1.8), 85, 0.7},
        Case{vision::Response::power(2.6), 0, 0.7}, Case{vision::Response::power(2.6), 85, 0.7}}) {
    auto cam = truth;
    cam.response = c.response;
    const sim::Renderer r_cam(cam, 8);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      std::vector<calib::View> views;
      int i = 0;
      for (const auto& v : testing::calibration_views(10)) {
        auto fx = testing::effects(2, c.blur, seed * 100 + static_cast<std::uint64_t>(++i));
        fx.jpeg_quality = c.jpeg;
        const auto shot = r_cam.render(testing::chessboard_scene(b, testing::centred_board(b)),
                                       testing::view_pose(v, cam), fx);
        if (auto corners = calib::find_chessboard(shot.bgr, b))
          views.push_back({"v", *corners, {}, shot.bgr, 0.3});
      }
      const auto r = calib::calibrate_intrinsics(views, b, cam.width_px, cam.height_px);
      const std::string truth_name = c.response.describe() + (c.blur > 1 ? " b1.5" : "");
      if (!r.response) {
        fmt::print("  {:<10} {:>5} {:>5} (none)\n", truth_name, c.jpeg, seed);
        continue;
      }
      fmt::print("  {:<10} {:>5} {:>5} {:<12} {:>7.3f} {:>6} {:>+10.4f} {:>+10.4f}\n", truth_name,
                 c.jpeg, seed, r.response->response.describe(), r.response->gamma,
                 r.response->edges, r.response->linear_offset_px, r.response->residual_px);
    }
  }

  fmt::print(
      "\nhand-eye: 10 samples, corners with 0.5 px Gaussian noise, exact robot poses, {} trials\n",
      trials);
  const geometry::Pose base_T_board = geometry::pose_from_xyzabc({480, -30, 0, 180, 0, 20});
  const geometry::Pose tool_T_cam =
      geometry::pose_from_xyzabc({98.5, 1.2, -111.0, 0.8, -0.6, 90.4});
  std::map<std::string, std::vector<std::pair<double, double>>> errors;
  for (int t = 0; t < trials; ++t) {
    const auto samples = testing::hand_eye_samples(b, base_T_board, tool_T_cam, truth, 0.5,
                                                   static_cast<std::uint64_t>(t + 1));
    const auto r = calib::calibrate_hand_eye(samples, b, truth);
    auto err = [&](const geometry::Pose& p) {
      return std::pair{(p.translation() - tool_T_cam.translation()).norm(),
                       geometry::rad_to_deg(
                           geometry::rotation_angle_between(p.rotation(), tool_T_cam.rotation()))};
    };
    for (const auto& s : r.solutions) errors[s.method].push_back(err(s.tool_T_cam));
    errors["refined (ours)"].push_back(err(r.tool_T_cam));
  }
  fmt::print("  {:<16} {:>10} {:>10} {:>11} {:>11}\n", "method", "mean mm", "max mm", "mean deg",
             "max deg");
  for (const auto& [name, e] : errors) {
    double smm = 0, mmm = 0, sdeg = 0, mdeg = 0;
    for (const auto& [mm, deg] : e)
      smm += mm, sdeg += deg, mmm = std::max(mmm, mm), mdeg = std::max(mdeg, deg);
    fmt::print("  {:<16} {:>10.3f} {:>10.3f} {:>11.4f} {:>11.4f}\n", name, smm / e.size(), mmm,
               sdeg / e.size(), mdeg);
  }
}
