#include "lib/control/learned_correction.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "lib/control/context_entries.hpp"

namespace parapick::control {

using geometry::Pose;

MoveSize size_of(const Pose& p) {
  return {p.translation().norm(), geometry::rad_to_deg(Eigen::AngleAxisd(p.linear()).angle())};
}

MoveVector to_move_vector(const Pose& p) {
  const Eigen::AngleAxisd aa(p.linear());
  const Eigen::Vector3d r = geometry::rad_to_deg(aa.angle()) * aa.axis();
  const Eigen::Vector3d& t = p.translation();
  return {t.x(), t.y(), t.z(), r.x(), r.y(), r.z()};
}

Pose from_move_vector(const MoveVector& v) {
  const Eigen::Vector3d r(v[3], v[4], v[5]);
  const double angle = geometry::deg_to_rad(r.norm());
  const Eigen::Matrix3d rot = angle > 0
                                  ? Eigen::AngleAxisd(angle, r.normalized()).toRotationMatrix()
                                  : Eigen::Matrix3d::Identity();
  return geometry::make_pose(rot, {v[0], v[1], v[2]});
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

Vector6d vec(const MoveVector& v) {
  return Eigen::Map<const Vector6d>(v.data());
}

// A station's commanded moves as 6 numbers each, measured from its first one: turns near 180
// degrees stay small numbers (a rotation vector jumps there), and every station's inputs are
// taken about where its own moves go.
Vector6d input_of(const LearnedCorrection& e, const Pose& move) {
  return vec(to_move_vector(from_move_vector(e.samples.front().commanded).inverse() * move));
}

struct Means {
  Vector6d input = Vector6d::Zero(), error = Vector6d::Zero();
};

Means means_of(const LearnedCorrection& e) {
  Means m;
  for (const auto& s : e.samples)
    m.input += input_of(e, from_move_vector(s.commanded)), m.error += vec(s.error);
  const double n = static_cast<double>(e.samples.size());
  m.input /= n;
  m.error /= n;
  return m;
}

// The slopes B of d = d_s + B (c - c_s), pooled over the entries of one calibration, and how far
// along them a prediction goes: the range of the centred inputs they were fitted on, widened on
// each side by its own width. The error is affine in the move to well beyond that (the arm's
// gradient and the hand-eye conjugation), and a part that lies a little further turned than in the
// few cycles seen is the common case, not the exception: stopped at the range's edge, such moves
// were corrected up to 0.1 mm short (13 of 90 first moves from cycle 4 over 0.08 mm, 4 when
// followed; bench/RESULTS.md). Further than that a slope fitted on a few cycles is not trusted.
struct Slopes {
  Matrix6d map = Matrix6d::Zero();
  Vector6d lo = Vector6d::Zero(), hi = Vector6d::Zero();
};

Slopes pooled_slopes(const std::map<std::string, LearnedCorrection>& entries,
                     std::uint64_t calibration, double ridge) {
  Slopes out;
  Matrix6d ctc = Matrix6d::Zero(), ctd = Matrix6d::Zero();
  for (const auto& [k, e] : entries) {
    if (e.calibration != calibration || e.samples.size() < 2) continue;
    const Means m = means_of(e);
    for (const auto& s : e.samples) {
      const Vector6d c = input_of(e, from_move_vector(s.commanded)) - m.input;
      ctc += c * c.transpose();
      ctd += c * (vec(s.error) - m.error).transpose();
      out.lo = out.lo.cwiseMin(c);
      out.hi = out.hi.cwiseMax(c);
    }
  }
  out.map = (ctc + std::max(ridge, 1e-9) * Matrix6d::Identity()).ldlt().solve(ctd).transpose();
  const Vector6d width = out.hi - out.lo;
  out.lo -= width;
  out.hi += width;
  return out;
}

bool finite(const Pose& p) {
  return p.matrix().allFinite();
}

}  // namespace

bool CorrectionTable::has(const std::string& key, std::uint64_t context) {
  if (!config_.enabled) return false;
  const LearnedCorrection* e = entry_in_context(entries_, key, context);
  return e && !e->samples.empty();
}

namespace {

Eigen::Vector3d normal_of(const Pose& cam_T_marker) {
  return cam_T_marker.linear().col(2);
}

// The mean of the station's looks' normals, nullopt without any.
std::optional<Eigen::Vector3d> mean_normal(const std::vector<MoveSample>& samples) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& s : samples) sum += Eigen::Vector3d(s.look_normal.data());
  if (samples.empty() || sum.norm() == 0) return std::nullopt;
  return sum.normalized();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return geometry::rad_to_deg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

}  // namespace

Pose CorrectionTable::refine_look(const std::string& key, std::uint64_t context,
                                  const Pose& cam_T_marker) {
  if (!has(key, context)) return cam_T_marker;
  const auto& samples = entries_.at(key).samples;
  const auto before = mean_normal(samples);
  const Eigen::Vector3d seen = normal_of(cam_T_marker);
  if (!before || !(angle_deg(*before, seen) <= config_.max_look_tilt_deg)) return cam_T_marker;
  // This look counts as one of the window's: the mean of all of them.
  const double n = static_cast<double>(samples.size());
  const Eigen::Vector3d mean = (n * *before + seen).normalized();
  Pose out = cam_T_marker;
  // The least rotation that takes the seen normal to the mean, about the marker's centre.
  out.linear() =
      Eigen::Quaterniond::FromTwoVectors(seen, mean).toRotationMatrix() * cam_T_marker.linear();
  return out;
}

std::optional<Pose> CorrectionTable::correction(const std::string& key, std::uint64_t context,
                                                std::uint64_t calibration,
                                                const Pose& cam_T_camnext, const Pose& cam_T_goal) {
  if (!has(key, context) || !finite(cam_T_camnext) || !finite(cam_T_goal)) return std::nullopt;
  const Slopes slopes = pooled_slopes(entries_, calibration, config_.ridge);
  const LearnedCorrection& entry = entries_.at(key);
  const Means m = means_of(entry);
  const auto error_at = [&](const Pose& move) {
    // Never further along a slope than the moves it was fitted on went.
    const Vector6d c = (input_of(entry, move) - m.input).cwiseMax(slopes.lo).cwiseMin(slopes.hi);
    MoveVector d{};
    Eigen::Map<Vector6d>(d.data()) = m.error + slopes.map * c;
    return from_move_vector(d);
  };
  // The samples' inputs are the moves as commanded, corrections included: predict once at the
  // move, then at the move as it will be commanded.
  const Pose predicted = error_at(cam_T_camnext * error_at(cam_T_camnext).inverse());
  // Seen from the marker (conjugated by the goal), the error's translation is where the marker
  // lands, which the look measures to a few um; its rotation is the marker's tilt, which a look
  // measures to a few hundredths of a degree and no better, and the arm's systematic share of it
  // is of that size too. So all of the translation is corrected and only a share of the rotation.
  const Pose seen = cam_T_goal.inverse() * predicted * cam_T_goal;
  const Eigen::Quaterniond q(seen.linear());
  const Pose shrunk =
      geometry::make_pose(Eigen::Quaterniond::Identity()
                              .slerp(std::clamp(config_.rotation_share, 0.0, 1.0), q)
                              .normalized()
                              .toRotationMatrix(),
                          seen.translation());
  const Pose error = cam_T_goal * shrunk * cam_T_goal.inverse();
  // The limits are the learner's, on the error as predicted (what the looks measured), not on the
  // share of it corrected: that one's translation in the camera frame grows by the rotation left.
  const MoveSize size = size_of(predicted);
  if (!finite(error) || !(size.mm <= config_.max_residual_mm) ||
      !(size.deg <= config_.max_residual_deg))
    return std::nullopt;
  return error.inverse();
}

bool CorrectionTable::learn(const std::string& key, std::uint64_t context,
                            std::uint64_t calibration, const Pose& look, const Pose& commanded,
                            const Pose& applied, const Pose& residual) {
  if (!config_.enabled) return false;
  if (!finite(look) || !finite(commanded) || !finite(applied) || !finite(residual)) return false;
  const MoveSize r = size_of(residual);
  if (!(r.mm <= config_.max_residual_mm) || !(r.deg <= config_.max_residual_deg)) return false;
  LearnedCorrection& e = entries_[key];
  if (e.context != context || e.calibration != calibration)
    e = LearnedCorrection{{}, context, calibration};
  const Eigen::Vector3d normal = normal_of(look);
  if (const auto before = mean_normal(e.samples);
      before && !(angle_deg(*before, normal) <= config_.max_look_tilt_deg)) {
    // The part lay otherwise: neither its look nor its move is this station's. Unless it keeps
    // lying otherwise: then the fixture moved, or the samples came from a part that lay wrong,
    // and the station starts over from this look.
    if (++e.refused_in_a_row < kRefusalsToStartOver) return false;
    e.samples.clear();
  }
  e.refused_in_a_row = 0;
  // The look saw R = (L D)^-1, so the move's own error is D = (R L)^-1, whatever L was.
  e.samples.push_back({to_move_vector(commanded),
                       to_move_vector((residual * applied).inverse()),
                       {normal.x(), normal.y(), normal.z()}});
  keep_window(e);
  return true;
}

void CorrectionTable::set(const std::string& key, LearnedCorrection c) {
  keep_window(c);
  entries_[key] = std::move(c);
}

void CorrectionTable::keep_window(LearnedCorrection& e) const {
  const auto keep = static_cast<std::size_t>(std::max(config_.window, 1));
  if (e.samples.size() > keep)
    e.samples.erase(e.samples.begin(), e.samples.end() - static_cast<std::ptrdiff_t>(keep));
}

}  // namespace parapick::control
