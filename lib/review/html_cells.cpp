// The review across cells as one self-contained HTML page, like the shift's (html_output.cpp) and
// drawn with the same parts (html_parts.hpp): the table of cells, then one plot per figure with a
// line (or dots) per cell, each cell in the same colour in every plot and named in each legend.
// The per-alignment figures (convergence) and the snapshots stay in each cell's own report.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "lib/review/html_parts.hpp"
#include "lib/review/review.hpp"

namespace parapick::review {

namespace {

// Six colours, each solid, dashed, dotted and dash-dotted for lines, and as a dot, a ring, a
// square and a square's outline for points: 24 cells stay apart; the 25th looks like the first.
struct Style {
  std::string colour;
  int pattern = 0;  // 0..3
};
inline constexpr const char* kPatterns[] = {"", "6 3", "2 2", "8 3 2 3"};
inline constexpr std::size_t kStyles = kColourCount * 4;
Style cell_style(std::size_t i) {
  return {kColours[i % kColourCount], static_cast<int>(i % kStyles / kColourCount)};
}
std::string dash(const Style& s) {
  return dash_attr(kPatterns[s.pattern]);
}

void add_legend(Chart& c, const std::vector<CellReview>& cells, bool lines) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Style s = cell_style(i);
    c.legend.push_back({s.colour, cells[i].cell, lines, kPatterns[s.pattern], s.pattern});
  }
}

// A polyline through `pts` (data coordinates), with a dot at each point and the cell's name and
// each point's value in their tooltips.
void polyline(Chart& c, const std::vector<std::pair<double, double>>& pts, const Style& s,
              const std::string& name) {
  if (pts.empty()) return;
  std::string xy;
  for (const auto& [x, y] : pts) xy += fmt::format("{:.1f},{:.1f} ", c.px(x), c.py(y));
  c.body << fmt::format(
      R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="2"{}><title>{}</title>)"
      R"(</polyline>)",
      xy, s.colour, dash(s), esc(name));
  for (const auto& [x, y] : pts)
    c.body << fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="2.5" fill="{}"/>)", c.px(x),
                          c.py(y), s.colour);
}

// The smallest and largest of all cells' values; false when there are none.
bool range(const std::vector<std::vector<double>>& values, double& lo, double& hi) {
  bool any = false;
  for (const auto& v : values)
    for (double x : v) {
      lo = any ? std::min(lo, x) : x;
      hi = any ? std::max(hi, x) : x;
      any = true;
    }
  return any;
}

// What share (%) of each cell's values falls in each of `bins` bins (`bin_of` a value's, `x_of` a
// bin's place on the x axis `x`): cells of different sizes compare by the shape of their
// distributions. A line per cell.
struct Labels {
  const char *title, *xlabel, *ylabel;
};
template <typename BinOf, typename XOf>
std::string share_chart(const Labels& labels, Axis x, const std::vector<CellReview>& cells,
                        const std::vector<std::vector<double>>& values, int bins, BinOf bin_of,
                        XOf x_of) {
  Chart c;
  c.title = labels.title, c.xlabel = labels.xlabel, c.ylabel = labels.ylabel;
  c.x = std::move(x);
  double top = 1;
  std::vector<std::vector<std::pair<double, double>>> lines(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (values[i].empty()) continue;
    std::vector<int> n(static_cast<std::size_t>(bins), 0);
    for (double v : values[i]) ++n[static_cast<std::size_t>(std::clamp(bin_of(v), 0, bins - 1))];
    for (int k = 0; k < bins; ++k) {
      const double share = 100.0 * n[k] / static_cast<double>(values[i].size());
      lines[i].emplace_back(x_of(k), share);
      top = std::max(top, share);
    }
  }
  c.y = number_axis(0, std::min(top * 1.1, 100.0), 5);  // a share is never over 100 %
  add_legend(c, cells, true);
  for (std::size_t i = 0; i < cells.size(); ++i)
    polyline(c, lines[i], cell_style(i), cells[i].cell);
  return c.svg();
}

std::string cycle_by_cell(const std::vector<CellReview>& cells) {
  std::vector<std::vector<double>> v(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (const auto& o : cells[i].review.operations) v[i].push_back(o.duration_s);
  double lo = 0, hi = 0;
  range(v, lo, hi);
  const double a = hi > lo ? lo : lo - 0.5, z = hi > lo ? hi : hi + 0.5;
  constexpr int kBins = 16;
  return share_chart(
      {"Cycle time by cell", "seconds per operation", "share of operations (%)"},
      number_axis(a, z, 6), cells, v, kBins,
      [&](double x) { return static_cast<int>((x - a) / (z - a) * kBins); },
      [&](int k) { return a + (z - a) * (k + 0.5) / kBins; });
}

std::string moves_by_cell(const std::vector<CellReview>& cells) {
  std::vector<std::vector<double>> v(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (const auto& a : cells[i].review.alignments) v[i].push_back(a.moves);
  double lo = 0, hi = 1;
  range(v, lo, hi);
  // A move more on each side (none below 0): each line rises from 0 % and falls back to it, which
  // shows even when all of a cell's alignments took the same number of moves.
  lo = std::max(0.0, lo - 1), hi += 1;
  const int first = static_cast<int>(lo);
  // Points on whole moves, ticks under them, as the shift's bars are.
  return share_chart(
      {"Robot moves per alignment by cell", "moves", "share of alignments (%)"},
      number_axis(lo - 0.5, hi + 0.5, 8, 1, TickFit::inside), cells, v,
      static_cast<int>(hi) - first + 1, [&](double m) { return static_cast<int>(m) - first; },
      [&](int k) { return first + k; });
}

// Each cell's coarse corrections over the common time axis, in time order: a cell whose line
// climbs while the others stay flat is the one whose camera moved.
std::string coarse_by_cell(const Review& r, const std::vector<CellReview>& cells) {
  Chart c;
  c.title = "Coarse correction over time by cell";
  c.ylabel = "coarse move (mm)";
  std::vector<std::vector<std::pair<double, double>>> lines(cells.size());
  std::int64_t first = 0, last = 0;
  double top = 1e-3;
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (const auto& a : cells[i].review.alignments)
      if (a.coarse_mm) {
        lines[i].emplace_back(static_cast<double>(a.end_ms), *a.coarse_mm);
        first = first ? std::min(first, a.end_ms) : a.end_ms;
        last = std::max(last, a.end_ms);
        top = std::max(top, *a.coarse_mm);
      }
  if (!first) first = r.first_ms, last = r.last_ms;
  c.x = time_axis(first, last, 6);
  c.xlabel = c.x.title;
  c.y = number_axis(0, top * 1.1, 5);
  add_legend(c, cells, true);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    auto& pts = lines[i];
    std::stable_sort(pts.begin(), pts.end(),
                     [](const auto& p, const auto& q) { return p.first < q.first; });
    // A readable, bounded page: a week is 200,000 alignments, the plot 400 pixels wide.
    const std::size_t step = std::max<std::size_t>(1, pts.size() / 1000);
    std::vector<std::pair<double, double>> kept;
    for (std::size_t k = 0; k < pts.size(); k += step) kept.push_back(pts[k]);
    polyline(c, kept, cell_style(i), cells[i].cell);
  }
  return c.svg();
}

std::string errors_by_cell(const std::vector<CellReview>& cells) {
  Chart c;
  c.title = "Final image error (e1, e2) by cell", c.xlabel = "e1 (px)", c.ylabel = "e2 (px)";
  double m = 1e-3;
  for (const auto& cell : cells)
    for (const auto& a : cell.review.alignments)
      m = std::max({m, std::abs(a.final_errors[0]), std::abs(a.final_errors[1])});
  c.x = c.y = number_axis(-1.1 * m, 1.1 * m, 6);
  add_legend(c, cells, false);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto& al = cells[i].review.alignments;
    const std::size_t step = std::max<std::size_t>(1, al.size() / 1000);  // a bounded page
    const Style st = cell_style(i);
    for (std::size_t k = 0; k < al.size(); k += step)
      c.body << dot_svg(c.px(al[k].final_errors[0]), c.py(al[k].final_errors[1]), 2, st.colour,
                        st.pattern, 0.7);
  }
  return c.svg();
}

}  // namespace

std::string to_html(const Review& r, const std::vector<CellReview>& cells) {
  std::ostringstream o;
  o << page_head("parapick review across cells");
  o << "<h1>parapick review across cells</h1>";
  o << fmt::format("<p><small>{} cell(s), {} file(s), {} lines</small></p>", cells.size(),
                   r.files.size(), r.lines);
  for (const auto& c : cells)
    if (!c.summary.drift_warning.empty())
      o << "<div class=\"warn\"><b>Drift at " << esc(c.cell) << ":</b> "
        << esc(c.summary.drift_warning) << "</div>";
  o << "<h2>Cells</h2><table class=\"cells\"><tr><th>cell</th><th>operations</th>"
       "<th>succeeded</th><th>success</th><th>cycle p50</th><th>cycle p95</th>"
       "<th>moves per alignment</th><th>coarse correction (quarters)</th><th>failures</th>"
       "<th>snapshots</th></tr>";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellReview& c = cells[i];
    const Summary& s = c.summary;
    const Style st = cell_style(i);
    o << fmt::format(
        R"(<tr><th><svg class="swatch" width="24" height="10"><line x1="0" y1="5" x2="24" )"
        R"(y2="5" stroke="{}" stroke-width="2"{}/></svg> {}</th><td>{}</td><td>{}</td>)"
        R"(<td>{:.1f} %</td><td>{:.2f} s</td><td>{:.2f} s</td><td>{:.2f}</td><td>{}</td>)"
        R"(<td>{}</td><td>{}</td></tr>)",
        st.colour, dash(st), esc(c.cell), s.operations, s.succeeded,
        s.operations ? 100.0 * s.succeeded / s.operations : 0.0, s.cycle_time_s.p50,
        s.cycle_time_s.p95, s.moves_per_alignment.mean, esc(coarse_text(s)), esc(failures_text(s)),
        c.review.snapshots.size());
  }
  o << "</table>";
  o << "<h2>Plots</h2><div class=\"plots\">" << cycle_by_cell(cells) << moves_by_cell(cells)
    << coarse_by_cell(r, cells) << errors_by_cell(cells) << "</div>";
  o << "<p><small>The convergence of single alignments and the failure snapshots are in each "
       "cell's own report (parapick review DIR --html).</small></p>";
  o << "</body></html>\n";
  return o.str();
}

}  // namespace parapick::review
