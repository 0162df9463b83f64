#include "lib/cell/sequencer.hpp"

#include "lib/config/state_file.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <variant>

namespace parapick::cell {

using config::CellConfig;
using config::JobConfig;
using config::LookSpec;
using config::MarkerEntry;
using config::Operation;
using config::Outcome;
using config::PartEntry;
using config::Recovery;
using config::RecoveryAction;
using config::Station;
using config::TargetEntry;
using config::text_digest;
using geometry::Pose;
using std::chrono::steady_clock;

namespace {

// `fast` turns the look pose of a `height` look this much about the camera's axis. A fixture's
// marker lies where the job says, so the far look would see it within the arm's few tenths of a
// degree of the pixel grid every cycle, where MJPG tilts the fitted sides (the edges' bias changes
// along a side that crosses a fraction of a pixel row; AlignmentConfig::coarse_turn_deg), and the
// first move inherits the far look's tilt. With the turn the worst true tilt from cycle 4 of the
// learning bench fell from up to 0.17 to 0.07-0.11 degrees (bench/RESULTS.md, "The look pose off
// the pixel grid"); that the far look's tilt is what changed is the explanation that fits, not a
// measurement. 0.75 degrees is where the sweep is flat; the look is a transfer, and the coarse
// move turns back.
constexpr double kLookTurnDeg = 0.75;

// The least distance, px, at which a frame's corner is too far from the stop's other frames'
// (vision::frames_that_agree; it also scales with the frames' own spread). In the learning bench
// a frame's corner lay at most 0.10 px from its stop's mean in the shipped cell and 0.24 px in a
// noisy one (noise 4, blur 1.2), over some 2,100 stops; the damaged frames, 0.4-0.9 px
// (bench/RESULTS.md, "Frames that disagree").
constexpr double kFrameAgreementPx = 0.25;

// The detection to use: with a region, the marker nearest its centre (the detector ranks by the
// principal point's); else the first. `markers` is not empty.
const vision::MarkerDetection* nearest_to(const std::vector<vision::MarkerDetection>& markers,
                                          const std::optional<cv::Rect>& region) {
  if (!region) return &markers.front();
  const Eigen::Vector2d at(region->x + region->width / 2.0, region->y + region->height / 2.0);
  auto centre = [](const vision::MarkerDetection& m) {
    return (m.corners_px[0] + m.corners_px[1] + m.corners_px[2] + m.corners_px[3]) / 4.0;
  };
  return &*std::min_element(markers.begin(), markers.end(), [&](const auto& a, const auto& b) {
    return (centre(a) - at).squaredNorm() < (centre(b) - at).squaredNorm();
  });
}

double ms_since(steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(steady_clock::now() - t0).count();
}

Pose along_tool_z(double mm) {
  return geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, mm});
}

// A planar offset in a marker's frame as a pose: the turn about the marker's normal, the shift in
// its plane.
Pose planar_pose(const control::PlanarOffset& o) {
  return geometry::make_pose(geometry::rot_z(o.yaw_rad), {o.x_mm, o.y_mm, 0.0});
}

// The turn of a pose's x axis about the base's z axis (the tool points down, so this is how far
// the tool is turned about its own axis).
double yaw_about_z(const Pose& p) {
  return std::atan2(p.linear()(1, 0), p.linear()(0, 0));
}

// The part's marker at `placed` against `want`, in want's frame; the turn wrapped by the marker's
// symmetry (a square placed a quarter-turn round is where it belongs).
control::PlanarOffset planar_offset(const Pose& want, const Pose& placed, double symmetry_rad,
                                    double* dz_mm = nullptr) {
  const Pose rel = want.inverse() * placed;
  if (dz_mm) *dz_mm = rel.translation().z();
  const double yaw = std::atan2(rel.linear()(1, 0), rel.linear()(0, 0));
  return {rel.translation().x(), rel.translation().y(), geometry::wrap_angle(yaw, symmetry_rad)};
}

Outcome outcome_of(const ports::RobotError& e) {
  switch (e.kind()) {
    case ports::RobotError::Kind::link_lost:
      return Outcome::link_lost;
    case ports::RobotError::Kind::stopped:
      return Outcome::aborted;
    default:
      return Outcome::robot_fault;
  }
}

}  // namespace

std::string_view to_string(JobEnd e) {
  switch (e) {
    case JobEnd::completed:
      return "completed";
    case JobEnd::stopped:
      return "stopped";
    case JobEnd::aborted:
      return "aborted";
    case JobEnd::failed:
      return "failed";
  }
  return "?";
}

// Borrowed, not owned: shared_ptrs with no owner (the aliasing constructor) that never delete.
Sequencer::Sequencer(const CellConfig& cell, const JobConfig& job, ports::Robot& robot,
                     ports::Camera& camera, EventSink& events, ports::Truth* truth)
    : Sequencer(std::shared_ptr<const CellConfig>(std::shared_ptr<void>(), &cell),
                std::shared_ptr<const JobConfig>(std::shared_ptr<void>(), &job), robot, camera,
                events, truth) {}

Sequencer::Sequencer(std::shared_ptr<const CellConfig> cell, std::shared_ptr<const JobConfig> job,
                     ports::Robot& robot, ports::Camera& camera, EventSink& events,
                     ports::Truth* truth)
    : cell_owner_(std::move(cell)),
      job_owner_(std::move(job)),
      cell_(*cell_owner_),
      job_(*job_owner_),
      robot_(robot),
      camera_(camera),
      events_(events),
      truth_(truth),
      detector_(cell_.camera, cell_.detector),
      own_corrections_(cell_.learn),
      own_placements_(cell_.placement.learn) {
  if (job_.sequence.empty())
    throw std::invalid_argument(job_.source + ": sequence: the job has no operations to run");
}

void Sequencer::set_corrections(control::CorrectionTable* table,
                                std::function<void(const control::CorrectionTable&)> on_learned) {
  corrections_ = table ? table : &own_corrections_;
  on_learned_ = std::move(on_learned);
}

void Sequencer::set_placements(control::PlacementTable* table,
                               std::function<void(const control::PlacementTable&)> on_learned) {
  placements_ = table ? table : &own_placements_;
  on_placement_learned_ = std::move(on_learned);
}

namespace {

// Whole multiples of 1e-6 (um, or 1e-6 of a unit): the same files give the same digest on every
// run and build, -0 and a last-bit difference in a computed look pose included.
struct DigestText {
  std::string text;
  void add(double x) { text += std::to_string(std::llround(x * 1e6)) + ","; }
  void add(const Pose& p) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) add(p.matrix()(r, c));
  }
};

DigestText calibration_text(const config::CellConfig& cell) {
  DigestText t;
  const auto& cam = cell.camera;
  for (double x : {cam.ku, cam.kv, cam.u0, cam.v0, cam.gamma}) t.add(x);
  for (double d : cam.distortion) t.add(d * 100.0);  // coefficients are small: 1e-8 resolution
  t.add(cell.tool_T_cam);
  return t;
}

}  // namespace

std::uint64_t Sequencer::calibration_context() const {
  return text_digest(calibration_text(cell_).text);
}

std::uint64_t Sequencer::correction_context(const Station& s) const {
  DigestText t = calibration_text(cell_);
  t.text += ";" + s.marker + ";";
  if (const MarkerEntry* m = job_.find_marker(s.marker)) {  // its size and shape, not only its name
    for (const auto& c : m->spec.corners_mm) t.add(c.x()), t.add(c.y());
    t.add(m->spec.symmetry_deg);
  }
  t.add(look_pose(s));
  t.add(s.goal.angle_rad);
  t.add(s.goal.depth_mm);
  return text_digest(t.text);
}

std::optional<Sequencer::Failure> Sequencer::commit(const Event& e) {
  if (!checkpoint_) return std::nullopt;
  try {
    checkpoint_->commit(e);
  } catch (const std::exception& ex) {
    // What a restart would read is not what is about to happen: command nothing more.
    robot_.stop();
    return Failure{
        Outcome::state_not_saved,
        fmt::format(
            "the state file could not record '{}' ({}); nothing more was commanded, STOP sent",
            to_string(e.kind), ex.what())};
  }
  return std::nullopt;
}

double Sequencer::elapsed_s() const {
  return std::chrono::duration<double>(steady_clock::now() - start_).count();
}

void Sequencer::emit(Event e) {
  e.t_s = elapsed_s();
  e.time = std::chrono::system_clock::now();
  e.cell = cell_.cell_name;
  events_.emit(e);
}

Pose Sequencer::look_pose(const Station& s) const {
  switch (s.look.kind) {
    case LookSpec::Kind::tool_pose:
      return s.look.base_T_tool;
    case LookSpec::Kind::height: {
      // Straight above the expected marker, camera axes along the marker's: the upright view.
      // `fast` turns it kLookTurnDeg about the camera's axis, off the pixel grid; `paper` looks
      // as the paper does.
      const double turn = cell_.alignment.strategy == control::Strategy::fast ? kLookTurnDeg : 0.0;
      const Pose base_T_cam =
          s.base_T_marker * along_tool_z(-s.look.height_mm) *
          geometry::make_pose(geometry::rot_z(geometry::deg_to_rad(turn)), Eigen::Vector3d::Zero());
      return base_T_cam * cell_.tool_T_cam.inverse();
    }
    case LookSpec::Kind::cam_T_marker:
      return s.base_T_marker * s.look.cam_T_marker.inverse() * cell_.tool_T_cam.inverse();
  }
  return s.base_T_marker;
}

std::optional<Sequencer::Failure> Sequencer::move_to(const Pose& target, double max_step_mm,
                                                     double max_step_deg) {
  const Eigen::Vector3d& p = target.translation();
  const auto& lim = cell_.limits;
  if (!lim.in_workspace(p))
    return Failure{
        Outcome::outside_workspace,
        fmt::format("tool position ({:.1f}, {:.1f}, {:.1f}) mm is outside the workspace box "
                    "[{:.0f}, {:.0f}] x "
                    "[{:.0f}, {:.0f}] x [{:.0f}, {:.0f}] mm; not sent",
                    p.x(), p.y(), p.z(), lim.workspace_min_mm.x(), lim.workspace_max_mm.x(),
                    lim.workspace_min_mm.y(), lim.workspace_max_mm.y(), lim.workspace_min_mm.z(),
                    lim.workspace_max_mm.z())};
  try {
    const Pose now = robot_.base_T_tool();
    const double step_mm = (target.translation() - now.translation()).norm();
    const double step_deg =
        geometry::rad_to_deg(geometry::rotation_angle_between(now.linear(), target.linear()));
    if (step_mm > max_step_mm || step_deg > max_step_deg)
      return Failure{
          Outcome::step_too_large,
          fmt::format("move of {:.1f} mm and {:.1f} degrees exceeds the cap of {:.1f} mm "
                      "and {:.1f} degrees; not sent",
                      step_mm, step_deg, max_step_mm, max_step_deg)};
    robot_.move_ptp(target, cell_.robot.move_timeout);
  } catch (const ports::RobotError& e) {
    return Failure{outcome_of(e), e.what()};
  }
  return std::nullopt;
}

std::optional<Sequencer::Failure> Sequencer::gripper(bool closed) {
  try {
    robot_.set_gripper(closed, cell_.robot.gripper_timeout);
  } catch (const ports::RobotError& e) {
    return Failure{outcome_of(e), e.what()};
  }
  return std::nullopt;
}

std::variant<Sequencer::Observed, Sequencer::Failure> Sequencer::observe(
    const vision::MarkerSpec& spec, const vision::AlignmentGoal& goal,
    const vision::MarkerDetection* previous, bool first_look, const Observed* so_far, int frames,
    std::optional<cv::Rect> region) {
  // Frames taken after the arm has settled; averaged over frames_per_look when several are asked
  // for. Each later frame must be exposed after the one before: a streaming camera answers with its
  // newest frame as soon as it is new enough, and averaging one frame thrice averages no noise.
  auto after = so_far ? so_far->next_after : steady_clock::now() + cell_.robot.settle;
  std::vector<vision::MarkerDetection> seen =
      so_far ? so_far->frames : std::vector<vision::MarkerDetection>{};
  vision::DetectionHints hints;
  hints.previous = seen.empty() ? previous : &seen.front();
  hints.goal_angle_rad = goal.angle_rad;
  hints.region_px = region;
  const int wanted = so_far ? frames : cell_.frames_per_look;
  const int to_take = wanted - static_cast<int>(seen.size());
  vision::DetectionResult last;
  int attempts = 0, left_out = 0;
  // A second look at a stop keeps what the first said.
  std::string disagreement = so_far ? so_far->frames_left_out : std::string();
  const bool subpixel = cell_.detector.method == vision::DetectionMethod::subpixel;
  for (;;) {
    while (static_cast<int>(seen.size()) < wanted &&
           attempts < cell_.detection_attempts + to_take - 1 + left_out) {
      ++attempts;
      ports::Frame frame;
      try {
        frame = camera_.frame_after(after, cell_.limits.frame_timeout);
      } catch (const ports::CameraError& e) {
        return Failure{Outcome::camera_fault, e.what()};
      }
      after = frame.exposed_at + std::chrono::nanoseconds(1);
      const auto t0 = steady_clock::now();
      last = detector_.detect(frame.bgr, spec, hints);
      compute_ms_ += ms_since(t0);
      if (!last.found()) continue;
      const vision::MarkerDetection* best = nearest_to(last.markers, region);
      // Four corners that are not a view of the marker's shape: a corner cut, or a point along
      // a side taken for one. The pose from them is off by degrees; the frame is not used.
      const auto t1 = steady_clock::now();
      const double reprojection =
          subpixel ? vision::reprojection_rms_px(best->corners_undistorted_px, spec, cell_.camera)
                   : 0.0;
      compute_ms_ += ms_since(t1);
      if (reprojection > cell_.detector.max_reprojection_px) {
        ++left_out;
        disagreement = fmt::format(
            "{} frame(s) of this stop left out; the last: its corners are {:.2f} px (RMS) from "
            "a view of the marker (limit {:.2f} px, detector.max_reprojection_px)",
            left_out, reprojection, cell_.detector.max_reprojection_px);
        if (left_out > wanted) break;
        continue;
      }
      seen.push_back(*best);
      hints.previous = &seen.front();
    }
    // A frame whose corners are not where the stop's other frames put them is a damaged detection;
    // averaged in, it would move the arm by its error. It is left out and another frame taken in
    // its place, for at most as many frames again as the stop wanted.
    // (Not for the paper's integer corners, which a pixel of noise flips.)
    if (!subpixel) break;
    const auto t1 = steady_clock::now();
    const vision::FrameAgreement agree = vision::frames_that_agree(seen, kFrameAgreementPx);
    compute_ms_ += ms_since(t1);
    if (agree.kept.size() == seen.size()) break;
    left_out += static_cast<int>(seen.size() - agree.kept.size());
    disagreement = fmt::format(
        "{} frame(s) of this stop left out; the furthest had corner p{} {:.2f} px from the frames' "
        "median (limit {:.2f} px)",
        left_out, agree.worst_corner + 1, agree.worst_px, agree.limit_px);
    std::vector<vision::MarkerDetection> kept;
    for (const std::size_t i : agree.kept) kept.push_back(seen[i]);
    seen = std::move(kept);
    hints.previous = seen.empty() ? previous : &seen.front();
    if (left_out > wanted) break;
  }
  if (seen.empty()) {
    if (last.found())  // it is in view, and no frame of it was a view of the marker
      return Failure{Outcome::marker_not_found,
                     fmt::format("marker '{}' not found {}: {}", spec.name,
                                 first_look ? "at the look pose" : "again", disagreement)};
    Outcome o = first_look ? Outcome::marker_not_found : Outcome::marker_left_image;
    if (last.failure == vision::DetectionFailure::ambiguous) o = Outcome::ambiguous;
    return Failure{o, fmt::format("marker '{}' {}: {} ({}){}", spec.name,
                                  first_look ? "not found at the look pose" : "lost",
                                  vision::to_string(last.failure), last.detail,
                                  disagreement.empty() ? "" : "; " + disagreement)};
  }
  const auto t0 = steady_clock::now();
  Observed out;
  out.detection = seen.front();
  const vision::Corners mean = vision::mean_corners(seen);
  out.detection.corners_undistorted_px = mean;
  for (int i = 0; i < 4; ++i) out.detection.corners_px[i] = cell_.camera.distort(mean[i]);
  auto& obs = out.obs;
  obs.corners_undistorted_px = mean;
  obs.errors = vision::image_errors(mean, spec, cell_.camera, goal);
  obs.cam_T_marker = vision::estimate_pose(mean, spec, cell_.camera, vision::PoseMethod::ippe);
  obs.cam_T_marker_paper =
      vision::estimate_pose(mean, spec, cell_.camera, vision::PoseMethod::paper);
  obs.frames = static_cast<int>(seen.size());
  out.frames = std::move(seen);
  out.next_after = after;
  out.frames_left_out = std::move(disagreement);
  compute_ms_ += ms_since(t0);
  return out;
}

std::optional<Sequencer::Failure> Sequencer::align_once(const Station& station,
                                                        AlignmentReport& report, Aligned& aligned,
                                                        Event ev, bool learn,
                                                        std::optional<cv::Rect> first_region) {
  const MarkerEntry& marker = *job_.find_marker(station.marker);
  const auto& lim = cell_.limits;
  // The look pose is the first move of every attempt; it is a transfer, not an alignment move.
  if (auto f = move_to(look_pose(station), lim.max_transfer_step_mm, lim.max_transfer_step_deg))
    return f;
  control::AlignmentConfig config = cell_.alignment;
  const bool learning = learn && config.strategy == control::Strategy::fast;
  const std::string key = correction_key(ev.phase.value(), station, ev.part);
  const std::uint64_t context = learning ? correction_context(station) : 0;
  const std::uint64_t calibration = learning ? calibration_context() : 0;
  if (learning && corrections_->has(key, context)) {
    config.first_move_correction =
        [&, goal = control::cam_T_goal(station.goal)](const Pose& cam_T_camnext) {
          return corrections_->correction(key, context, calibration, cam_T_camnext, goal);
        };
    config.refine_look = [&](const Pose& cam_T_marker) {
      return corrections_->refine_look(key, context, cam_T_marker);
    };
  }
  control::Alignment al(config, station.goal, cell_.camera);
  std::optional<vision::MarkerDetection> previous;
  bool first = true;
  while (true) {
    compute_ms_ = 0.0;  // detection, pose and control: the software's share of a step
    auto seen = observe(marker.spec, station.goal, previous ? &*previous : nullptr, first, nullptr,
                        0, first ? first_region : std::nullopt);
    if (auto* f = std::get_if<Failure>(&seen)) return *f;
    auto t_control = steady_clock::now();
    control::Decision d = al.next(std::get<Observed>(seen).obs);
    if (d.kind == control::Decision::Kind::look_again) {
      // Same stop, more frames: one step, whose software time includes the second look.
      compute_ms_ += ms_since(t_control);
      const Observed so_far = std::get<Observed>(seen);
      seen = observe(marker.spec, station.goal, previous ? &*previous : nullptr, first, &so_far,
                     d.frames);
      if (auto* f = std::get_if<Failure>(&seen)) return *f;
      t_control = steady_clock::now();
      d = al.next(std::get<Observed>(seen).obs);
    }
    const Observed& o = std::get<Observed>(seen);
    const double compute = compute_ms_ + ms_since(t_control);
    report.compute_ms.push_back(compute);
    ev.kind = first ? EventKind::look : EventKind::step;
    ev.state = d.state;
    ev.errors = o.obs.errors;
    ev.quality = o.detection.quality;
    ev.corners_px = o.detection.corners_px;
    ev.moves = al.moves();
    ev.compute_ms = compute;
    ev.move.reset();
    ev.truth.reset();
    ev.message = o.frames_left_out;
    first = false;
    if (d.kind == control::Decision::Kind::failed) {
      emit(ev);
      return Failure{Outcome::not_converged, d.reason};
    }
    if (d.kind == control::Decision::Kind::aligned) {
      report.moves_coarse = al.moves_coarse();
      report.moves_fine = al.moves_fine();
      report.moves_translate = al.moves_translate();
      report.moves_rotate = al.moves_rotate();
      aligned.base_T_tool = robot_.base_T_tool();
      aligned.base_T_marker = aligned.base_T_tool * cell_.tool_T_cam * d.cam_T_marker;
      aligned.cam_T_marker = o.obs.cam_T_marker;
      if (truth_) {
        if (const auto t = truth_->cam_T_marker(station.name)) {
          // The frame the grasp is computed in: the camera moved by the correction the controller
          // still believes in (none for a perfect alignment).
          const Pose correction = d.cam_T_marker * al.goal_pose().inverse();
          report.truth = control::residual(correction.inverse() * *t, al.goal_pose(),
                                           marker.spec.symmetry_rad());
        }
      }
      ev.kind = EventKind::aligned;
      ev.truth = report.truth;
      if (al.applied_correction()) {
        ev.correction = al.applied_correction();
        ev.correction_samples = static_cast<int>(corrections_->entries().at(key).samples.size());
      }
      if (learning && al.first_residual() && al.coarse_command() && al.first_look() &&
          corrections_->learn(key, context, calibration, *al.first_look(), *al.coarse_command(),
                              al.applied_correction().value_or(Pose::Identity()),
                              *al.first_residual()) &&
          on_learned_)
        on_learned_(*corrections_);
      emit(ev);
      return std::nullopt;
    }
    ev.move = d.cam_T_camnext;
    emit(ev);
    const Pose base_T_tool = robot_.base_T_tool();
    const Pose target =
        base_T_tool * cell_.tool_T_cam * d.cam_T_camnext * cell_.tool_T_cam.inverse();
    const bool coarse = d.state == control::AlignState::coarse;
    if (auto f = move_to(target, coarse ? lim.max_coarse_step_mm : lim.max_fine_step_mm,
                         coarse ? lim.max_coarse_step_deg : lim.max_fine_step_deg))
      return f;
    previous = coarse ? std::nullopt : std::optional(o.detection);
  }
}

std::optional<Sequencer::Failure> Sequencer::align(const Station& station, OperationPhase phase,
                                                   AlignmentReport& report, Aligned& aligned,
                                                   Event ev, bool learn,
                                                   std::optional<cv::Rect> first_region) {
  ev.phase = phase;
  for (int attempt = 0;; ++attempt) {
    report = AlignmentReport{};
    report.attempts = attempt + 1;
    auto f = align_once(station, report, aligned, ev, learn, first_region);
    if (!f) {
      report.done = true;
      return std::nullopt;
    }
    const Recovery& rec = cell_.recovery[f->outcome];
    if (rec.action == RecoveryAction::retry && attempt < rec.attempts && !stop_requested_ &&
        !abort_requested_) {
      Event r = ev;
      r.kind = EventKind::step;
      r.outcome = std::string(to_string(f->outcome));
      r.message = fmt::format("{}; retry {} of {} from the look pose", f->detail, attempt + 1,
                              rec.attempts);
      emit(r);
      continue;
    }
    return f;
  }
}

std::optional<Sequencer::Failure> Sequencer::grip_at(const Pose& base_T_tool, double approach_mm,
                                                     bool close, Event ev) {
  // Straight down the tool's axis from the approach pose, grip, and back up the same way.
  const Pose above = base_T_tool * along_tool_z(-approach_mm);
  const auto& lim = cell_.limits;
  if (auto f = move_to(above, lim.max_coarse_step_mm, lim.max_coarse_step_deg)) return f;
  if (auto f = move_to(base_T_tool, lim.max_coarse_step_mm, lim.max_coarse_step_deg)) return f;
  {
    // Said, and recorded, before the gripper moves: from here on a part may be in the gripper (the
    // daemon's state file must never claim an empty gripper that is not).
    Event g = ev;
    g.kind = EventKind::gripping;
    g.phase = close ? OperationPhase::pick : OperationPhase::place;
    emit(g);
    if (auto f = commit(g)) return f;
  }
  if (close) holding_ = true;  // whether or not the close succeeds: it may have closed on the part
  if (auto f = gripper(close)) return f;
  holding_ = close;
  ev.kind = close ? EventKind::pick : EventKind::place;
  ev.phase = close ? OperationPhase::pick : OperationPhase::place;
  emit(ev);
  return move_to(above, lim.max_coarse_step_mm, lim.max_coarse_step_deg);
}

std::variant<Sequencer::Placed, Sequencer::Failure> Sequencer::look_after_release(
    const PartEntry& part, const TargetEntry& target, const Aligned& at_target) {
  const auto& lim = cell_.limits;
  // The pose that aligned to the target: seen from it again, the part's marker and the target's
  // (seen before release) share one camera pose, so the hand-eye calibration's error drops out.
  if (auto f = move_to(at_target.base_T_tool, lim.max_coarse_step_mm, lim.max_coarse_step_deg))
    return *f;
  const MarkerEntry& marker = *job_.find_marker(part.marker);
  const Pose cam_T_want = at_target.cam_T_marker * target.marker_T_part_marker;
  vision::AlignmentGoal expected;
  expected.depth_mm = cam_T_want.translation().z();
  expected.angle_rad = std::atan2(cam_T_want.linear()(1, 0), cam_T_want.linear()(0, 0));
  // Where the part's marker should be in the image: with a place offset to the side, the
  // uncovered target's marker (often of the same kind) is nearer the image centre, which the
  // detector would otherwise prefer.
  std::vector<cv::Point2f> expected_px;
  for (const auto& c : marker.spec.corners_mm) {
    const Eigen::Vector3d p = cam_T_want * Eigen::Vector3d(c.x(), c.y(), 0.0);
    if (p.z() <= 1.0) continue;
    const Eigen::Vector2d px = cell_.camera.distort(cell_.camera.project(p));
    expected_px.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  std::optional<cv::Rect> region;  // the detector searches half its size again around it
  if (expected_px.size() == 4) region = cv::boundingRect(expected_px);
  auto seen = observe(marker.spec, expected, nullptr, true, nullptr, 0, region);
  if (auto* f = std::get_if<Failure>(&seen)) {
    if (f->outcome == Outcome::camera_fault) return *f;
    return Failure{
        Outcome::part_lost,
        fmt::format("part '{}' not seen where it was released at '{}' (it may have fallen, or "
                    "stuck to the gripper: check the cell): {}",
                    part.name, target.name, f->detail)};
  }
  const Observed& o = std::get<Observed>(seen);
  Placed p;
  p.offset = planar_offset(cam_T_want, o.obs.cam_T_marker, marker.spec.symmetry_rad(), &p.dz_mm);
  p.base_T_part_marker = at_target.base_T_tool * cell_.tool_T_cam * o.obs.cam_T_marker;
  std::vector<cv::Point2f> corners;
  for (const auto& c : o.detection.corners_px)
    corners.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  p.seen_px = cv::boundingRect(corners);
  p.frames_left_out = o.frames_left_out;
  // Not the part: a marker of its kind at another height (the target's own, uncovered, lies the
  // part's height deeper) or well away from the release (a neighbour's).
  const double depth_limit =
      std::clamp(0.5 * std::abs(target.marker_T_part_marker.translation().z()), 0.5, 5.0);
  const double reach = 0.5 * vision::smaller_width_mm(marker.spec);
  if (std::abs(p.dz_mm) > depth_limit || p.offset.mm() > reach)
    return Failure{
        Outcome::part_lost,
        fmt::format(
            "part '{}' not seen where it was released at '{}': a '{}' marker {:.1f} mm from there "
            "in the "
            "target's plane and {:.1f} mm {} is not it (within {:.1f} mm and {:.1f} mm would be)",
            part.name, target.name, part.marker, p.offset.mm(), std::abs(p.dz_mm),
            p.dz_mm > 0 ? "deeper" : "higher", reach, depth_limit)};
  return p;
}

std::optional<Sequencer::Failure> Sequencer::release_at(
    const PartEntry& part, const TargetEntry& target, const Station& viewed,
    const Aligned& at_target, const Pose& base_T_grasp, PlaceReport& report, const Event& ev,
    Placed& placed, bool repicked) {
  const auto& pl = cell_.placement;
  // A part picked up again from the target by a placed_off retry is carried a few mm, not from
  // its supply, so what the releases after a supply pick do is not what its release does (with
  // equal view it lands where it was seen: a learned 0.34 mm applied to one put it 0.32 mm off;
  // without, the view's own error stays). Its releases learn under a key of their own.
  const std::string key =
      correction_key(OperationPhase::place, target, part.name) + (repicked ? "/again" : "");
  const bool learning = pl.verify && pl.learn.enabled;
  // Both stations: the place view follows the part's pick goal, and the part sits in the fingers
  // as its pick left it.
  const std::uint64_t context =
      learning ? text_digest(fmt::format("{:016x}/{:016x}", correction_context(viewed),
                                         correction_context(part)))
               : 0;
  const Pose want = at_target.base_T_marker * target.marker_T_part_marker;
  // What the placement error changes with: the tool's turn where it took the part and where it
  // lets go (before any correction, so that the learned samples do not depend on it).
  const control::ReleaseYaws yaws{yaw_about_z(base_T_grasp),
                                  yaw_about_z(want * part.marker_T_grasp)};
  const auto applied = learning ? placements_->correction(key, context, yaws) : std::nullopt;
  // Nothing of an earlier release stays in the report: a retry that fails before its release
  // leaves no figure of where the part lay before it was picked up again.
  report.clear_placed();
  report.correction = applied;
  report.correction_samples =
      applied ? static_cast<int>(placements_->entries().at(key).samples.size()) : 0;
  ++report.releases;
  const Pose release =
      want * planar_pose(applied.value_or(control::PlanarOffset{})) * part.marker_T_grasp;
  if (auto f = grip_at(release, target.approach_mm, false, ev)) return f;
  const auto* pm = job_.find_marker(part.marker);
  const double symmetry = pm ? pm->spec.symmetry_rad() : 2 * std::numbers::pi;
  if (truth_) {
    const auto part_true = truth_->base_T_marker(part.name);
    const auto target_true = truth_->base_T_marker(target.name);
    if (part_true && target_true) {
      const Pose want_true = *target_true * target.marker_T_part_marker;
      report.placed_error_mm = (part_true->translation() - want_true.translation()).norm();
      report.truth_offset = planar_offset(want_true, *part_true, symmetry);
      report.placed_yaw_deg = geometry::rad_to_deg(report.truth_offset->yaw_rad);
    }
  }
  if (!pl.verify) return std::nullopt;
  auto looked = look_after_release(part, target, at_target);
  Event e = ev;
  e.kind = EventKind::placed;
  e.phase = OperationPhase::place;
  e.placed_truth = report.truth_offset;
  e.placement_correction = applied;
  e.placement_samples = report.correction_samples;
  if (auto* f = std::get_if<Failure>(&looked)) {
    e.outcome = std::string(to_string(f->outcome));
    e.message = f->detail;
    emit(e);
    return *f;
  }
  placed = std::get<Placed>(looked);
  report.measured_offset = placed.offset;
  e.placed = placed.offset;
  e.placed_dz_mm = placed.dz_mm;
  e.message = placed.frames_left_out;
  const bool off = placed.offset.mm() > pl.tolerance_mm || placed.offset.deg() > pl.tolerance_deg;
  e.outcome = off ? "placed_off" : "ok";
  if (learning &&
      placements_->learn(key, context, applied.value_or(control::PlanarOffset{}), placed.offset,
                         yaws) &&
      on_placement_learned_)
    on_placement_learned_(*placements_);
  emit(e);
  if (!off) return std::nullopt;
  return Failure{Outcome::placed_off,
                 fmt::format("part '{}' placed {:.2f} mm and {:.2f} degrees off its place at '{}' "
                             "(tolerance {:.2f} mm, {:.2f} degrees)",
                             part.name, placed.offset.mm(), placed.offset.deg(), target.name,
                             pl.tolerance_mm, pl.tolerance_deg)};
}

OperationReport Sequencer::run_operation(int cycle, int index, const Operation& op) {
  const auto t0 = steady_clock::now();
  OperationReport rep;
  rep.cycle = cycle;
  rep.index = index;
  rep.part = op.part;
  rep.target = op.target;
  const PartEntry& part = *job_.find_part(op.part);
  const TargetEntry& target = *job_.find_target(op.target);
  Event ev;
  ev.cycle = cycle;
  ev.operation = index;
  ev.part = op.part;
  ev.target = op.target;
  Event start_event = ev;
  start_event.kind = EventKind::operation_start;
  emit(start_event);
  auto finish = [&](Outcome o, std::string detail) {
    rep.outcome = o;
    rep.detail = std::move(detail);
    rep.duration_s = ms_since(t0) / 1000.0;
    Event e = ev;
    e.kind = EventKind::operation_end;
    e.duration_s = rep.duration_s;
    e.outcome = std::string(to_string(o));
    e.message = rep.detail;
    emit(e);
    return rep;
  };

  try {
    if (auto f = commit(start_event)) return finish(f->outcome, f->detail);

    // Pick.
    Aligned at_part;
    if (auto f = align(part, OperationPhase::pick, rep.pick, at_part, ev))
      return finish(f->outcome, f->detail);
    Pose base_T_grasp = at_part.base_T_marker * part.marker_T_grasp;
    if (auto f = grip_at(base_T_grasp, part.approach_mm, true, ev))
      return finish(f->outcome, f->detail);

    // Place, and look.
    Aligned at_target;
    // Only with the target's own turn: for a marker without a key the detector picks the corner
    // ordering nearest the goal's angle, and another angle could pick another frame of the target.
    TargetEntry viewed = target;
    if (cell_.placement.equal_view)
      if (const auto g = equal_view_goal(part.goal, target.marker_T_part_marker);
          g && std::abs(geometry::wrap_angle(g->angle_rad - target.goal.angle_rad)) < 1e-9)
        viewed.goal = *g;
    for (int attempt = 0;; ++attempt) {
      if (auto f = align(viewed, OperationPhase::place, rep.place, at_target, ev))
        return finish(f->outcome, f->detail);
      Placed placed;
      auto f = release_at(part, target, viewed, at_target, base_T_grasp, rep.place, ev, placed,
                          attempt > 0);
      if (!f) break;
      const Recovery& rec = cell_.recovery[f->outcome];
      if (f->outcome != Outcome::placed_off || rec.action != RecoveryAction::retry ||
          attempt >= rec.attempts || stop_requested_ || abort_requested_)
        return finish(f->outcome, f->detail);
      // Pick it up from where it lies, seen from here, and place it again. Not learned: the look
      // pose is this one, not the part's station's.
      Event r = ev;
      r.kind = EventKind::step;
      r.phase = OperationPhase::place;
      r.outcome = std::string(to_string(f->outcome));
      r.message = fmt::format("{}; retry {} of {}: picking it up again", f->detail, attempt + 1,
                              rec.attempts);
      emit(r);
      // From here the part is being picked up again: where it lay says nothing about the outcome.
      rep.place.clear_placed();
      PartEntry again = part;
      again.base_T_marker = placed.base_T_part_marker;
      again.look.kind = LookSpec::Kind::tool_pose;
      again.look.base_T_tool = robot_.base_T_tool();
      AlignmentReport repick;
      Aligned at_again;
      if (auto g = align(again, OperationPhase::pick, repick, at_again, ev, false, placed.seen_px))
        return finish(g->outcome, g->detail);
      base_T_grasp = at_again.base_T_marker * part.marker_T_grasp;
      if (auto g = grip_at(base_T_grasp, part.approach_mm, true, ev))
        return finish(g->outcome, g->detail);
    }
    return finish(Outcome::ok, "");
  } catch (const std::exception& e) {
    // Nothing planned for this (a bug, memory, OpenCV): halt as for an abort, keep the record.
    robot_.stop();
    return finish(Outcome::aborted,
                  fmt::format("unexpected error: {}; STOP sent, motion latched", e.what()));
  }
}

std::optional<vision::AlignmentGoal> equal_view_goal(const vision::AlignmentGoal& pick,
                                                     const geometry::Pose& marker_T_part_marker) {
  const Pose place = control::cam_T_goal(pick) * marker_T_part_marker.inverse();
  const Eigen::Vector3d t = place.translation();
  if (std::hypot(t.x(), t.y()) > 1e-3 || place.linear()(2, 2) < 1.0 - 1e-9 || t.z() < 10.0 ||
      t.z() > 5000.0)
    return std::nullopt;
  vision::AlignmentGoal g;
  g.depth_mm = t.z();
  g.angle_rad = std::atan2(place.linear()(1, 0), place.linear()(0, 0));
  return g;
}

JobReport Sequencer::run() {
  return run_from(0, 0);
}

// The flags change under pause_mutex_: a waiter between its predicate check and its sleep would
// otherwise miss the wake-up and stay paused through a stop or an abort.
void Sequencer::request_stop() {
  {
    std::lock_guard lock(pause_mutex_);
    stop_requested_ = true;
  }
  pause_cv_.notify_all();
}

void Sequencer::request_abort() {
  {
    std::lock_guard lock(pause_mutex_);
    abort_requested_ = true;
    stop_requested_ = true;
  }
  pause_cv_.notify_all();
}

void Sequencer::request_pause() {
  pause_requested_ = true;
}

void Sequencer::resume() {
  {
    std::lock_guard lock(pause_mutex_);
    pause_requested_ = false;
  }
  pause_cv_.notify_all();
}

JobReport Sequencer::run_from(int first_cycle, int first_operation, int cycles) {
  const int total_cycles = cycles > 0 ? cycles : job_.cycles;
  start_ = steady_clock::now();
  JobReport job;
  {
    Event e;
    e.kind = EventKind::job_start;
    e.message = fmt::format("{} operations x {} cycles, strategy {}", job_.sequence.size(),
                            total_cycles, control::to_string(cell_.alignment.strategy));
    emit(e);
  }
  for (int cycle = first_cycle; cycle < total_cycles && !job.stopped; ++cycle) {
    if (cycle != first_cycle && before_cycle_ && !stop_requested_) {
      try {
        before_cycle_(cycle);
      } catch (const std::exception& e) {
        job.stopped = true;
        job.end = JobEnd::failed;
        job.stop_reason = fmt::format("before cycle {}: {}", cycle, e.what());
        break;
      }
    }
    for (std::size_t i = cycle == first_cycle ? static_cast<std::size_t>(first_operation) : 0;
         i < job_.sequence.size() && !job.stopped; ++i) {
      if (pause_requested_ && !stop_requested_) {  // between operations: nothing is held
        paused_ = true;
        Event p;
        p.kind = EventKind::paused;
        emit(p);
        std::unique_lock lock(pause_mutex_);
        pause_cv_.wait(lock, [this] { return !pause_requested_ || stop_requested_; });
        paused_ = false;
        Event r;
        r.kind = EventKind::resumed;
        emit(r);
      }
      if (stop_requested_) {
        job.stopped = true;
        job.end = abort_requested_ ? JobEnd::aborted : JobEnd::stopped;
        job.stop_reason = abort_requested_ ? "aborted" : "stop requested";
        break;
      }
      OperationReport r = run_operation(cycle, static_cast<int>(i), job_.sequence[i]);
      const bool holding =
          holding_;  // a failure between close and open leaves the part in the gripper
      const Recovery& rec = cell_.recovery[r.outcome];
      if (r.outcome != Outcome::ok && (rec.action == RecoveryAction::stop || holding)) {
        job.stopped = true;
        job.end =
            r.outcome == Outcome::aborted || abort_requested_ ? JobEnd::aborted : JobEnd::failed;
        job.stop_reason =
            holding && rec.action != RecoveryAction::stop
                ? fmt::format("{} with part '{}' in the gripper: stopping instead of skipping",
                              to_string(r.outcome), r.part)
                : fmt::format("{}: {}", to_string(r.outcome), r.detail);
      }
      job.operations.push_back(std::move(r));
    }
  }
  if (job.end == JobEnd::completed || (job.end == JobEnd::stopped && !holding_)) {
    // Back home at the end of a job, and parked there after a requested stop, so the next one
    // starts from a known pose. Not after a failure (the cause is not known to be gone), never
    // after an abort, and never with a part maybe held.
    const auto& lim = cell_.limits;
    if (auto f = move_to(cell_.robot.base_T_tool_home, lim.max_transfer_step_mm,
                         lim.max_transfer_step_deg)) {
      job.stopped = true;
      job.end = f->outcome == Outcome::aborted ? JobEnd::aborted : JobEnd::failed;
      job.stop_reason = "returning home: " + f->detail;
    }
  }
  job.part_maybe_held = holding_;
  job.duration_s = elapsed_s();
  Event e;
  e.kind = EventKind::job_end;
  e.outcome = job.stopped ? "stopped" : "done";
  e.message = job.stop_reason;
  emit(e);
  return job;
}

}  // namespace parapick::cell
