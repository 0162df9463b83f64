// The simulated cell: the truth behind the dry run. Parts and place targets (each with a marker)
// on a table, an arm whose executed motion differs from the commanded one, a camera on the flange
// whose true intrinsics and mounting differ from the calibrated ones, and a gripper that picks up
// the part it closes on and drops it where it opens.
//
// The world frame is the robot base frame; the table top is z = 0. The robot side sees only
// nominal poses (what the controller believes); render() and the truth accessors see the real
// ones. Thread-safety: all members lock one mutex, so the fake robot and the simulated camera may
// run on different threads.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"
#include "lib/sim/renderer.hpp"
#include "lib/sim/scene.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::sim {

/// How the real arm differs from its model. Systematic: positions scale about `origin_mm` by
/// (1 + scale) and the orientation turns by `rotation_rad_per_mm` per mm from the origin; random:
/// Gaussian repeatability noise per move.
struct KinematicError {
  double scale = 0.005;
  double rotation_rad_per_mm = 1.5e-5;
  Eigen::Vector3d origin_mm{0.0, 0.0, 0.0};
  double repeat_mm = 0.01;
  double repeat_deg = 0.005;
};

struct MotionTime {
  double speed_mm_s = 250.0;
  double speed_deg_s = 60.0;
  double settle_s = 0.15;
};

struct SimParams {
  vision::CameraModel true_camera;
  geometry::Pose tool_T_cam_true = geometry::Pose::Identity();
  KinematicError kinematics;
  MotionTime motion;
  ImageEffects effects;
  Table table;
  double grasp_capture_mm = 12.0;  ///< the gripper takes a part whose marker centre is this close
  std::uint64_t seed = 1;
  /// A renderer for true_camera to share between worlds (its ray table takes a while to build);
  /// built by the world when empty.
  std::shared_ptr<const Renderer> renderer;
};

struct SimObject {
  std::string name;
  bool is_part = false;  ///< parts can be picked; targets are markers on the table
  vision::MarkerSpec spec;
  cv::Vec3d colour_bgr{40, 40, 200};
  double height_mm = 0.0;  ///< parts: the marker is on top, this high above the table
  geometry::Pose base_T_marker = geometry::Pose::Identity();  ///< truth
  bool held = false;
  geometry::Pose tool_T_marker =
      geometry::Pose::Identity();  ///< while held, in the true tool frame
};

class SimWorld {
 public:
  SimWorld(SimParams params, const geometry::Pose& base_T_tool_start);

  void add_object(SimObject object);
  /// Fixed patches that are neither parts nor targets (a calibration board on the table).
  void add_scenery(std::vector<Patch> patches);
  /// Takes an object out of the world (a marker removed mid-alignment). False if unknown.
  bool remove_object(const std::string& name);
  /// Puts an object elsewhere on the table (an operator restocking the supply). False if it is
  /// unknown or held: a part in the gripper stays there.
  bool move_object(const std::string& name, const geometry::Pose& base_T_marker);

  // --- the robot's side
  geometry::Pose nominal_base_T_tool() const;
  /// Executes a commanded move with the kinematic error; returns the simulated duration in s.
  double command_move(const geometry::Pose& base_T_tool);
  /// Closes the gripper; returns the name of the part it took, if any.
  std::optional<std::string> close_gripper();
  /// Opens it; a held part falls flat onto the table below the tool.
  void open_gripper();
  /// Rehearsals of a bad release, each for the next release of `part` only: it lands shifted by
  /// (x, y mm, turn rad) in its marker's plane (it slipped in the fingers), or it is gone (it fell
  /// out of reach, or stuck to a finger and dropped on the way up).
  void slip_at_next_release(const std::string& part, double x_mm, double y_mm, double yaw_rad);
  void lose_at_next_release(const std::string& part);
  bool gripper_closed() const;

  // --- the camera's side
  /// One frame, with its own sensor noise. Frames taken while nothing moved (no move, grip,
  /// release or change of objects since the last one) develop the same exposure again: the
  /// expensive part of rendering is done once per stop, not once per frame.
  Rendered render() const;

  // --- the truth
  geometry::Pose true_base_T_tool() const;
  geometry::Pose true_base_T_cam() const;
  std::optional<SimObject> object(const std::string& name) const;
  double simulated_time_s() const;
  const SimParams& params() const { return params_; }
  /// The renderer (immutable, shareable): pass it in SimParams::renderer to build another world
  /// of the same camera without building the ray table again.
  std::shared_ptr<const Renderer> renderer() const { return renderer_; }

 private:
  geometry::Pose executed(const geometry::Pose& commanded);
  geometry::Pose held_marker_pose(const SimObject& o) const;
  Scene scene_locked() const;

  mutable std::mutex mutex_;
  SimParams params_;
  std::shared_ptr<const Renderer> renderer_;
  std::mt19937_64 rng_;
  geometry::Pose nominal_tool_;
  geometry::Pose true_tool_;
  std::vector<SimObject> objects_;
  std::vector<Patch> scenery_;
  std::map<std::string, geometry::Pose> slips_;  ///< next release: marker_T_slipped
  std::set<std::string> losses_;                 ///< next release: gone
  bool gripper_closed_ = false;
  double time_s_ = 0.0;
  mutable std::uint64_t frames_ = 0;
  std::uint64_t generation_ = 0;  ///< bumped by every change to what the camera sees
  mutable std::uint64_t exposure_generation_ = 0;
  mutable std::shared_ptr<const Exposure>
      exposure_;  ///< the last one made, of exposure_generation_
};

}  // namespace parapick::sim
