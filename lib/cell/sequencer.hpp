// The sequencer: runs a job through the Robot and Camera ports.
//
// Per operation (part -> target):
//   pick:  look pose -> detect -> coarse -> fine ... -> aligned -> approach, grasp, close, lift
//   place: look pose -> detect -> coarse -> fine ... -> aligned -> approach, release, open, retreat
//          -> back to the aligned pose, look: the part against the target (placement.verify)
// A failure ends the alignment with a named Outcome; the cell file's recovery then retries the
// alignment from the look pose, skips the operation, or stops the job. With a part in the gripper
// "skip" becomes "stop" (it cannot start the next pick while holding one). The look after release
// ends a placement beyond placement.tolerance as placed_off (its retry aligns to the part where it
// lies, picks it up and places it again) and one whose part is not seen as part_lost. Every
// commanded pose is checked against the workspace box and the step cap before it is sent; a failed
// check sends nothing.
//
// Ending (what the daemon's stop categories rest on):
//   - request_stop(): the operation under way finishes at its next safe boundary, then the arm
//     parks at home (a transfer, checked against the workspace and the transfer cap like every
//     move), unless a part may be held. JobEnd::stopped.
//   - request_abort(): nothing more is commanded, home included; the STOP itself is the motion
//     guard's (cell::MotionGuard), which the robot given here normally is. JobEnd::aborted. A
//     RobotError(stopped) from the robot (the guard's latch, or the arm halted by itself) and any
//     exception that is not a RobotError end the job the same way: Outcome::aborted, robot.stop().
//   - A failure whose recovery is "stop", or any failure while a part may be held: JobEnd::failed,
//     no home move (the cause is not known to be gone).
// A part "may be held" from the moment the gripper is told to close until it has opened again;
// the report says so (part_maybe_held) so that nobody needs to re-read a file to know.
// A Checkpoint, when given (the daemon's state file), must record operation_start and every
// `gripping` before the sequencer goes on; when it cannot, nothing more is commanded: STOP, and
// the operation ends state_not_saved.
//
// A Truth (lib/ports/truth.hpp), when given (the simulated cell), lets reports carry the real
// errors; the sequencer never uses it to decide anything. Thread-safety: run() on one thread;
// request_stop(), request_abort(), request_pause() and resume() from any.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "lib/cell/events.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/recovery_policy.hpp"
#include "lib/control/alignment.hpp"
#include "lib/control/learned_correction.hpp"
#include "lib/control/placement_offset.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/robot.hpp"
#include "lib/ports/truth.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::cell {

/// The goal for aligning to a target so that the part's marker, once released there, is seen as
/// the pick goal saw it: cam_T_goal(place) = cam_T_goal(pick) * marker_T_part_marker^-1. Seen so, a
/// rotation error of the hand-eye calibration moves the grasp and the release alike and cancels.
/// std::nullopt when that view is not a goal (depth and turn only): a place offset with a lateral
/// (over 1 um) or tilted part, or a depth outside a job file's 10..5000 mm. The sequencer uses it
/// only when its angle is the target's own goal angle (placement.equal_view).
std::optional<vision::AlignmentGoal> equal_view_goal(const vision::AlignmentGoal& pick,
                                                     const geometry::Pose& marker_T_part_marker);

struct AlignmentReport {
  bool done = false;
  int moves_coarse = 0;
  int moves_fine = 0;
  /// Of the fine moves, the paper's Step 2.1 translations and Step 2.2 rotations (fast: 0, 0).
  int moves_translate = 0;
  int moves_rotate = 0;
  int attempts = 0;
  std::vector<double> compute_ms;  ///< detection + control time of every step
  /// The marker's true error in the frame the grasp (or release) is computed in.
  std::optional<control::PoseResidual> truth;
};

struct PlaceReport : AlignmentReport {
  /// The truth (simulation only): where the part ended up against where it should be.
  std::optional<double> placed_error_mm;
  std::optional<double> placed_yaw_deg;
  std::optional<control::PlanarOffset> truth_offset;  ///< the same in the target's plane
  /// The look after release (placement.verify), of the last release: the part's marker against
  /// where it should be, in the target marker's frame (x, y mm; the turn about its normal).
  std::optional<control::PlanarOffset> measured_offset;
  /// The learned offset the last release was commanded with (placement.learn), and its samples.
  std::optional<control::PlanarOffset> correction;
  int correction_samples = 0;
  int releases = 0;  ///< 1, and one more for each placed_off retry
  /// Forgets where the part lay (a new release, or a retry picking it up again).
  void clear_placed() {
    placed_error_mm.reset();
    placed_yaw_deg.reset();
    truth_offset.reset();
    measured_offset.reset();
  }
};

struct OperationReport {
  int cycle = 0;
  int index = 0;
  std::string part, target;
  config::Outcome outcome = config::Outcome::ok;
  std::string detail;
  double duration_s = 0.0;
  AlignmentReport pick;
  PlaceReport place;
};

enum class JobEnd {
  completed,  ///< every operation ran (some may have been skipped by their recovery)
  stopped,    ///< request_stop(): ended at a safe boundary
  aborted,    ///< request_abort(), a STOP from outside, or an unexpected error
  failed,     ///< a failure whose recovery is "stop", or one with a part maybe held
};
std::string_view to_string(JobEnd e);

struct JobReport {
  std::vector<OperationReport> operations;
  bool stopped = false;  ///< the job ended early (any end but completed)
  JobEnd end = JobEnd::completed;
  std::string stop_reason;
  bool part_maybe_held = false;  ///< the gripper was told to close and has not opened since
  double duration_s = 0.0;
};

/// Where progress must be durable before the sequencer acts on it (the daemon's state file).
class Checkpoint {
 public:
  virtual ~Checkpoint() = default;
  /// Records the step; throws std::exception when it could not be made durable.
  virtual void commit(const Event& e) = 0;
};

class Sequencer {
 public:
  /// Throws std::invalid_argument for a job without a sequence.
  Sequencer(const config::CellConfig& cell, const config::JobConfig& job, ports::Robot& robot,
            ports::Camera& camera, EventSink& events, ports::Truth* truth = nullptr);
  /// The same on copies of its own: a reload of the files elsewhere never changes a running job.
  Sequencer(std::shared_ptr<const config::CellConfig> cell,
            std::shared_ptr<const config::JobConfig> job, ports::Robot& robot,
            ports::Camera& camera, EventSink& events, ports::Truth* truth = nullptr);

  /// Set before run(); nullptr (the default) records nothing.
  void set_checkpoint(Checkpoint* checkpoint) { checkpoint_ = checkpoint; }

  /// The learned first-move corrections (strategy fast, control/learned_correction.hpp) to use and
  /// add to, e.g. the daemon's, kept across jobs; `on_learned` is called after each addition (to
  /// save it). Set before run(). Without one the sequencer learns into its own, for this job only.
  void set_corrections(control::CorrectionTable* table,
                       std::function<void(const control::CorrectionTable&)> on_learned = {});
  const control::CorrectionTable& corrections() const { return *corrections_; }
  /// The key and context a station's correction is kept under: the phase and station name (and,
  /// for a place, the part placed: "place/slot_red/red_block", since with equal view the place
  /// goal follows the part's pick goal, and two parts placed at one target would otherwise replace
  /// each other's entry), and a fingerprint of the calibration (camera, hand-eye) and the station
  /// (look pose, marker, goal).
  static std::string correction_key(OperationPhase phase, const config::Station& s,
                                    const std::string& part) {
    const std::string p(to_string(phase));
    return phase == OperationPhase::place ? p + "/" + s.name + "/" + part : p + "/" + s.name;
  }
  std::uint64_t correction_context(const config::Station& s) const;
  /// The calibration's part of it alone (camera, hand-eye): the first-move corrections pool their
  /// slopes over the stations that share it.
  std::uint64_t calibration_context() const;

  /// The learned placement offsets (control/placement_offset.hpp) to use and add to, e.g. the
  /// daemon's; `on_learned` after each addition. Set before run(). Without one the sequencer
  /// learns into its own, for this job only. Keys are correction_key(place, target, part), and
  /// that plus "/again" for the releases of placed_off retries.
  void set_placements(control::PlacementTable* table,
                      std::function<void(const control::PlacementTable&)> on_learned = {});
  const control::PlacementTable& placements() const { return *placements_; }

  /// Called on run()'s thread at the start of each cycle but the first it runs, before anything of
  /// that cycle moves, with the cycle's number: a dry run restocks its simulated cell there
  /// (cell/sim_cell.hpp, resupply). Set before run(); an exception from it ends the job as failed.
  void set_before_cycle(std::function<void(int cycle)> before_cycle) {
    before_cycle_ = std::move(before_cycle);
  }

  JobReport run();
  /// Runs from operation `operation` of cycle `cycle` (a resumed job); earlier ones are not run.
  /// `cycles` (when positive) replaces the job's count.
  JobReport run_from(int cycle, int operation, int cycles = 0);
  /// Stops before the next operation; the operation under way finishes, so a part is never left in
  /// the gripper by a stop. The report says so. Safe from any thread.
  void request_stop();
  /// Ends the job without one more command, home included (the caller has sent STOP through the
  /// guard). Safe from any thread.
  void request_abort();
  /// The sequencer's own knowledge: the gripper was told to close and has not opened since.
  bool part_maybe_held() const { return holding_; }
  /// Pauses before the next operation until resume() or request_stop(). Safe from any thread.
  void request_pause();
  void resume();
  bool paused() const { return paused_; }

  /// The tool pose from which the camera first looks at a station's marker.
  geometry::Pose look_pose(const config::Station& s) const;

 private:
  struct Failure {
    config::Outcome outcome;
    std::string detail;
  };
  struct Aligned {
    geometry::Pose base_T_marker;  ///< where the controller now believes the marker is
    geometry::Pose base_T_tool;    ///< the pose that aligned (as the controller believes it)
    geometry::Pose cam_T_marker;   ///< the marker as the last look there measured it
  };
  struct Placed {
    control::PlanarOffset offset;  ///< in the target's plane
    double dz_mm = 0.0;
    geometry::Pose base_T_part_marker;  ///< where the controller now believes the part's marker is
    std::optional<cv::Rect> seen_px;    ///< its marker's bounding box in the look's image
    std::string frames_left_out;        ///< Observed::frames_left_out of that look
  };
  struct Observed {
    control::Observation obs;
    vision::MarkerDetection detection;
    std::vector<vision::MarkerDetection> frames;  ///< the stop's detections, averaged into obs
    /// Why frames of the stop were left out (vision::frames_that_agree); empty when none were.
    std::string frames_left_out;
    /// A further frame of the stop must be exposed after this.
    std::chrono::steady_clock::time_point next_after;
  };

  OperationReport run_operation(int cycle, int index, const config::Operation& op);
  /// `learn`: use and add to the learned first-move corrections (not for a re-pick from where a
  /// placed_off part lies: another look pose would drop the station's entry).
  /// `first_region`: where to search first at the first look of each attempt (a re-pick's part,
  /// where the look after release saw it beside its target).
  std::optional<Failure> align(const config::Station& station, OperationPhase phase,
                               AlignmentReport& report, Aligned& aligned, Event base_event,
                               bool learn = true,
                               std::optional<cv::Rect> first_region = std::nullopt);
  std::optional<Failure> align_once(const config::Station& station, AlignmentReport& report,
                                    Aligned& aligned, Event base_event, bool learn,
                                    std::optional<cv::Rect> first_region);
  /// Releases the part (taken at `base_T_grasp`) at the target aligned to, looks after release,
  /// and learns the offset (a part `repicked` from the target by a placed_off retry under
  /// "<key>/again").
  std::optional<Failure> release_at(const config::PartEntry& part,
                                    const config::TargetEntry& target,
                                    const config::Station& viewed, const Aligned& at_target,
                                    const geometry::Pose& base_T_grasp, PlaceReport& report,
                                    const Event& ev, Placed& placed, bool repicked);
  /// Back at the pose that aligned to the target: the part's marker against where it should be.
  std::variant<Placed, Failure> look_after_release(const config::PartEntry& part,
                                                   const config::TargetEntry& target,
                                                   const Aligned& at_target);
  /// One stop's look: frames_per_look frames averaged; or, given `so_far` (the alignment asked to
  /// look again), its frames and new ones up to `frames` in all. `region`: search there first
  /// (full-resolution pixels), the whole frame when nothing is found there.
  std::variant<Observed, Failure> observe(const vision::MarkerSpec& spec,
                                          const vision::AlignmentGoal& goal,
                                          const vision::MarkerDetection* previous, bool first_look,
                                          const Observed* so_far = nullptr, int frames = 0,
                                          std::optional<cv::Rect> region = std::nullopt);
  std::optional<Failure> move_to(const geometry::Pose& base_T_tool, double max_step_mm,
                                 double max_step_deg);
  std::optional<Failure> gripper(bool closed);
  /// Approach `base_T_tool` along the tool axis from `approach_mm` away, close or open, retreat.
  std::optional<Failure> grip_at(const geometry::Pose& base_T_tool, double approach_mm, bool close,
                                 Event ev);
  void emit(Event e);
  double elapsed_s() const;

  std::optional<Failure> commit(const Event& e);

  std::shared_ptr<const config::CellConfig> cell_owner_;  // owns nothing when the caller owns them
  std::shared_ptr<const config::JobConfig> job_owner_;
  const config::CellConfig& cell_;
  const config::JobConfig& job_;
  Checkpoint* checkpoint_ = nullptr;
  ports::Robot& robot_;
  ports::Camera& camera_;
  EventSink& events_;
  ports::Truth* truth_;
  vision::Detector detector_;
  control::CorrectionTable own_corrections_;
  control::CorrectionTable* corrections_ = &own_corrections_;
  std::function<void(const control::CorrectionTable&)> on_learned_;
  control::PlacementTable own_placements_;
  control::PlacementTable* placements_ = &own_placements_;
  std::function<void(const control::PlacementTable&)> on_placement_learned_;
  std::function<void(int)> before_cycle_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> abort_requested_{false};
  std::atomic<bool> pause_requested_{false};
  std::atomic<bool> paused_{false};
  std::mutex pause_mutex_;
  std::condition_variable pause_cv_;
  std::atomic<bool> holding_{false};  ///< the gripper was told to close and has not opened since
  double compute_ms_ = 0.0;           ///< software time of the current step
};

}  // namespace parapick::cell
