#include "tests/support/views.hpp"

#include <cmath>

namespace parapick::testing {

using geometry::deg_to_rad;

vision::CameraModel paper_camera(bool with_distortion) {
  vision::CameraModel c;  // defaults are Table 1
  if (with_distortion) c.distortion = {-0.06, 0.09, 0.0, 0.0, 0.0};
  return c;
}

namespace {
vision::MarkerSpec colour_spec(std::string name, double hue_lo, double hue_hi) {
  vision::MarkerSpec s;
  s.name = std::move(name);
  s.appearance = vision::Appearance::colour_range;
  s.colour = {hue_lo, hue_hi, 0.45, 1.0, 0.2, 1.0};
  return s;
}
}  // namespace

vision::MarkerSpec square_spec(double side_mm) {
  auto s = colour_spec("square", 340, 20);
  s.corners_mm = vision::MarkerSpec::corners_from_size(side_mm, side_mm, 0);
  s.symmetry_deg = 90;
  return s;
}

vision::MarkerSpec rectangle_spec() {
  auto s = colour_spec("rectangle", 190, 250);
  s.corners_mm = vision::MarkerSpec::corners_from_size(70, 45, 0);
  s.symmetry_deg = 180;
  return s;
}

vision::MarkerSpec skewed_spec() {
  auto s = colour_spec("skewed", 80, 150);
  s.corners_mm = vision::MarkerSpec::corners_from_size(60, 40, 20);
  s.symmetry_deg = 180;
  return s;
}

vision::MarkerSpec keyed_spec() {
  vision::MarkerSpec s;
  s.name = "keyed";
  s.corners_mm = vision::MarkerSpec::corners_from_size(50, 50, 0);
  s.appearance = vision::Appearance::dark_on_light;
  s.symmetry_deg = 360;
  s.key = vision::OrientationKey{{-12, -12}, 5};
  return s;
}

geometry::Pose view_pose(const ViewParams& v, const vision::CameraModel& camera) {
  // Start from the goal view (camera axes = marker axes turned by yaw, marker straight ahead), turn
  // the camera about the marker's centre by the tilt, then shift it sideways so the marker lands at
  // the requested pixel offset.
  const Eigen::Vector3d axis(std::cos(deg_to_rad(v.tilt_axis_deg)),
                             std::sin(deg_to_rad(v.tilt_axis_deg)), 0.0);
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(deg_to_rad(v.tilt_deg), axis).matrix();
  // In the camera frame the marker should appear turned by +yaw, so the camera turns by -yaw.
  const Eigen::Matrix3d world_R_cam = tilt * geometry::rot_z(-deg_to_rad(v.yaw_deg));
  const Eigen::Vector3d marker_in_cam(v.offset_u_px / camera.ku * v.distance_mm,
                                      v.offset_v_px / camera.kv * v.distance_mm, v.distance_mm);
  const Eigen::Vector3d t = -(world_R_cam * marker_in_cam);
  return geometry::make_pose(world_R_cam, t);
}

sim::Scene single_marker_scene(const vision::MarkerSpec& spec, const cv::Vec3d& colour_bgr) {
  sim::Scene scene;
  // One baked table for every scene: the same look as the procedural texture, much cheaper.
  static const sim::Table table = [] {
    sim::Table t;
    sim::bake_texture(t);
    return t;
  }();
  scene.table = table;
  // A bordered marker comes with its printed content.
  for (auto& p :
       sim::marker_patches(spec, geometry::Pose::Identity(), colour_bgr, scene.table.colour_bgr))
    scene.patches.push_back(std::move(p));
  return scene;
}

sim::ImageEffects effects(double noise_sigma, double blur_sigma_px, std::uint64_t seed) {
  sim::ImageEffects fx;
  fx.noise_sigma = noise_sigma;
  fx.blur_sigma_px = blur_sigma_px;
  fx.gradient_u = 0.08;
  fx.gradient_v = -0.06;
  fx.vignetting = 0.08;
  fx.noise_seed = seed;
  return fx;
}

}  // namespace parapick::testing
