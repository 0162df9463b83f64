#include "lib/sim/scene.hpp"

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

}  // namespace parapick::sim

namespace parapick::sim {

std::vector<Patch> chessboard_patches(int cols, int rows, double square_mm, const geometry::Pose& world_T_board,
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
