// The sequencer: runs a job through the Robot and Camera ports.
//
// Per operation (part -> target):
//   pick:  look pose -> detect -> coarse -> fine ... -> aligned -> approach, grasp, close, lift
//   place: look pose -> detect -> coarse -> fine ... -> aligned -> approach, release, open, retreat
// A failure ends the alignment with a named Outcome; the cell file's recovery then retries the
// alignment from the look pose, skips the operation, or stops the job. With a part in the gripper
// "skip" becomes "stop" (it cannot start the next pick while holding one). Every commanded pose is
// checked against the workspace box and the step cap before it is sent; a failed check sends
// nothing.
//
// A Truth, when given (the simulated cell), lets reports carry the real errors; the sequencer
// never uses it to decide anything. Thread-safety: run() on one thread; request_stop() from any.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <variant>
#include <optional>
#include <string>
#include <vector>

#include "lib/cell/cell_file.hpp"
#include "lib/cell/events.hpp"
#include "lib/cell/job_file.hpp"
#include "lib/cell/outcome.hpp"
#include "lib/control/alignment.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/robot.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::cell {

/// What only a simulation knows. Poses of objects named as the job's parts and targets.
class Truth {
 public:
  virtual ~Truth() = default;
  /// The marker's pose in the true frame of the camera as it is now.
  virtual std::optional<geometry::Pose> cam_T_marker(const std::string& object) = 0;
  virtual std::optional<geometry::Pose> base_T_marker(const std::string& object) = 0;
};

struct AlignmentReport {
  bool done = false;
  int moves_coarse = 0;
  int moves_fine = 0;
  int attempts = 0;
  std::vector<double> compute_ms;  ///< detection + control time of every step
  /// The marker's true error in the frame the grasp (or release) is computed in.
  std::optional<control::PoseResidual> truth;
};

struct PlaceReport : AlignmentReport {
  std::optional<double> placed_error_mm;  ///< where the part ended up against where it should be
  std::optional<double> placed_yaw_deg;
};

struct OperationReport {
  int cycle = 0;
  int index = 0;
  std::string part, target;
  Outcome outcome = Outcome::ok;
  std::string detail;
  double duration_s = 0.0;
  AlignmentReport pick;
  PlaceReport place;
};

struct JobReport {
  std::vector<OperationReport> operations;
  bool stopped = false;  ///< the job ended early (recovery "stop" or request_stop())
  std::string stop_reason;
  double duration_s = 0.0;
};

class Sequencer {
 public:
  /// Throws std::invalid_argument for a job without a sequence.
  Sequencer(const CellConfig& cell, const JobConfig& job, ports::Robot& robot, ports::Camera& camera, EventSink& events,
            Truth* truth = nullptr);

  JobReport run();
  /// Runs from operation `operation` of cycle `cycle` (a resumed job); earlier ones are not run.
  /// `cycles` (when positive) replaces the job's count.
  JobReport run_from(int cycle, int operation, int cycles = 0);
  /// Stops before the next operation; the operation under way finishes, so a part is never left in
  /// the gripper by a stop. The report says so. Safe from any thread.
  void request_stop();
  /// Pauses before the next operation until resume() or request_stop(). Safe from any thread.
  void request_pause();
  void resume();
  bool paused() const { return paused_; }

  /// The tool pose from which the camera first looks at a station's marker.
  geometry::Pose look_pose(const Station& s) const;

 private:
  struct Failure {
    Outcome outcome;
    std::string detail;
  };
  struct Aligned {
    geometry::Pose base_T_marker;  ///< where the controller now believes the marker is
  };
  struct Observed {
    control::Observation obs;
    vision::MarkerDetection detection;
  };

  OperationReport run_operation(int cycle, int index, const Operation& op);
  std::optional<Failure> align(const Station& station, const std::string& phase, AlignmentReport& report,
                               Aligned& aligned, Event base_event);
  std::optional<Failure> align_once(const Station& station, AlignmentReport& report, Aligned& aligned, Event base_event);
  std::variant<Observed, Failure> observe(const vision::MarkerSpec& spec, const vision::AlignmentGoal& goal,
                                          const vision::MarkerDetection* previous, bool first_look);
  std::optional<Failure> move_to(const geometry::Pose& base_T_tool, double max_step_mm, double max_step_deg);
  std::optional<Failure> gripper(bool closed);
  /// Approach `base_T_tool` along the tool axis from `approach_mm` away, close or open, retreat.
  std::optional<Failure> grip_at(const geometry::Pose& base_T_tool, double approach_mm, bool close, Event ev);
  void emit(Event e);
  double elapsed_s() const;

  const CellConfig& cell_;
  const JobConfig& job_;
  ports::Robot& robot_;
  ports::Camera& camera_;
  EventSink& events_;
  Truth* truth_;
  vision::Detector detector_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> pause_requested_{false};
  std::atomic<bool> paused_{false};
  std::mutex pause_mutex_;
  std::condition_variable pause_cv_;
  bool holding_ = false;
  double compute_ms_ = 0.0;  ///< software time of the current step  ///< the gripper closed on a part and has not opened since
};

}  // namespace parapick::cell
