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
