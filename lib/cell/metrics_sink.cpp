#include "lib/cell/metrics_sink.hpp"

#include <algorithm>
#include <cmath>

#include "lib/common/vocabulary.hpp"
#include "lib/config/recovery_policy.hpp"
#include "lib/geometry/pose.hpp"

namespace parapick::cell {

namespace {

bool detection_outcome(std::string_view o) {
  const auto parsed = config::outcome_from_string(o);
  return parsed && std::find(kDetectionFailures.begin(), kDetectionFailures.end(), *parsed) !=
                       kDetectionFailures.end();
}

std::optional<double> seconds_of(const Event& e) {
  if (e.compute_ms < 0) return std::nullopt;
  return e.compute_ms / 1000.0;
}

}  // namespace

MetricsEventSink::MetricsEventSink(ports::Metrics& metrics, const config::JobConfig& job,
                                   const vision::CameraModel& camera)
    : metrics_(metrics), focal_px_(0.5 * (camera.ku + camera.kv)) {
  for (const auto& p : job.parts) part_depth_mm_[p.name] = p.goal.depth_mm;
  for (const auto& t : job.targets) target_depth_mm_[t.name] = t.goal.depth_mm;
}

std::optional<double> MetricsEventSink::measured_lateral_mm(const Event& e) const {
  if (!e.errors || !e.phase || focal_px_ <= 0) return std::nullopt;
  const bool pick = *e.phase == OperationPhase::pick;
  const auto& depths = pick ? part_depth_mm_ : target_depth_mm_;
  const auto it = depths.find(pick ? e.part : e.target);
  if (it == depths.end()) return std::nullopt;  // a station of a job reloaded since
  return std::hypot(e.errors->e1, e.errors->e2) * it->second / focal_px_;
}

void MetricsEventSink::emit(const Event& e) noexcept {
  // Nothing below allocates except a map lookup's key: a throw is not expected, and a sink must
  // not throw whatever happens (EventSink's contract).
  try {
    switch (e.kind) {
      case EventKind::operation_start:
        metrics_.progress(e.cycle, e.operation);
        break;
      case EventKind::look:
      case EventKind::step:
        if (!e.outcome.empty()) {
          if (detection_outcome(e.outcome)) metrics_.detection(e.outcome, std::nullopt);
          break;
        }
        if (e.errors) metrics_.detection("found", seconds_of(e));
        if (e.state == control::AlignState::coarse && e.move && e.phase) {
          const bool pick = *e.phase == OperationPhase::pick;
          metrics_.coarse_correction(
              to_string(*e.phase), pick ? e.part : e.target, e.move->translation().norm(),
              geometry::rad_to_deg(Eigen::AngleAxisd(e.move->linear()).angle()));
        }
        break;
      case EventKind::aligned: {
        if (e.errors) metrics_.detection("found", seconds_of(e));
        const std::string_view phase = e.phase ? to_string(*e.phase) : std::string_view("");
        if (e.truth)
          metrics_.alignment(phase, e.moves, e.truth->lateral_mm, std::abs(e.truth->depth_mm),
                             true);
        else
          metrics_.alignment(phase, e.moves, measured_lateral_mm(e),
                             e.errors ? std::optional(std::abs(e.errors->e6)) : std::nullopt,
                             false);
        break;
      }
      case EventKind::operation_end:
        metrics_.operation(e.part, e.target, e.outcome, e.duration_s);
        if (detection_outcome(e.outcome)) metrics_.detection(e.outcome, std::nullopt);
        break;
      default:
        break;
    }
  } catch (...) {  // the figure is lost, the job goes on
  }
}

template <typename F>
auto MeteredRobot::counted(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ports::RobotError& e) {
    metrics_.robot_fault(to_string(e.kind()));
    throw;
  }
}

geometry::Pose MeteredRobot::base_T_tool() {
  return counted([&] { return inner().base_T_tool(); });
}

void MeteredRobot::move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) {
  metrics_.robot_move();  // commanded: a move that then fails is a move and a fault
  counted([&] { inner().move_ptp(base_T_tool, deadline); });
}

void MeteredRobot::set_gripper(bool closed, std::chrono::milliseconds deadline) {
  counted([&] { inner().set_gripper(closed, deadline); });
}

}  // namespace parapick::cell
