// The job file: what the cell works on — markers; parts (marker, where to look, alignment goal,
// grasp, approach); place targets (marker, where to look, goal, where the part goes); the sequence
// of part -> target operations; and how many cycles.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lib/geometry/pose.hpp"
#include "lib/vision/marker_pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::config {

struct MarkerEntry {
  vision::MarkerSpec spec;
  vision::AlignmentGoal goal;         ///< default goal for this marker (theta_g, h_g)
  cv::Vec3d colour_bgr{40, 40, 200};  ///< how the simulated cell paints it (from the appearance)
};

/// Where the camera first looks for a marker. One of: a tool pose; straight above the expected
/// marker at a height (with `fast`, turned 0.75 degrees about the camera's axis, off the pixel
/// grid: see the sequencer's look_pose); or the marker as the camera should first see it (the
/// paper's starts).
struct LookSpec {
  enum class Kind { tool_pose, height, cam_T_marker };
  Kind kind = Kind::height;
  geometry::Pose base_T_tool = geometry::Pose::Identity();
  double height_mm = 250.0;
  geometry::Pose cam_T_marker = geometry::Pose::Identity();
};

struct Station {  ///< what parts and targets share
  std::string name;
  std::string marker;
  geometry::Pose base_T_marker = geometry::Pose::Identity();  ///< where the marker is expected
  LookSpec look;
  vision::AlignmentGoal goal;
  double approach_mm = 60.0;
};

struct PartEntry : Station {
  geometry::Pose marker_T_grasp =
      geometry::Pose::Identity();  ///< the tool at the grasp, in the marker frame
  double height_mm = 20.0;         ///< the marker is on the part's top, this far above the table
};

struct TargetEntry : Station {
  /// Where the part's marker goes, in the target marker's frame (z points into the table, so a
  /// part of height h sits at z = -h).
  geometry::Pose marker_T_part_marker = geometry::Pose::Identity();
};

struct Operation {
  std::string part;
  std::string target;
};

struct JobConfig {
  std::string source;
  std::vector<MarkerEntry> markers;
  std::vector<PartEntry> parts;
  std::vector<TargetEntry> targets;
  std::vector<Operation> sequence;
  int cycles = 1;
  /// Simulation only: place the parts and targets exactly where the job says (no sim.scatter),
  /// e.g. to start from the paper's published views.
  bool sim_exact_positions = false;
  /// Simulation only, to rehearse failures: parts or targets whose markers are not in the
  /// simulated cell (a removed marker), and moves (1-based, counted per simulated cell) at which
  /// the fake robot reports a fault instead of moving.
  std::vector<std::string> sim_missing;
  std::vector<int> sim_robot_fault_moves;
  /// Moves at which the fake robot throws an error that is not a RobotError (a bug's stand-in).
  std::vector<int> sim_robot_error_moves;
  /// `parapick serve --dry-run` only: the first state-file write of this step kind fails
  /// ("operation_start" or "gripping"), as a full disk or exhausted descriptors would.
  std::string sim_state_write_fails_at;
  /// Rehearsals of a bad release, at the part's first release in each cycle: it
  /// lands shifted in its marker's plane (slipped in the fingers), or it is gone (part_lost).
  struct SimSlip {
    std::string part;
    double x_mm = 0.0, y_mm = 0.0, yaw_deg = 0.0;
  };
  std::vector<SimSlip> sim_slips;
  std::vector<std::string> sim_lost_at_release;

  /// nullptr when there is none of that name.
  const MarkerEntry* find_marker(const std::string& name) const;
  const PartEntry* find_part(const std::string& name) const;
  const TargetEntry* find_target(const std::string& name) const;
  std::string marker_names() const;  ///< "a, b, c", for messages
};

/// Reads and validates a job file. Throws ConfigError naming file, line, column and key.
JobConfig load_job_file(const std::string& path);
/// The same for YAML in memory (the embedded demo); `name` stands for the file in messages.
JobConfig load_job_text(const std::string& name, const std::string& text);

}  // namespace parapick::config
