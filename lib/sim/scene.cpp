#include "lib/sim/scene.hpp"

#include <algorithm>
#include <cstdint>

namespace parapick::sim {

Patch marker_patch(const vision::MarkerSpec& spec, const geometry::Pose& world_T_marker,
                   const cv::Vec3d& colour_bgr) {
  Patch p;
  p.name = spec.name;
  p.is_marker = true;
  p.world_T_patch = world_T_marker;
  p.polygon_mm.assign(spec.corners_mm.begin(), spec.corners_mm.end());
  p.colour_bgr = colour_bgr;
  p.key = spec.key;
  return p;
}

std::vector<Patch> marker_patches(const vision::MarkerSpec& spec,
                                  const geometry::Pose& world_T_marker, const cv::Vec3d& colour_bgr,
                                  const cv::Vec3d& key_colour_bgr, const cv::Vec3d& paper_bgr,
                                  const cv::Vec3d& ink_bgr) {
  std::vector<Patch> out{marker_patch(spec, world_T_marker, colour_bgr)};
  out[0].key_colour_bgr = key_colour_bgr;
  if (!(spec.border_mm > 0)) return out;
  out[0].key.reset();  // a bordered marker's key is in its content
  // Nearer the camera (the marker's -z) by a hair: drawn over the band's inside. 0.02 mm is far
  // below anything the camera resolves.
  auto lifted = [&](double mm) {
    return world_T_marker * geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, -mm});
  };
  const auto inner = vision::content_corners_mm(spec);
  Patch ground;
  ground.name = spec.name + ".content";
  ground.world_T_patch = lifted(0.02);
  ground.polygon_mm.assign(inner.begin(), inner.end());
  ground.colour_bgr = paper_bgr;
  ground.key = spec.key;
  ground.key_colour_bgr = colour_bgr;
  out.push_back(ground);

  // The label, in the content's own coordinates: u along p1->p2, v along p2->p3, both 0..1.
  const Eigen::Vector2d& o = inner[0];
  const Eigen::Vector2d eu = inner[1] - inner[0], ev = inner[3] - inner[0];
  auto at = [&](double u, double v) -> Eigen::Vector2d { return o + u * eu + v * ev; };
  // The key's places in every orientation, and a margin around them, stay clear.
  std::vector<Eigen::Vector2d> keep_clear;
  double clear_mm = 0;
  if (spec.key) {
    for (int shift = 0; shift < 4; ++shift) keep_clear.push_back(vision::key_place_mm(spec, shift));
    clear_mm = 2.0 * spec.key->radius_mm;
  }
  auto block = [&](double u0, double v0, double u1, double v1) {
    Patch b;
    b.name = spec.name + ".label";
    b.world_T_patch = lifted(0.04);
    b.polygon_mm = {at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)};
    b.colour_bgr = ink_bgr;
    // The block's bounding box, and its nearest point to each of the key's places, in mm.
    Eigen::Vector2d lo = b.polygon_mm[0], hi = b.polygon_mm[0];
    for (const auto& q : b.polygon_mm) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    for (const auto& c : keep_clear)
      if ((c.cwiseMax(lo).cwiseMin(hi) - c).norm() < clear_mm) return;
    out.push_back(b);
  };
  // Three lines of "words" whose lengths follow the name, then a 5 x 5 block of code squares.
  std::uint32_t h = 2166136261u;
  for (char ch : spec.name) h = (h ^ static_cast<unsigned char>(ch)) * 16777619u;
  auto next = [&] {
    h = h * 1664525u + 1013904223u;
    return (h >> 8) / 16777216.0;
  };
  for (int line = 0; line < 3; ++line) {
    const double v0 = 0.14 + 0.13 * line, v1 = v0 + 0.08;
    double u = 0.14;
    while (u < 0.8) {
      const double len = 0.08 + 0.16 * next();
      block(u, v0, std::min(u + len, 0.86), v1);
      u += len + 0.05;
    }
  }
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i)
      if (next() < 0.5) block(0.32 + 0.07 * i, 0.55 + 0.07 * j, 0.39 + 0.07 * i, 0.62 + 0.07 * j);
  return out;
}

}  // namespace parapick::sim

namespace parapick::sim {

std::vector<Patch> chessboard_patches(int cols, int rows, double square_mm,
                                      const geometry::Pose& world_T_board,
                                      const std::string& name) {
  std::vector<Patch> out;
  const double s = square_mm;
  auto rect = [](double x0, double y0, double x1, double y1) {
    return std::vector<Eigen::Vector2d>{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  };
  Patch board;
  board.name = name;
  board.world_T_patch = world_T_board;
  board.polygon_mm = rect(-2 * s, -2 * s, (cols + 1) * s, (rows + 1) * s);
  board.colour_bgr = {235, 235, 235};
  out.push_back(board);
  // Squares a = -1..cols-1, b = -1..rows-1 span [a s, (a+1) s] x [b s, (b+1) s]; (-1, -1) is black.
  for (int b = -1; b < rows; ++b)
    for (int a = -1; a < cols; ++a) {
      if (((a + b) % 2 + 2) % 2 != 0) continue;
      Patch sq;
      sq.name = name + "-square";
      sq.layer = 1;
      // Each square in a frame of its own centred on it, so that its polygon stays small.
      geometry::Pose board_T_square = geometry::Pose::Identity();
      board_T_square.translation() = Eigen::Vector3d((a + 0.5) * s, (b + 0.5) * s, 0.0);
      sq.world_T_patch = world_T_board * board_T_square;
      sq.polygon_mm = rect(-s / 2, -s / 2, s / 2, s / 2);
      sq.colour_bgr = {25, 25, 25};
      out.push_back(sq);
    }
  return out;
}

}  // namespace parapick::sim
