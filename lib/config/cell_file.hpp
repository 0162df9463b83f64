// The cell file: how this cell is configured — camera, hand-eye calibration, robot connection,
// gripper, alignment strategy and gains, limits, recovery policy, logging, and the simulated
// cell used by --dry-run. Units in every key's name; durations in seconds in YAML, std::chrono
// inside.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "lib/config/capture_config.hpp"
#include "lib/config/check_config.hpp"
#include "lib/config/hiwin_config.hpp"
#include "lib/config/log_policy.hpp"
#include "lib/config/recovery_policy.hpp"
#include "lib/control/alignment.hpp"
#include "lib/control/learned_correction.hpp"
#include "lib/control/placement_offset.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/sim/world.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::config {

struct RobotConfig {
  std::string driver = "fake";  ///< "fake" (the simulated cell) or "hiwin" (the `hiwin:` section)
  std::chrono::milliseconds move_timeout{30000};  ///< longest a single move may take
  std::chrono::milliseconds gripper_timeout{3000};
  std::chrono::milliseconds settle{150};  ///< wait after a move before using a frame
  geometry::Pose base_T_tool_home = geometry::Pose::Identity();  ///< where a job starts and ends
};

struct Limits {
  Eigen::Vector3d workspace_min_mm{150, -450, -10};  ///< tool position box in the base frame
  Eigen::Vector3d workspace_max_mm{750, 450, 700};
  double max_coarse_step_mm = 500, max_coarse_step_deg = 90;  ///< per coarse move
  double max_fine_step_mm = 40, max_fine_step_deg = 15;       ///< per fine move
  /// per transfer to a configured pose (a station's look pose, home): what a job may ask of the arm
  /// without vision. Large, but never unbounded: a wrong home or look pose fails the check.
  double max_transfer_step_mm = 1200, max_transfer_step_deg = 180;
  std::chrono::milliseconds frame_timeout{2000};

  bool in_workspace(const Eigen::Vector3d& p_mm) const {
    return (p_mm.array() >= workspace_min_mm.array()).all() &&
           (p_mm.array() <= workspace_max_mm.array()).all();
  }
};

/// The simulated cell's truth: how the real cell differs from this configuration.
struct SimConfig {
  std::optional<vision::CameraModel> true_camera;  ///< default: exactly the configured camera
  geometry::Pose hand_eye_error =
      geometry::Pose::Identity();  ///< true tool_T_cam = configured * this
  sim::KinematicError kinematics;
  sim::MotionTime motion;
  double time_scale = 0.0;  ///< 0: moves take no wall time; 1: real time
  sim::ImageEffects effects;
  sim::Table table;
  double scatter_mm = 0.0;   ///< parts and targets lie up to this far from where the job says
  double scatter_deg = 0.0;  ///< and turned up to this much
  std::uint64_t seed = 1;
  std::optional<geometry::Pose> reference_marker_at;  ///< base_T_marker of check.marker in dry runs
};

/// What `parapick serve` may do by itself (the `service:` section).
struct ServiceConfig {
  /// After a crash while running (not after a stop, an abort or a fault), resume without an
  /// operator's `start`: only when the robot link and the camera are healthy and no part may be
  /// held. Default false ("operator"): nothing moves after a restart until `parapick ctl start`.
  bool resume_after_crash_automatic = false;
};

/// Live figures for Prometheus (the `metrics:` section, drivers/metrics). Absent: off.
struct MetricsConfig {
  /// Where GET /metrics is served: "A.B.C.D:PORT" exactly as written (common::parse_listen_address,
  /// IPv4 only); nothing else is ever bound. Empty: no listener.
  std::string listen;
};

/// Where the part lands (the `placement:` section).
struct PlacementConfig {
  /// Align to a target from the view that sees the part's marker, once released, as the pick
  /// goal saw it (equal_view_goal in lib/cell/sequencer.hpp): the rotation part of the hand-eye
  /// error then cancels between pick and place as its translation part always does. The target's
  /// own goal is used where no such view exists (a place offset with a lateral or tilted part).
  bool equal_view = true;
  /// The look after release: back at the pose that aligned to the target, the camera measures the
  /// part's marker against where it should be (the target as measured from that same pose, times
  /// the job's `place`); the hand-eye error drops out. Beyond the tolerance: placed_off; not seen:
  /// part_lost (the cell file's recovery says what follows).
  bool verify = true;
  double tolerance_mm = 0.3;   ///< in the target's plane
  double tolerance_deg = 0.5;  ///< about the target's normal
  /// Feed the measured offsets forward into the next release (control/placement_offset.hpp);
  /// needs verify. `learn.enabled` mirrors `learn`.
  control::PlacementLearnConfig learn;
};

struct CellConfig {
  std::string source;
  /// Settings the file gives that no longer do anything, each as a message naming the file, line
  /// and key: the caller logs them as warnings. A former setting is not a reason to refuse a cell.
  std::vector<std::string> notices;
  /// `cell_name`: which cell this is, in every event it logs (the `cell` key) and in `parapick
  /// review --by-cell`. [A-Za-z0-9._-], 1 to 64; default the host name.
  std::string cell_name;
  vision::CameraModel camera;
  CaptureConfig capture;  ///< where frames come from on the real cell
  vision::DetectorOptions detector;
  geometry::Pose tool_T_cam = geometry::Pose::Identity();  ///< hand-eye calibration
  RobotConfig robot;
  HiwinConfig hiwin;  ///< used when robot.driver is "hiwin"
  control::AlignmentConfig alignment;
  control::LearnConfig learn;  ///< strategy.learn: the fast strategy's steady-state correction
  int frames_per_look = 1;     ///< frames averaged at each stop (fast strategy)
  int detection_attempts = 3;  ///< new frames tried before "not found" at one stop
  Limits limits;
  RecoveryPolicy recovery;
  LogPolicy logging;                 ///< the event log and failure snapshots (log_policy.hpp)
  std::optional<CheckConfig> check;  ///< the calibration check (parapick check)
  ServiceConfig service;
  MetricsConfig metrics;
  PlacementConfig placement;
  SimConfig sim;
};

/// Reads and validates a cell file. Throws ConfigError naming file, line, column and key.
CellConfig load_cell_file(const std::string& path);
/// The same for YAML in memory (the embedded demo); `name` stands for the file in messages.
CellConfig load_cell_text(const std::string& name, const std::string& text);

}  // namespace parapick::config
