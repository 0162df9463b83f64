// What the review's two HTML pages (html_output.cpp: one shift; html_cells.cpp: the cells side by
// side) draw with: the colours, HTML escaping, the style sheet, and Chart, an SVG plot with round
// ticks (plot_axes.hpp) and a legend beside its frame. Private to lib/review. Pure, thread-
// compatible.
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "lib/review/plot_axes.hpp"

namespace parapick::review {

inline constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c",
                                           "#9467bd", "#ff7f0e", "#17becf"};
inline constexpr int kColourCount = 6;

/// `s` with & < > " escaped, for text and attribute values.
std::string esc(const std::string& s);

/// `<!DOCTYPE html>` up to and including `<body>`: the inline style sheet, no scripts.
std::string page_head(const std::string& title);

struct LegendEntry {
  std::string colour, label;
  bool line = false;        // the swatch: a line, or a dot
  std::string dasharray{};  // the line's stroke-dasharray ("6 3"); empty: solid
  int dot = 0;              // the dot's shape: dot_svg's
};

/// ` stroke-dasharray="PATTERN"` for an SVG line or polyline; empty for a solid one ("").
std::string dash_attr(const std::string& dasharray);

/// A point marker at (x, y) px: shape 0 a filled dot, 1 a ring, 2 a filled square, 3 a square's
/// outline (so that cells of the same colour stay apart where no line can be dashed).
std::string dot_svg(double x, double y, double r, const std::string& colour, int shape,
                    double opacity = 1.0);

/// A legend's label of at most kLegendChars bytes: a longer one is cut, with "…", and the whole
/// of it is the text's tooltip.
inline constexpr std::size_t kLegendChars = 20;
/// The first `bytes` bytes of UTF-8 `s`, or fewer: never ending inside a character.
std::string utf8_prefix(const std::string& s, std::size_t bytes);

/// A plot area with axes, ticks and labels, and a legend in a column right of the frame, where
/// it hides no data; maps data to pixels. Set the axes before drawing: px and py read them.
struct Chart {
  static constexpr int kLegendWidth = 150, kDateRow = 12, kLegendRow = 18;
  Axis x, y;
  int w = 460, h = 260;  // the frame's box and margins; a legend widens the SVG beyond w
  int l = 58, r = 12, t = 28, b = 42;
  std::string title, xlabel, ylabel;
  std::vector<LegendEntry> legend;
  std::ostringstream body;

  bool dated() const {
    return std::any_of(x.ticks.begin(), x.ticks.end(),
                       [](const AxisTick& k) { return !k.date.empty(); });
  }
  int base() const { return h - b - (dated() ? kDateRow : 0); }  // the frame's bottom edge
  double px(double v) const { return l + (v - x.lo) / (x.hi - x.lo) * (w - l - r); }
  double py(double v) const { return base() - (v - y.lo) / (y.hi - y.lo) * (base() - t); }
  /// The whole SVG element: frame, ticks, labels, legend, then the body.
  std::string svg() const;
};

}  // namespace parapick::review
