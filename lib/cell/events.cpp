#include "lib/cell/events.hpp"

#include <filesystem>
#include <stdexcept>

#include "lib/common/time.hpp"
#include "lib/control/learned_correction.hpp"

namespace parapick::cell {

using common::Json;

namespace {

// A camera move as translation mm and rotation vector degrees.
Json move_json(const geometry::Pose& p) {
  const control::MoveVector v = control::to_move_vector(p);
  Json m = Json::object();
  m.set("t_mm", Json::array({v[0], v[1], v[2]}));
  m.set("r_deg", Json::array({v[3], v[4], v[5]}));
  return m;
}

Json planar_json(const control::PlanarOffset& p) {
  Json j = Json::object();
  j.set("t_mm", Json::array({p.x_mm, p.y_mm}))
      .set("mm", p.mm())
      .set("deg", geometry::rad_to_deg(p.yaw_rad));
  return j;
}

}  // namespace

Json to_json(const Event& e) {
  Json o = Json::object();
  o.set("schema", kEventSchema);
  if (e.time.time_since_epoch().count() != 0) o.set("time", common::iso_utc_ms(e.time));
  o.set("t_s", e.t_s);
  o.set("kind", std::string(to_string(e.kind)));
  if (!e.cell.empty()) o.set("cell", e.cell);
  if (e.operation >= 0) {
    o.set("cycle", e.cycle);
    o.set("operation", e.operation);
  }
  if (!e.part.empty()) o.set("part", e.part);
  if (!e.target.empty()) o.set("target", e.target);
  if (e.phase) o.set("phase", std::string(to_string(*e.phase)));
  if (e.state) o.set("state", std::string(control::to_string(*e.state)));
  if (e.errors) {
    Json x = Json::object();
    x.set("e1", e.errors->e1)
        .set("e2", e.errors->e2)
        .set("e3", e.errors->e3)
        .set("e4", e.errors->e4);
    x.set("e5", e.errors->e5).set("e6", e.errors->e6);
    o.set("errors", x);
  }
  if (e.move) o.set("move", move_json(*e.move));
  if (e.correction)
    o.set("correction", move_json(*e.correction).set("samples", e.correction_samples));
  if (e.placed) {
    Json p = planar_json(*e.placed);
    p.set("t_mm", Json::array({e.placed->x_mm, e.placed->y_mm, e.placed_dz_mm}));
    o.set("placed", p);
  }
  if (e.placed_truth) o.set("placed_truth", planar_json(*e.placed_truth));
  if (e.placement_correction) {
    Json c = planar_json(*e.placement_correction);
    c.set("samples", e.placement_samples);
    o.set("placement_correction", c);
  }
  if (e.quality) {
    Json q = Json::object();
    q.set("line_rms_px", e.quality->line_rms_px)
        .set("shape_residual", e.quality->shape_residual)
        .set("area_px2", e.quality->area_px2);
    o.set("quality", q);
  }
  if (e.corners_px) {
    Json c = Json::array();
    for (const auto& p : *e.corners_px) c.push(Json::array({p.x(), p.y()}));
    o.set("corners_px", c);
  }
  if (e.moves >= 0) o.set("moves", e.moves);
  if (e.compute_ms >= 0) o.set("compute_ms", e.compute_ms);
  if (e.duration_s >= 0) o.set("duration_s", e.duration_s);
  if (!e.outcome.empty()) o.set("outcome", e.outcome);
  if (!e.message.empty()) o.set("message", e.message);
  if (e.truth) {
    Json t = Json::object();
    t.set("lateral_mm", e.truth->lateral_mm).set("depth_mm", e.truth->depth_mm);
    t.set("tilt_deg", e.truth->tilt_deg).set("yaw_deg", e.truth->yaw_deg);
    o.set("truth", t);
  }
  return o;
}

std::string canonical_event_line(const Event& e) {
  Event c = e;
  c.t_s = 0;
  c.time = {};  // when, and how long, differ between any two runs
  c.duration_s = -1;
  c.compute_ms = -1;
  c.truth.reset();
  c.placed_truth.reset();
  c.message.clear();
  c.cell.clear();
  return to_json(c).dump();
}

}  // namespace parapick::cell
