// The two starts of the paper's Section 4: the marker's pose in the first camera view (cTw, as
// printed, its rotation re-orthonormalised), the goal depth, the marker's side, and the number of
// fine moves the paper reports. For the alignment benchmarks.
#pragma once

#include <array>

#include "lib/geometry/pose.hpp"

namespace parapick::testing {

struct PaperStart {
  const char* label;
  geometry::Pose cam_T_marker;
  double goal_mm;
  double side_mm;
  int paper_fine_moves;
};

inline std::array<PaperStart, 2> paper_starts() {
  Eigen::Matrix3d r1, r2;
  r1 << 0.926577, 0.327094, -0.185648, -0.209547, 0.858864, 0.467378, 0.312323, -0.394159, 0.864346;
  r2 << 0.987708, -0.001122, -0.156303, -0.108232, 0.716561, -0.689076, 0.112774, 0.697523,
      0.707632;
  return {PaperStart{
              "paper exp. 1 (cTw of Sec. 4, h_g 200 mm, 50 mm square)",
              geometry::make_pose(geometry::nearest_rotation(r1), {61.5127, -121.6251, 474.4364}),
              200, 50, 8},
          PaperStart{
              "paper exp. 2 (cTw of Sec. 4, h_g 300 mm, 60 mm square)",
              geometry::make_pose(geometry::nearest_rotation(r2), {122.4860, -153.3283, 564.0036}),
              300, 60, 7}};
}

}  // namespace parapick::testing
