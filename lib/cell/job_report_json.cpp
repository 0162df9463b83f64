#include "lib/cell/job_report_json.hpp"

#include <map>

namespace parapick::cell {

using common::Json;

namespace {

Json alignment_json(const AlignmentReport& a) {
  Json o = Json::object();
  o.set("done", a.done);
  o.set("moves_coarse", a.moves_coarse);
  o.set("moves_fine", a.moves_fine);
  o.set("moves_translate", a.moves_translate);
  o.set("moves_rotate", a.moves_rotate);
  o.set("attempts", a.attempts);
  if (a.truth) {
    o.set("lateral_mm", a.truth->lateral_mm);
    o.set("depth_mm", a.truth->depth_mm);
    o.set("tilt_deg", a.truth->tilt_deg);
    o.set("yaw_deg", a.truth->yaw_deg);
  }
  return o;
}

}  // namespace

Json to_json(const JobReport& report, const std::string& strategy, std::uint64_t seed) {
  Json ops = Json::array();
  int ok = 0;
  double moves = 0;
  int alignments = 0;
  std::map<std::string, int> by_reason;
  for (const auto& r : report.operations) {
    Json o = Json::object();
    o.set("cycle", r.cycle);
    o.set("part", r.part);
    o.set("target", r.target);
    o.set("outcome", std::string(to_string(r.outcome)));
    if (!r.detail.empty()) o.set("detail", r.detail);
    o.set("duration_s", r.duration_s);
    o.set("pick", alignment_json(r.pick));
    Json place = alignment_json(r.place);
    if (r.place.placed_error_mm) place.set("placed_error_mm", *r.place.placed_error_mm);
    if (r.place.placed_yaw_deg) place.set("placed_yaw_deg", *r.place.placed_yaw_deg);
    if (const auto& m = r.place.measured_offset) {
      place.set("measured_offset_mm", m->mm())
          .set("measured_offset_deg", geometry::rad_to_deg(m->yaw_rad));
      place.set("measured_offset_xy_mm", Json::array({m->x_mm, m->y_mm}));
    }
    if (const auto& t = r.place.truth_offset)
      place.set("placed_offset_xy_mm", Json::array({t->x_mm, t->y_mm}));
    if (const auto& c = r.place.correction) {
      Json j = Json::object();
      j.set("t_mm", Json::array({c->x_mm, c->y_mm})).set("deg", geometry::rad_to_deg(c->yaw_rad));
      place.set("placement_correction", j.set("samples", r.place.correction_samples));
    }
    if (r.place.releases > 1) place.set("releases", r.place.releases);
    o.set("place", place);
    ops.push(o);
    if (r.outcome == config::Outcome::ok)
      ++ok;
    else
      ++by_reason[std::string(to_string(r.outcome))];
    for (const AlignmentReport* a : {static_cast<const AlignmentReport*>(&r.pick),
                                     static_cast<const AlignmentReport*>(&r.place)})
      if (a->done) {
        moves += a->moves_coarse + a->moves_fine;
        ++alignments;
      }
  }
  Json reasons = Json::object();
  for (const auto& [k, v] : by_reason) reasons.set(k, v);
  Json totals = Json::object();
  totals.set("operations", static_cast<int>(report.operations.size()));
  totals.set("succeeded", ok);
  totals.set("failed", static_cast<int>(report.operations.size()) - ok);
  totals.set("failures_by_reason", reasons);
  totals.set("moves_per_alignment_mean", alignments ? moves / alignments : 0.0);
  totals.set("duration_s", report.duration_s);
  totals.set("stopped", report.stopped);
  if (!report.stop_reason.empty()) totals.set("stop_reason", report.stop_reason);
  totals.set("strategy", strategy);
  totals.set("seed", static_cast<std::int64_t>(seed));
  Json out = Json::object();
  out.set("operations", ops);
  out.set("totals", totals);
  return out;
}

}  // namespace parapick::cell
