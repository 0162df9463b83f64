#include "lib/sim/world.hpp"

#include <cmath>

namespace parapick::sim {

using Eigen::Vector3d;
using geometry::Pose;

SimWorld::SimWorld(SimParams params, const Pose& base_T_tool_start)
    : params_(std::move(params)),
      renderer_(params_.renderer ? params_.renderer
                                 : std::make_shared<const Renderer>(params_.true_camera)),
      rng_(params_.seed),
      nominal_tool_(base_T_tool_start),
      true_tool_(base_T_tool_start) {
  if (!params_.table.baked) bake_texture(params_.table);
  true_tool_ = executed(base_T_tool_start);
}

void SimWorld::add_object(SimObject object) {
  std::lock_guard lock(mutex_);
  ++generation_;
  objects_.push_back(std::move(object));
}

bool SimWorld::remove_object(const std::string& name) {
  std::lock_guard lock(mutex_);
  ++generation_;
  for (auto it = objects_.begin(); it != objects_.end(); ++it)
    if (it->name == name) {
      objects_.erase(it);
      return true;
    }
  return false;
}

bool SimWorld::move_object(const std::string& name, const Pose& base_T_marker) {
  std::lock_guard lock(mutex_);
  ++generation_;
  for (auto& o : objects_)
    if (o.name == name) {
      if (o.held) return false;
      o.base_T_marker = base_T_marker;
      return true;
    }
  return false;
}

Pose SimWorld::executed(const Pose& commanded) {
  const auto& k = params_.kinematics;
  const Vector3d d = commanded.translation() - k.origin_mm;
  std::normal_distribution<double> n(0.0, 1.0);
  const Vector3d jitter = k.repeat_mm * Vector3d(n(rng_), n(rng_), n(rng_));
  const Vector3d position = k.origin_mm + (1.0 + k.scale) * d + jitter;
  // A smooth, pose-dependent orientation error, as joint offsets would give.
  const Vector3d axis_err =
      k.rotation_rad_per_mm * d.cross(Vector3d(0.3, 0.5, 0.8).normalized()) +
      geometry::deg_to_rad(k.repeat_deg) * Vector3d(n(rng_), n(rng_), n(rng_));
  const Eigen::Matrix3d r_err =
      axis_err.norm() > 0 ? Eigen::AngleAxisd(axis_err.norm(), axis_err.normalized()).matrix()
                          : Eigen::Matrix3d::Identity();
  return geometry::make_pose(r_err * commanded.linear(), position);
}

Pose SimWorld::nominal_base_T_tool() const {
  std::lock_guard lock(mutex_);
  return nominal_tool_;
}

Pose SimWorld::true_base_T_tool() const {
  std::lock_guard lock(mutex_);
  return true_tool_;
}

Pose SimWorld::true_base_T_cam() const {
  std::lock_guard lock(mutex_);
  return true_tool_ * params_.tool_T_cam_true;
}

double SimWorld::command_move(const Pose& target) {
  std::lock_guard lock(mutex_);
  ++generation_;
  const double dist = (target.translation() - nominal_tool_.translation()).norm();
  const double angle = geometry::rad_to_deg(
      geometry::rotation_angle_between(target.linear(), nominal_tool_.linear()));
  const auto& m = params_.motion;
  const double duration = std::max(dist / m.speed_mm_s, angle / m.speed_deg_s) + m.settle_s;
  nominal_tool_ = target;
  true_tool_ = executed(target);
  time_s_ += duration;
  return duration;
}

Pose SimWorld::held_marker_pose(const SimObject& o) const {
  return true_tool_ * o.tool_T_marker;
}

std::optional<std::string> SimWorld::close_gripper() {
  std::lock_guard lock(mutex_);
  ++generation_;
  gripper_closed_ = true;
  // The tool's z axis points into the part: the part under the fingers is the one whose marker
  // centre is nearest the tool's axis, within reach.
  SimObject* best = nullptr;
  double best_d = params_.grasp_capture_mm;
  for (auto& o : objects_) {
    if (!o.is_part || o.held) continue;
    const Vector3d in_tool = true_tool_.inverse() * o.base_T_marker.translation();
    const double lateral = std::hypot(in_tool.x(), in_tool.y());
    if (lateral < best_d && std::abs(in_tool.z()) < 40.0) {
      best_d = lateral;
      best = &o;
    }
  }
  if (!best) return std::nullopt;
  best->held = true;
  best->tool_T_marker = true_tool_.inverse() * best->base_T_marker;
  return best->name;
}

void SimWorld::open_gripper() {
  std::lock_guard lock(mutex_);
  ++generation_;
  gripper_closed_ = false;
  std::string released;
  for (auto& o : objects_) {
    if (!o.held) continue;
    o.held = false;
    released = o.name;
    // It falls flat onto the table: keep the position in x, y and the turn about the vertical.
    Pose p = held_marker_pose(o);
    if (const auto slip = slips_.find(o.name); slip != slips_.end()) {
      p = p * slip->second;
      slips_.erase(slip);
    }
    const Eigen::Matrix3d r = p.linear();
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    // Face up: the marker's z points down into the part (abc 180, 0, C).
    const Eigen::Matrix3d flat = geometry::rot_z(yaw) * geometry::rot_x(std::numbers::pi);
    o.base_T_marker =
        geometry::make_pose(flat, {p.translation().x(), p.translation().y(), o.height_mm});
  }
  std::erase_if(objects_, [&](const SimObject& o) {
    return o.name == released && losses_.erase(o.name) > 0;
  });
}

void SimWorld::slip_at_next_release(const std::string& part, double x_mm, double y_mm,
                                    double yaw_rad) {
  std::lock_guard lock(mutex_);
  slips_[part] = geometry::make_pose(geometry::rot_z(yaw_rad), {x_mm, y_mm, 0.0});
}

void SimWorld::lose_at_next_release(const std::string& part) {
  std::lock_guard lock(mutex_);
  losses_.insert(part);
}

bool SimWorld::gripper_closed() const {
  std::lock_guard lock(mutex_);
  return gripper_closed_;
}

std::optional<SimObject> SimWorld::object(const std::string& name) const {
  std::lock_guard lock(mutex_);
  for (const auto& o : objects_)
    if (o.name == name) {
      SimObject copy = o;
      if (o.held) copy.base_T_marker = held_marker_pose(o);
      return copy;
    }
  return std::nullopt;
}

double SimWorld::simulated_time_s() const {
  std::lock_guard lock(mutex_);
  return time_s_;
}

void SimWorld::add_scenery(std::vector<Patch> patches) {
  std::lock_guard lock(mutex_);
  ++generation_;
  for (auto& p : patches) scenery_.push_back(std::move(p));
}

Scene SimWorld::scene_locked() const {
  Scene scene;
  scene.table = params_.table;
  scene.patches = scenery_;
  for (const auto& o : objects_) {
    const Pose base_T_marker = o.held ? held_marker_pose(o) : o.base_T_marker;
    if (o.is_part) {
      // The part's top face around the marker, a hair below it so the marker is drawn on top.
      Patch top;
      top.name = o.name + ".top";
      const double margin = 8.0;
      for (const auto& c : o.spec.corners_mm) {
        const Eigen::Vector2d dir = c.normalized();
        top.polygon_mm.push_back(c + margin * std::sqrt(2.0) * dir);
      }
      top.colour_bgr = {150, 175, 195};
      top.world_T_patch =
          base_T_marker * geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, 0.3});
      scene.patches.push_back(top);
    }
    auto patches = marker_patches(o.spec, base_T_marker, o.colour_bgr,
                                  o.is_part ? cv::Vec3d(150, 175, 195) : params_.table.colour_bgr);
    patches[0].name = o.name;
    for (auto& p : patches) scene.patches.push_back(std::move(p));
  }
  return scene;
}

Rendered SimWorld::render() const {
  Scene scene;
  Pose world_T_cam;
  ImageEffects fx = params_.effects;
  std::uint64_t generation = 0;
  std::shared_ptr<const Exposure> exposure;
  {
    std::lock_guard lock(mutex_);
    generation = generation_;
    if (exposure_ && exposure_generation_ == generation) {
      exposure = exposure_;
    } else {
      scene = scene_locked();
      world_T_cam = true_tool_ * params_.tool_T_cam_true;
    }
    // New sensor noise for every frame, reproducible from the seed and the simulated clock.
    fx.noise_seed =
        params_.effects.noise_seed + static_cast<std::uint64_t>(time_s_ * 1000.0) + frames_++;
  }
  if (!exposure) {
    // Outside the lock: the robot's side must not wait for the camera's.
    exposure = std::make_shared<const Exposure>(renderer_->expose(scene, world_T_cam, fx));
    std::lock_guard lock(mutex_);
    if (generation_ == generation) {
      exposure_ = exposure;
      exposure_generation_ = generation;
    }
  }
  return renderer_->develop(*exposure, fx);
}

}  // namespace parapick::sim
