// The review as one self-contained HTML page: inline CSS, plots drawn as inline SVG, snapshots as
// data: URIs. No scripts, no fonts, nothing fetched: it opens the same on a cell PC without a
// network and in a mail attachment.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "lib/review/html_parts.hpp"
#include "lib/review/plot_axes.hpp"
#include "lib/review/review.hpp"

namespace parapick::review {

namespace {

std::string base64(const std::string& in) {
  static constexpr char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    o += t[v >> 18], o += t[(v >> 12) & 63], o += t[(v >> 6) & 63], o += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    o += t[v >> 18], o += t[(v >> 12) & 63], o += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v =
        (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    o += t[v >> 18], o += t[(v >> 12) & 63], o += t[(v >> 6) & 63], o += '=';
  }
  return o;
}

// A bar's edges in its tooltip, more closely than the axis gives them.
std::string fmt_value(double v) {
  const double a = std::abs(v);
  if (a != 0 && (a < 0.01 || a >= 10000)) return fmt::format("{:.1e}", v);
  if (a < 1) return fmt::format("{:.3g}", v);
  return fmt::format("{:.4g}", v);
}

std::string histogram(const std::vector<double>& v, const std::string& title,
                      const std::string& xlabel, int bins) {
  Chart c;
  c.title = title, c.xlabel = xlabel, c.ylabel = "operations";
  if (v.empty()) {
    c.x = number_axis(0, 1, 6), c.y = number_axis(0, 1, 5, 1);
    return c.svg();
  }
  const double lo = *std::min_element(v.begin(), v.end()),
               hi = *std::max_element(v.begin(), v.end());
  const double a = hi > lo ? lo : lo - 0.5, z = hi > lo ? hi : hi + 0.5;
  std::vector<int> n(static_cast<std::size_t>(bins), 0);
  for (double x : v)
    ++n[std::min<std::size_t>(static_cast<std::size_t>((x - a) / (z - a) * bins),
                              static_cast<std::size_t>(bins - 1))];
  c.x = number_axis(a, z, 6);
  c.y = number_axis(0, *std::max_element(n.begin(), n.end()) * 1.1, 5, 1);
  for (int k = 0; k < bins; ++k) {
    const double xa = a + (z - a) * k / bins, xb = a + (z - a) * (k + 1) / bins;
    c.body << fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}">)"
                          R"(<title>{}..{}: {}</title></rect>)",
                          c.px(xa) + 0.5, c.py(n[k]), std::max(0.5, c.px(xb) - c.px(xa) - 1),
                          c.py(0) - c.py(n[k]), kColours[0], fmt_value(xa), fmt_value(xb), n[k]);
  }
  return c.svg();
}

std::string moves_chart(const std::vector<Alignment>& al) {
  std::map<int, int> n;
  for (const auto& a : al) ++n[a.moves];
  Chart c;
  c.title = "Robot moves per alignment", c.xlabel = "moves", c.ylabel = "alignments";
  if (n.empty()) {
    c.x = number_axis(-0.5, 1.5, 6, 1, TickFit::inside), c.y = number_axis(0, 1, 5, 1);
    return c.svg();
  }
  int most = 0;
  for (const auto& [k, v] : n) most = std::max(most, v);
  // Bars on whole moves, ticks under them: the axis ends half a move beyond the outer bars.
  c.x = number_axis(n.begin()->first - 0.5, n.rbegin()->first + 0.5, 8, 1, TickFit::inside);
  c.y = number_axis(0, most * 1.1, 5, 1);
  for (const auto& [k, v] : n)
    c.body << fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}">)"
                          R"(<title>{} moves: {}</title></rect>)",
                          c.px(k - 0.4), c.py(v), c.px(k + 0.4) - c.px(k - 0.4), c.py(0) - c.py(v),
                          kColours[2], k, v);
  return c.svg();
}

std::string error_scatter(const std::vector<Alignment>& al) {
  Chart c;
  c.title = "Final image error of each alignment (e1, e2)", c.xlabel = "e1 (px)",
  c.ylabel = "e2 (px)";
  double m = 1e-3;
  for (const auto& a : al)
    m = std::max({m, std::abs(a.final_errors[0]), std::abs(a.final_errors[1])});
  c.x = c.y = number_axis(-1.1 * m, 1.1 * m, 6);
  const std::size_t step = std::max<std::size_t>(1, al.size() / 3000);  // a readable, bounded page
  for (std::size_t i = 0; i < al.size(); i += step)
    c.body << fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2" fill="{}" fill-opacity="0.6"/>)",
                          c.px(al[i].final_errors[0]), c.py(al[i].final_errors[1]), kColours[1]);
  return c.svg();
}

std::string coarse_chart(const Review& r, const Summary& s) {
  Chart c;
  c.title =
      "Coarse correction over the shift" + std::string(s.drift_warning.empty() ? "" : " (DRIFT)");
  c.ylabel = "coarse move (mm)";
  std::vector<std::pair<std::int64_t, double>> pts;  // (UTC ms, mm)
  for (const auto& a : r.alignments)
    if (a.coarse_mm) pts.emplace_back(a.end_ms, *a.coarse_mm);
  std::int64_t last = r.first_ms;
  double ymax = 1e-3;
  for (const auto& [t, y] : pts) last = std::max(last, t), ymax = std::max(ymax, y);
  c.x = time_axis(r.first_ms, pts.empty() ? r.last_ms : last, 6);
  c.xlabel = c.x.title;
  c.y = number_axis(0, ymax * 1.1, 5);
  if (pts.empty()) return c.svg();
  c.legend.push_back({kColours[3], "coarse move"});
  const std::size_t step = std::max<std::size_t>(1, pts.size() / 3000);
  for (std::size_t i = 0; i < pts.size(); i += step)
    c.body << fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2" fill="{}" fill-opacity="0.6"/>)",
                          c.px(static_cast<double>(pts[i].first)), c.py(pts[i].second),
                          kColours[3]);
  if (!s.coarse_slope_mm_per_h) return c.svg();
  // The summary's least-squares line, which is in hours since the first event.
  auto hours = [&](std::int64_t t) { return static_cast<double>(t - r.first_ms) / 3.6e6; };
  double mt = 0, my = 0;
  for (const auto& [t, y] : pts) mt += hours(t), my += y;
  mt /= static_cast<double>(pts.size()), my /= static_cast<double>(pts.size());
  const double y_at = my + *s.coarse_slope_mm_per_h * (0 - mt);
  const double y_end = my + *s.coarse_slope_mm_per_h * (hours(last) - mt);
  c.body << fmt::format(
      R"(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="#222" stroke-width="2" )"
      R"(stroke-dasharray="6 3"/>)",
      c.px(static_cast<double>(r.first_ms)), c.py(std::clamp(y_at, 0.0, c.y.hi)),
      c.px(static_cast<double>(last)), c.py(std::clamp(y_end, 0.0, c.y.hi)));
  c.legend.push_back({"#222", "trend, least squares", true, "6 3"});
  return c.svg();
}

std::string convergence(const std::vector<Trace>& traces) {
  static constexpr const char* names[] = {"e1 (px)", "e2 (px)",  "e3 (px)",
                                          "e4 (px)", "e5 (deg)", "e6 (mm)"};
  std::string o;
  for (int k = 0; k < 6; ++k) {
    Chart c;
    c.w = 300, c.h = 200, c.l = 52;
    c.title = std::string("Convergence of ") + names[k], c.xlabel = "step", c.ylabel = names[k];
    double lo = 0, hi = 0;
    std::size_t steps = 1;
    auto val = [k](const std::array<double, 6>& e) {
      return k == 4 ? e[k] * 180.0 / std::numbers::pi : e[k];
    };
    for (const auto& t : traces) {
      steps = std::max(steps, t.steps.size());
      for (const auto& e : t.steps) lo = std::min(lo, val(e)), hi = std::max(hi, val(e));
    }
    c.y = number_axis(lo, hi, 6);
    c.x = number_axis(0, std::max<double>(1, static_cast<double>(steps - 1)), 5, 1);
    for (std::size_t i = 0; i < traces.size(); ++i) {
      std::string pts;
      for (std::size_t s = 0; s < traces[i].steps.size(); ++s)
        pts += fmt::format("{:.1f},{:.1f} ", c.px(static_cast<double>(s)),
                           c.py(val(traces[i].steps[s])));
      c.body << fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="2">)"
                            R"(<title>{}</title></polyline>)",
                            pts, kColours[i % 6], esc(traces[i].label));
    }
    o += c.svg();
  }
  return o;
}

// One legend for the six convergence plots, in a column beside them: the same traces in the
// same colours in each, and a label is too long to repeat six times.
std::string trace_legend(const std::vector<Trace>& traces) {
  if (traces.empty()) return "";
  std::string o = "<div class=\"legend\">";
  for (std::size_t i = 0; i < traces.size(); ++i) {
    // Lines break between the label's parts only, not inside its date.
    std::string label = traces[i].label + fmt::format(" ({} moves)", traces[i].moves), parts;
    for (std::size_t at = 0; at != std::string::npos;) {
      const std::size_t comma = label.find(", ", at);
      parts += (at ? ", " : "") + std::string("<span class=\"nw\">") +
               esc(label.substr(at, comma == std::string::npos ? comma : comma - at)) + "</span>";
      at = comma == std::string::npos ? comma : comma + 2;
    }
    o += fmt::format(
        R"(<div><svg class="swatch" width="24" height="10"><line x1="0" y1="5" x2="24" y2="5" )"
        R"(stroke="{}" stroke-width="2"/></svg> {}</div>)",
        kColours[i % 6], parts);
  }
  return o + "</div>";
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string to_html(const Review& r, const Summary& s) {
  std::ostringstream o;
  o << page_head("parapick shift review");
  o << "<h1>parapick shift review</h1>";
  o << fmt::format("<p><small>{} file(s), {} lines, {} job(s)</small></p>", r.files.size(), r.lines,
                   r.jobs);
  if (!s.drift_warning.empty())
    o << "<div class=\"warn\"><b>Drift:</b> " << esc(s.drift_warning) << "</div>";
  o << "<h2>Summary</h2><table>";
  auto row = [&](const std::string& k, const std::string& v) {
    o << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>";
  };
  row("operations", fmt::format("{} ({} succeeded, {} failed, {:.1f} %)", s.operations, s.succeeded,
                                s.failed, s.operations ? 100.0 * s.succeeded / s.operations : 0.0));
  for (const auto& [k, v] : s.failures_by_reason) row("  failed: " + k, std::to_string(v));
  row("cycle time", fmt::format("p50 {:.2f} s, p95 {:.2f} s, max {:.2f} s", s.cycle_time_s.p50,
                                s.cycle_time_s.p95, s.cycle_time_s.max));
  row("moves per alignment",
      fmt::format("mean {:.2f}, p95 {:.0f}, max {:.0f}", s.moves_per_alignment.mean,
                  s.moves_per_alignment.p95, s.moves_per_alignment.max));
  for (const auto& [k, v] : r.learned)
    row("learned correction " + k,
        fmt::format("{:.3f} mm, {:.3f} deg ({} samples); one move in {} of {}", v.mm, v.deg,
                    v.samples, v.one_move, v.applied));
  for (const auto& [k, v] : s.placed) {
    const std::string line = placed_line(k, v);
    row("placed " + k, line.substr(line.find(": ") + 2));
  }
  const auto& e = s.final_abs_errors;
  row("final |e1..e4| mean / p95 (px)",
      fmt::format("{:.3f}/{:.3f}, {:.3f}/{:.3f}, {:.3f}/{:.3f}, {:.3f}/{:.3f}", e[0].mean, e[0].p95,
                  e[1].mean, e[1].p95, e[2].mean, e[2].p95, e[3].mean, e[3].p95));
  row("final |e5| mean / p95 (deg)", fmt::format("{:.3f} / {:.3f}", e[4].mean, e[4].p95));
  row("final |e6| mean / p95 (mm)", fmt::format("{:.3f} / {:.3f}", e[5].mean, e[5].p95));
  if (s.coarse_mm.n < kTrendMinimum)
    row("coarse correction",
        fmt::format("mean {:.1f} mm (too few alignments for a trend)", s.coarse_mm.mean));
  else
    row("coarse correction",
        fmt::format("first quarter {:.1f} mm, last quarter {:.1f} mm, trend {}",
                    s.coarse_first_quarter_mm, s.coarse_last_quarter_mm,
                    s.coarse_slope_mm_per_h ? fmt::format("{:+.2f} mm/h", *s.coarse_slope_mm_per_h)
                                            : "n/a (under half an hour)"));
  const auto& p = r.problems;
  if (p.any())
    row("skipped", fmt::format("{} bad line(s), {} over 1 MiB, {} unknown schema, {} missing "
                               "snapshot file(s), {} unreadable file(s)",
                               p.bad_lines, p.long_lines, p.unknown_schema,
                               p.missing_snapshot_files, p.unreadable_files));
  o << "</table>";
  std::vector<double> cycle;
  for (const auto& x : r.operations) cycle.push_back(x.duration_s);
  o << "<h2>Plots</h2><div class=\"plots\">"
    << histogram(cycle, "Cycle time", "seconds per operation", 24) << moves_chart(r.alignments)
    << error_scatter(r.alignments) << coarse_chart(r, s) << "</div>";
  o << "<h2>Convergence of the alignments that took the most moves</h2>"
    << "<div class=\"beside\"><div class=\"plots\">" << convergence(r.traces) << "</div>"
    << trace_legend(r.traces) << "</div>";
  o << fmt::format("<h2>Failure snapshots ({})</h2><div class=\"gallery\">", r.snapshots.size());
  // The latest first, a bounded number: a bad week must not make a page no browser opens.
  const std::size_t shown = std::min<std::size_t>(r.snapshots.size(), 48);
  for (std::size_t i = 0; i < shown; ++i) {
    const Snapshot& x = r.snapshots[r.snapshots.size() - 1 - i];
    o << "<div class=\"snap\">";
    const std::string bytes = x.image_file.empty() ? std::string() : read_bytes(x.image_file);
    if (!bytes.empty())
      o << "<img alt=\"failure snapshot\" src=\"data:image/jpeg;base64," << base64(bytes) << "\">";
    else
      o << "<div class=\"missing\">image missing</div>";
    o << fmt::format("<div><b>{}</b> {} &rarr; {}<br><small>{}</small><br>{}</div></div>",
                     esc(x.outcome), esc(x.part), esc(x.target), esc(x.time), esc(x.message));
  }
  o << "</div></body></html>\n";
  return o.str();
}

}  // namespace parapick::review
