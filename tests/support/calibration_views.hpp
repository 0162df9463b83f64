// Rendered chessboard views for calibration tests and benchmarks: the board centred on the world
// origin (world = board plane, z into the board), seen from a spread of distances, tilts and image
// positions, through a true camera.
#pragma once

#include <vector>

#include "lib/calib/chessboard.hpp"
#include "lib/sim/renderer.hpp"
#include "tests/support/views.hpp"

namespace parapick::testing {

/// world_T_board for a board whose centre is at the world origin.
inline geometry::Pose centred_board(const calib::Chessboard& b) {
  geometry::Pose p = geometry::Pose::Identity();
  p.translation() = Eigen::Vector3d(-(b.cols - 1) * b.square_mm / 2, -(b.rows - 1) * b.square_mm / 2, 0);
  return p;
}

inline sim::Scene chessboard_scene(const calib::Chessboard& b, const geometry::Pose& world_T_board) {
  sim::Scene scene = single_marker_scene(square_spec());
  scene.patches.clear();
  scene.table.colour_bgr = {120, 124, 122};
  for (auto& p : sim::chessboard_patches(b.cols, b.rows, b.square_mm, world_T_board)) scene.patches.push_back(std::move(p));
  return scene;
}

/// n views (up to 15) covering the image and tilting 15 to 35 degrees in different directions.
inline std::vector<ViewParams> calibration_views(int n = 15) {
  std::vector<ViewParams> v;
  const double offsets[][2] = {{0, 0},      {-130, -330}, {130, -330}, {-130, 330}, {130, 330},
                               {0, -360},   {0, 360},     {-150, 0},   {150, 0},    {-100, -180},
                               {100, 180},  {-100, 200},  {100, -200}, {60, 40},    {-60, -60}};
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

}  // namespace parapick::testing
