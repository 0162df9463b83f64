#include "lib/vision/report.hpp"

#include <chrono>

namespace parapick::vision {

using common::Json;

FrameReport analyse_frame(const Detector& detector, const cv::Mat& bgr, const MarkerSpec& spec,
                          const AlignmentGoal& goal) {
  const auto t0 = std::chrono::steady_clock::now();
  FrameReport r;
  r.marker = spec.name;
  DetectionHints hints;
  hints.goal_angle_rad = goal.angle_rad;
  r.result = detector.detect(bgr, spec, hints);
  if (r.result.found()) {
    const auto& c = r.result.markers.front().corners_undistorted_px;
    r.cam_T_marker = estimate_pose(c, spec, detector.camera(), PoseMethod::ippe);
    r.cam_T_marker_paper = estimate_pose(c, spec, detector.camera(), PoseMethod::paper);
    r.depth_mm = depth_from_area_mm(c, spec, detector.camera());
    r.errors = image_errors(c, spec, detector.camera(), goal);
  }
  r.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Json corners_json(const Corners& corners) {
  Json a = Json::array();
  for (const auto& p : corners) a.push(Json::array({p.x(), p.y()}));
  return a;
}

Json pose_json(const geometry::Pose& pose) {
  Json r = Json::array();
  for (int i = 0; i < 3; ++i)
    r.push(Json::array({pose.linear()(i, 0), pose.linear()(i, 1), pose.linear()(i, 2)}));
  const auto& t = pose.translation();
  Json o = Json::object();
  o.set("R", r);
  o.set("t_mm", Json::array({t.x(), t.y(), t.z()}));
  return o;
}

namespace {
Json quality_json(const DetectionQuality& q) {
  Json o = Json::object();
  o.set("area_px2", q.area_px2);
  o.set("shape_residual", q.shape_residual);
  o.set("parallelism_px", q.parallelism_px);
  o.set("edge_contrast", q.edge_contrast);
  o.set("line_rms_px", q.line_rms_px);
  o.set("edge_points", q.edge_points);
  return o;
}
}  // namespace

Json to_json(const FrameReport& r) {
  const auto& res = r.result;
  Json o = Json::object();
  o.set("found", res.found());
  o.set("reason", std::string(to_string(res.failure)));
  if (!res.detail.empty()) o.set("detail", res.detail);
  o.set("marker", r.marker);
  if (res.found()) {
    const auto& d = res.markers.front();
    o.set("corners_px", corners_json(d.corners_px));
    o.set("corners_undistorted_px", corners_json(d.corners_undistorted_px));
    o.set("cam_T_marker", pose_json(r.cam_T_marker));
    o.set("cam_T_marker_paper", pose_json(r.cam_T_marker_paper));
    o.set("depth_mm", r.depth_mm);
    Json e = Json::object();
    e.set("e1", r.errors.e1);
    e.set("e2", r.errors.e2);
    e.set("e3", r.errors.e3);
    e.set("e4", r.errors.e4);
    e.set("e5", r.errors.e5);
    e.set("e5_deg", geometry::rad_to_deg(r.errors.e5));
    e.set("e6", r.errors.e6);
    o.set("errors", e);
    o.set("quality", quality_json(d.quality));
  } else {
    o.set("corners_px", nullptr);
  }
  Json cands = Json::array();
  for (const auto& m : res.markers) {
    Json c = Json::object();
    c.set("corners_px", corners_json(m.corners_px));
    c.set("centre_offset_px", m.centre_offset_px);
    cands.push(c);
  }
  o.set("candidates", cands);
  Json rej = Json::array();
  for (const auto& x : res.rejected) {
    Json c = Json::object();
    c.set("reason", std::string(to_string(x.reason)));
    c.set("detail", x.detail);
    c.set("centre_px", Json::array({x.centre_px.x(), x.centre_px.y()}));
    rej.push(c);
  }
  o.set("rejected", rej);
  o.set("used_region_hint", res.used_region_hint);
  o.set("time_ms", r.time_ms);
  return o;
}

}  // namespace parapick::vision
