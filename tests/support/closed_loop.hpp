// One alignment in the simulated cell, driven directly (no job): the camera starts where asked,
// the Alignment decides, the simulated arm executes with its errors. For the Monte Carlo test and
// the alignment benchmark.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "lib/config/cell_file.hpp"
#include "lib/control/alignment.hpp"
#include "lib/sim/world.hpp"
#include "lib/vision/detector.hpp"

namespace parapick::testing {

struct LoopResult {
  bool aligned = false;
  std::string failure;
  int moves = 0;
  int moves_coarse = 0, moves_translate = 0, moves_rotate = 0;  ///< paper: Step 2.1 and 2.2 moves
  int frames = 0;  ///< frames detected in all, second looks included
  /// The true residual after each observation (index 0: at the start), in the frame the grasp
  /// would be computed in for the last one.
  std::vector<control::PoseResidual> truth;
  std::vector<double> step_ms;  ///< detection + pose + control per observation
};

struct LoopSetup {
  sim::SimParams sim;
  geometry::Pose tool_T_cam = geometry::Pose::Identity();  ///< as configured (calibrated)
  vision::CameraModel camera;                              ///< as configured
  vision::MarkerSpec spec;
  geometry::Pose base_T_marker = geometry::Pose::Identity();
  vision::AlignmentGoal goal;
  control::AlignmentConfig config;
  cv::Vec3d marker_colour_bgr{40, 40, 200};  ///< as printed; must be in the spec's colour range
  /// Corners averaged over this many frames per stop, as the sequencer does, and more when the
  /// alignment asks to look again; unlike the sequencer, a frame in which the marker is not found
  /// ends the loop (no retries).
  int frames_per_look = 1;
};

/// The loop as the cell file configures it: the configured camera, hand-eye and strategy, and the
/// `sim:` section's true camera, hand-eye error, kinematics, image effects and table.
inline LoopSetup setup_from_cell(const config::CellConfig& cell) {
  LoopSetup s;
  s.camera = cell.camera;
  s.tool_T_cam = cell.tool_T_cam;
  s.sim.true_camera = cell.sim.true_camera.value_or(cell.camera);
  s.sim.tool_T_cam_true = cell.tool_T_cam * cell.sim.hand_eye_error;
  s.sim.kinematics = cell.sim.kinematics;
  s.sim.effects = cell.sim.effects;
  s.sim.table = cell.sim.table;
  sim::bake_texture(s.sim.table);
  s.sim.renderer = std::make_shared<const sim::Renderer>(s.sim.true_camera);
  s.config = cell.alignment;
  s.frames_per_look = cell.frames_per_look;
  return s;
}

inline LoopResult run_alignment(const LoopSetup& s, const geometry::Pose& start_cam_T_marker,
                                const vision::Detector& detector) {
  const geometry::Pose start_tool =
      s.base_T_marker * start_cam_T_marker.inverse() * s.tool_T_cam.inverse();
  sim::SimWorld world(s.sim, start_tool);
  sim::SimObject o;
  o.name = "m";
  o.is_part = true;
  o.spec = s.spec;
  o.colour_bgr = s.marker_colour_bgr;
  o.height_mm = 20;
  o.base_T_marker = s.base_T_marker;
  world.add_object(o);
  control::Alignment al(s.config, s.goal, s.camera);
  LoopResult r;
  std::optional<vision::MarkerDetection> previous;
  for (int i = 0; i < 40; ++i) {
    vision::DetectionHints hints;
    hints.previous = previous ? &*previous : nullptr;
    hints.goal_angle_rad = s.goal.angle_rad;
    std::vector<vision::MarkerDetection> seen;
    double detect_ms = 0;
    // Adds new frames (new noise, new exposure) until `frames` are seen.
    auto look = [&](int frames) {
      while (static_cast<int>(seen.size()) < std::max(1, frames)) {
        const auto frame = world.render();
        const auto t0 = std::chrono::steady_clock::now();
        const auto det = detector.detect(frame.bgr, s.spec, hints);
        detect_ms +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (!det.found()) {
          r.failure = std::string(vision::to_string(det.failure)) + ": " + det.detail;
          return false;
        }
        seen.push_back(det.markers[0]);
        hints.previous = &seen.front();
        ++r.frames;
      }
      return true;
    };
    if (!look(s.frames_per_look)) return r;
    control::Decision d;
    control::Observation obs;
    while (true) {
      const auto t0 = std::chrono::steady_clock::now();
      obs.corners_undistorted_px = vision::mean_corners(seen);
      obs.frames = static_cast<int>(seen.size());
      obs.errors = vision::image_errors(obs.corners_undistorted_px, s.spec, s.camera, s.goal);
      obs.cam_T_marker = vision::estimate_pose(obs.corners_undistorted_px, s.spec, s.camera,
                                               vision::PoseMethod::ippe);
      obs.cam_T_marker_paper = vision::estimate_pose(obs.corners_undistorted_px, s.spec, s.camera,
                                                     vision::PoseMethod::paper);
      d = al.next(obs);
      detect_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (d.kind != control::Decision::Kind::look_again) break;
      if (!look(d.frames)) return r;
    }
    r.step_ms.push_back(detect_ms);
    vision::MarkerDetection det_mean = seen.front();
    det_mean.corners_undistorted_px = obs.corners_undistorted_px;
    const geometry::Pose true_cam_T_marker =
        world.true_base_T_cam().inverse() * world.object("m")->base_T_marker;
    r.moves = al.moves();
    r.moves_coarse = al.moves_coarse();
    r.moves_translate = al.moves_translate();
    r.moves_rotate = al.moves_rotate();
    if (d.kind == control::Decision::Kind::aligned) {
      const geometry::Pose correction = d.cam_T_marker * al.goal_pose().inverse();
      r.truth.push_back(control::residual(correction.inverse() * true_cam_T_marker, al.goal_pose(),
                                          s.spec.symmetry_rad()));
      r.aligned = true;
      return r;
    }
    r.truth.push_back(control::residual(true_cam_T_marker, al.goal_pose(), s.spec.symmetry_rad()));
    if (d.kind == control::Decision::Kind::failed) {
      r.failure = d.reason;
      return r;
    }
    previous = d.state == control::AlignState::coarse ? std::nullopt : std::optional(det_mean);
    world.command_move(world.nominal_base_T_tool() * s.tool_T_cam * d.cam_T_camnext *
                       s.tool_T_cam.inverse());
  }
  r.failure = "loop limit";
  return r;
}

}  // namespace parapick::testing
