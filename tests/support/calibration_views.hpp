// Rendered chessboard views for calibration tests and benchmarks: the board centred on the world
// origin (world = board plane, z into the board), seen from a spread of distances, tilts and image
// positions, through a true camera.
#pragma once

#include <random>
#include <vector>

#include "lib/calib/calibration.hpp"
#include "lib/calib/chessboard.hpp"
#include "lib/sim/renderer.hpp"
#include "tests/support/views.hpp"

namespace parapick::testing {

/// world_T_board for a board whose centre is at the world origin.
inline geometry::Pose centred_board(const calib::Chessboard& b) {
  geometry::Pose p = geometry::Pose::Identity();
  p.translation() =
      Eigen::Vector3d(-(b.cols - 1) * b.square_mm / 2, -(b.rows - 1) * b.square_mm / 2, 0);
  return p;
}

inline sim::Scene chessboard_scene(const calib::Chessboard& b,
                                   const geometry::Pose& world_T_board) {
  sim::Scene scene = single_marker_scene(square_spec());
  scene.patches.clear();
  scene.table.colour_bgr = {120, 124, 122};
  for (auto& p : sim::chessboard_patches(b.cols, b.rows, b.square_mm, world_T_board))
    scene.patches.push_back(std::move(p));
  return scene;
}

/// A ChArUco board centred on the world origin, drawn as flat rectangles (lib/calib
/// charuco_drawing).
inline geometry::Pose centred_charuco(const calib::Charuco& b) {
  geometry::Pose p = geometry::Pose::Identity();
  p.translation() = Eigen::Vector3d(-b.cols * b.square_mm / 2, -b.rows * b.square_mm / 2, 0);
  return p;
}

inline sim::Scene charuco_scene(const calib::Charuco& b, const geometry::Pose& world_T_board) {
  sim::Scene scene = single_marker_scene(square_spec());
  scene.patches.clear();
  scene.table.colour_bgr = {120, 124, 122};
  auto patch = [&](double x0, double y0, double x1, double y1, int layer, double grey) {
    sim::Patch p;
    p.name = "charuco";
    p.layer = layer;
    geometry::Pose board_T_rect = geometry::Pose::Identity();
    board_T_rect.translation() = Eigen::Vector3d((x0 + x1) / 2, (y0 + y1) / 2, 0);
    p.world_T_patch = world_T_board * board_T_rect;
    const double hx = (x1 - x0) / 2, hy = (y1 - y0) / 2;
    p.polygon_mm = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    p.colour_bgr = {grey, grey, grey};
    scene.patches.push_back(p);
  };
  const double m = b.square_mm / 2;  // white margin
  patch(-m, -m, b.cols * b.square_mm + m, b.rows * b.square_mm + m, 0, 235);
  for (const auto& r : calib::charuco_drawing(b))
    patch(r.x0, r.y0, r.x1, r.y1, r.black ? 1 : 2, r.black ? 25 : 235);
  return scene;
}

/// n views (up to 15) covering the image and tilting 15 to 35 degrees in different directions.
inline std::vector<ViewParams> calibration_views(int n = 15) {
  std::vector<ViewParams> v;
  const double offsets[][2] = {{0, 0},     {-130, -330}, {130, -330}, {-130, 330}, {130, 330},
                               {0, -360},  {0, 360},     {-150, 0},   {150, 0},    {-100, -180},
                               {100, 180}, {-100, 200},  {100, -200}, {60, 40},    {-60, -60}};
  for (int i = 0; i < n && i < 15; ++i) {
    ViewParams p;
    p.distance_mm = 380 + 20 * (i % 5);
    p.tilt_deg = i == 0 ? 5 : 15 + 5 * (i % 5);
    p.tilt_axis_deg = 47.0 * i;
    p.yaw_deg = 90 + 10 * ((i % 3) - 1);  // the board's long side along the image's long side
    p.offset_u_px = offsets[i][0];
    p.offset_v_px = offsets[i][1];
    v.push_back(p);
  }
  return v;
}

/// Ten robot poses around a board fixed on the table, the camera on the flange: the corners each
/// sample sees, projected exactly through the true camera and then given Gaussian noise.
inline std::vector<calib::HandEyeSample> hand_eye_samples(const calib::Chessboard& b,
                                                          const geometry::Pose& base_T_board,
                                                          const geometry::Pose& tool_T_cam,
                                                          const vision::CameraModel& camera,
                                                          double noise_px, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<calib::HandEyeSample> samples;
  const auto object = b.object_points();
  for (int i = 0; i < 10; ++i) {
    // Look at the board centre from ~300 mm, tilting 15-30 degrees about varied axes and turning.
    ViewParams v;
    v.distance_mm = 300 + 10 * i;
    v.tilt_deg = 15 + 15 * (i % 2);
    v.tilt_axis_deg = 36.0 * i;
    v.yaw_deg = 90 + 25 * ((i % 3) - 1);
    const geometry::Pose board_T_cam = centred_board(b).inverse() * view_pose(v, camera);
    const geometry::Pose base_T_cam = base_T_board * board_T_cam;
    calib::HandEyeSample s;
    s.name = "sample" + std::to_string(i);
    s.base_T_tool = base_T_cam * tool_T_cam.inverse();
    const geometry::Pose cam_T_board = base_T_cam.inverse() * base_T_board;
    for (const auto& p : object) {
      const Eigen::Vector2d px = camera.project(cam_T_board * Eigen::Vector3d(p.x, p.y, p.z));
      s.corners.emplace_back(static_cast<float>(px.x() + noise(rng)),
                             static_cast<float>(px.y() + noise(rng)));
    }
    samples.push_back(s);
  }
  return samples;
}

}  // namespace parapick::testing
