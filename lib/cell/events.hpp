// Structured events: every step of a job, for people (console) and for programs (JSON lines).
//
// JSON-lines schema "parapick.events/1", one object per line, keys omitted when not applicable:
//   schema, time (UTC wall clock, ISO 8601 with milliseconds: what `parapick review --since`
//   reads), t_s (since the job started), kind (job_start | operation_start | look | step | aligned
//   | gripping | pick | place | placed | operation_end | job_end | paused | resumed), cycle,
//   operation (0-based index in the sequence), part, target, phase (pick | place), state (the
//   alignment step: coarse, fine_translate, fine_rotate, fine_pose, aligned), errors {e1..e4 px, e5
//   rad, e6 mm}, move {t_mm [x,y,z], r_deg [rx,ry,rz]} (the commanded camera move, rotation vector
//   in degrees), quality {line_rms_px, shape_residual, area_px2}, corners_px [[u, v] x 4] (the
//   detection, raw pixels), moves (alignment moves so far), compute_ms (detection and control time
//   of this step), correction {t_mm, r_deg, samples} (aligned, fast: the learned correction of the
//   first move), duration_s (operation_end: the operation's cycle time), outcome, message (look,
//   step, aligned, placed: which frames of the stop were left out, and why), truth {lateral_mm,
//   depth_mm, tilt_deg, yaw_deg} (simulation only), placed {t_mm [x, y, z], mm, deg} (placed: the
//   look after release, the part's marker against where it should be, in the target marker's frame;
//   mm is the distance in the target's plane, deg the turn about its normal), placed_truth {t_mm
//   [x, y], mm, deg} (placed, simulation only: the same by the truth), placement_correction {t_mm
//   [x, y], deg, samples} (placed: the learned offset the release was commanded with), cell (the
//   cell file's cell_name: which cell wrote it; absent in logs written before it existed).
// New keys may be added within version 1; a key's meaning never changes without a new version.
// The strings of kind, phase and state: one table each, event_vocabulary.hpp and
// lib/control/align_state.hpp.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "lib/cell/event_vocabulary.hpp"
#include "lib/common/json.hpp"
#include "lib/control/alignment.hpp"
#include "lib/control/placement_offset.hpp"
#include "lib/geometry/pose.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::cell {

inline constexpr const char* kEventSchema = "parapick.events/1";

struct Event {
  std::chrono::system_clock::time_point time{};  ///< set by whoever emits; the epoch = not set
  double t_s = 0.0;
  EventKind kind{};  ///< every emitter sets it
  int cycle = 0;
  int operation = -1;
  std::string part, target;
  std::optional<OperationPhase> phase;
  std::optional<control::AlignState> state;
  std::optional<vision::ImageErrors> errors;
  std::optional<geometry::Pose> move;
  std::optional<vision::DetectionQuality> quality;
  std::optional<vision::Corners> corners_px;
  std::optional<control::PoseResidual> truth;
  /// aligned (fast): the learned correction the first move was commanded with, and its samples.
  std::optional<geometry::Pose> correction;
  int correction_samples = 0;
  /// placed: the look after release (dz: how far above (-) or below where the part's top should
  /// be the marker was seen), its truth (simulation), and the learned offset applied.
  std::optional<control::PlanarOffset> placed;
  double placed_dz_mm = 0.0;
  std::optional<control::PlanarOffset> placed_truth;
  std::optional<control::PlanarOffset> placement_correction;
  int placement_samples = 0;
  int moves = -1;
  double compute_ms = -1.0;
  double duration_s = -1.0;
  std::string outcome;
  std::string message;
  std::string cell;  ///< the cell file's cell_name; empty: not written
};

common::Json to_json(const Event& e);
/// The event as a recording keeps it and replay compares it (lib/config/recording_file.hpp,
/// events.jsonl): without t_s, compute_ms, truth, placed_truth, message and cell (a recording
/// replays the same on another cell).
std::string canonical_event_line(const Event& e);

class EventSink {
 public:
  virtual ~EventSink() = default;
  /// Must not throw: a failing sink reports its own trouble and the job goes on.
  virtual void emit(const Event& e) noexcept = 0;
};

// The event log on disk (rotation, caps): event_log.hpp.

/// Sends every event to several sinks.
class FanoutSink final : public EventSink {
 public:
  void add(EventSink& s) { sinks_.push_back(&s); }
  void emit(const Event& e) noexcept override {
    for (auto* s : sinks_) s->emit(e);
  }

 private:
  std::vector<EventSink*> sinks_;
};

}  // namespace parapick::cell
