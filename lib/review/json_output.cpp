// The review as JSON for other programs (schema "parapick.review/1"): the same figures as the
// text summary, times as UTC ISO 8601, absent values as null.
#include "lib/review/review.hpp"

#include <cstdint>
#include <string>

#include "lib/common/time.hpp"

namespace parapick::review {

namespace {
common::Json pjson(const Percentiles& p) {
  return common::Json::object()
      .set("p50", p.p50)
      .set("p95", p.p95)
      .set("max", p.max)
      .set("mean", p.mean)
      .set("n", p.n);
}
std::string iso(std::int64_t ms) {
  return ms == 0 ? "" : common::iso_utc_s(ms);
}
// The figures a shift and a cell are judged by, the same keys in both outputs.
void set_figures(common::Json& j, const Review& r, const Summary& s) {
  using common::Json;
  j.set("operations", s.operations).set("succeeded", s.succeeded).set("failed", s.failed);
  j.set("success_rate", s.operations ? static_cast<double>(s.succeeded) / s.operations : 0.0);
  Json reasons = Json::object();
  for (const auto& [k, v] : s.failures_by_reason) reasons.set(k, v);
  j.set("failures_by_reason", reasons);
  j.set("cycle_time_s", pjson(s.cycle_time_s));
  j.set("alignments", static_cast<int>(r.alignments.size()));
  j.set("moves_per_alignment", pjson(s.moves_per_alignment));
  Json fe = Json::object();
  static constexpr const char* names[] = {"e1_px", "e2_px", "e3_px", "e4_px", "e5_deg", "e6_mm"};
  for (int k = 0; k < 6; ++k) fe.set(names[k], pjson(s.final_abs_errors[k]));
  j.set("final_abs_errors", fe);
  Json c = pjson(s.coarse_mm);
  c.set("first_quarter_mean", s.coarse_first_quarter_mm)
      .set("last_quarter_mean", s.coarse_last_quarter_mm);
  c.set("slope_mm_per_h",
        s.coarse_slope_mm_per_h ? common::Json(*s.coarse_slope_mm_per_h) : common::Json());
  j.set("coarse_correction_mm", c);
  j.set("drift_warning", s.drift_warning.empty() ? Json() : Json(s.drift_warning));
}
}  // namespace

common::Json to_json(const Review& r, const Summary& s) {
  using common::Json;
  Json j = Json::object();
  j.set("schema", "parapick.review/1");
  Json files = Json::array();
  for (const auto& f : r.files) files.push(f);
  j.set("files", files).set("lines", static_cast<std::int64_t>(r.lines)).set("jobs", r.jobs);
  j.set("from", iso(r.first_ms)).set("to", iso(r.last_ms));
  set_figures(j, r, s);
  Json learned = Json::object();
  for (const auto& [k, v] : r.learned)
    learned.set(k, Json::object()
                       .set("mm", v.mm)
                       .set("deg", v.deg)
                       .set("samples", v.samples)
                       .set("applied", v.applied)
                       .set("one_move", v.one_move)
                       .set("time", iso(v.time_ms)));
  j.set("learned_corrections", learned);
  Json placed = Json::object();
  for (const auto& [k, v] : s.placed) {
    Json x = Json::object();
    x.set("seen_mm", pjson(v.mm)).set("seen_abs_deg", pjson(v.deg));
    x.set("placed_off", v.off).set("part_lost", v.lost);
    x.set("true_mean_mm", v.truth_mean_mm ? Json(*v.truth_mean_mm) : Json());
    x.set("learned_mm", v.correction_mm ? Json(*v.correction_mm) : Json());
    x.set("learned_samples", v.correction_samples);
    placed.set(k, x);
  }
  j.set("placements", placed);
  Json snaps = Json::array();
  for (const auto& x : r.snapshots)
    snaps.push(Json::object()
                   .set("time", x.time)
                   .set("part", x.part)
                   .set("outcome", x.outcome)
                   .set("events", x.events_file)
                   .set("image", x.image_file.empty() ? Json() : Json(x.image_file)));
  j.set("snapshots", snaps);
  Json p = Json::object();
  p.set("bad_lines", r.problems.bad_lines).set("unknown_schema", r.problems.unknown_schema);
  p.set("missing_snapshot_files", r.problems.missing_snapshot_files)
      .set("unreadable_files", r.problems.unreadable_files);
  p.set("long_lines", r.problems.long_lines);
  Json ex = Json::array();
  for (const auto& e : r.problems.examples) ex.push(e);
  p.set("examples", ex);
  j.set("problems", p);
  return j;
}

common::Json to_json(const std::vector<CellReview>& cells) {
  common::Json rows = common::Json::array();
  for (const auto& c : cells) {
    common::Json row = common::Json::object();
    row.set("cell", c.cell);
    set_figures(row, c.review, c.summary);
    row.set("from", iso(c.review.first_ms)).set("to", iso(c.review.last_ms));
    row.set("jobs", c.review.jobs).set("snapshots", static_cast<int>(c.review.snapshots.size()));
    rows.push(row);
  }
  return common::Json::object().set("cells", rows);
}

}  // namespace parapick::review
