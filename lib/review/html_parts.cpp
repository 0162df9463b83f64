// The parts the review's HTML pages share (html_parts.hpp).
#include "lib/review/html_parts.hpp"

#include <fmt/format.h>

namespace parapick::review {

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string page_head(const std::string& title) {
  return R"(<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>)" + esc(title) +
         R"(</title><style>
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1400px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:17px;margin:24px 0 8px;border-bottom:1px solid #ccc}
table{border-collapse:collapse}td,th{padding:3px 10px;border-bottom:1px solid #eee;text-align:left}
.warn{background:#fff3cd;border:1px solid #e0b000;padding:8px 12px;margin:12px 0}
.plots{display:flex;flex-wrap:wrap;gap:12px}.plot{background:#fafafa;border:1px solid #ddd}
.plot .title{font-weight:600;font-size:13px}.plot .frame{fill:none;stroke:#888}.plot .grid{stroke:#e4e4e4}
.plot .tick{stroke:#888}.plot .tl{font-size:10px;fill:#555}.plot .al{font-size:11px;fill:#333}
.plot .lg{font-size:11px;fill:#333}.beside{display:flex;gap:16px;align-items:flex-start}
.beside>.plots{flex:1 1 auto}.legend{flex:0 0 280px;font-size:12px;line-height:1.7}
.legend div{padding-left:30px;text-indent:-30px}.legend .nw{white-space:nowrap}
.gallery{display:flex;flex-wrap:wrap;gap:12px}.snap{width:300px;border:1px solid #ddd;padding:6px;background:#fafafa}
.snap img{width:100%}.snap .missing{height:160px;display:flex;align-items:center;justify-content:center;background:#eee;color:#900}
.cells th{white-space:nowrap}small{color:#666}</style></head><body>)";
}

std::string utf8_prefix(const std::string& s, std::size_t bytes) {
  if (bytes >= s.size()) return s;
  // Back to the start of the character the cut falls in: never half of a multi-byte one.
  while (bytes > 0 && (static_cast<unsigned char>(s[bytes]) & 0xC0) == 0x80) --bytes;
  return s.substr(0, bytes);
}

std::string dash_attr(const std::string& dasharray) {
  return dasharray.empty() ? "" : fmt::format(R"( stroke-dasharray="{}")", dasharray);
}

std::string dot_svg(double x, double y, double r, const std::string& colour, int shape,
                    double opacity) {
  const std::string paint =
      shape % 2 == 0 ? fmt::format(R"(fill="{}")", colour)
                     : fmt::format(R"(fill="none" stroke="{}" stroke-width="1.2")", colour);
  const std::string alpha = opacity < 1.0 ? fmt::format(R"( opacity="{}")", opacity) : "";
  if (shape / 2 % 2 == 0)
    return fmt::format(R"(<circle cx="{:.1f}" cy="{:.1f}" r="{}" {}{}/>)", x, y, r, paint, alpha);
  return fmt::format(R"(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" {}{}/>)", x - r,
                     y - r, 2 * r, 2 * r, paint, alpha);
}

std::string Chart::svg() const {
  std::ostringstream o;
  const int full = w + (legend.empty() ? 0 : kLegendWidth), bottom = base();
  // A legend longer than the frame is tall makes the SVG taller, not cut off.
  const int tall = std::max(h, t + 12 + kLegendRow * static_cast<int>(legend.size()));
  o << fmt::format(R"(<svg class="plot" xmlns="http://www.w3.org/2000/svg" width="{0}" )"
                   R"(height="{1}" viewBox="0 0 {0} {1}" role="img">)",
                   full, tall);
  o << fmt::format(R"(<text x="{}" y="18" class="title">{}</text>)", l, esc(title));
  o << fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" class="frame"/>)", l, t, w - l - r,
                   bottom - t);
  for (const AxisTick& k : x.ticks) {
    o << fmt::format(R"(<line x1="{0:.1f}" y1="{1}" x2="{0:.1f}" y2="{2}" class="tick"/>)"
                     R"(<text x="{0:.1f}" y="{3}" class="tl {4}" text-anchor="middle">{5}</text>)",
                     px(k.at), bottom, bottom + 4, bottom + 16, x.clock ? "t" : "x", esc(k.label));
    if (!k.date.empty())
      o << fmt::format(R"(<text x="{:.1f}" y="{}" class="tl d" text-anchor="middle">{}</text>)",
                       px(k.at), bottom + 16 + kDateRow, esc(k.date));
  }
  for (const AxisTick& k : y.ticks)
    o << fmt::format(R"(<line x1="{0}" y1="{1:.1f}" x2="{2}" y2="{1:.1f}" class="grid"/>)"
                     R"(<text x="{3}" y="{4:.1f}" class="tl y" text-anchor="end">{5}</text>)",
                     l, py(k.at), w - r, l - 5, py(k.at) + 4, esc(k.label));
  o << fmt::format(R"(<text x="{}" y="{}" class="al" text-anchor="middle">{}</text>)",
                   (l + w - r) / 2, h - 6, esc(xlabel));
  o << fmt::format(R"svg(<text x="14" y="{0}" class="al" text-anchor="middle" )svg"
                   R"svg(transform="rotate(-90 14 {0})">{1}</text>)svg",
                   (t + bottom) / 2, esc(ylabel));
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const LegendEntry& e = legend[i];
    const int lx = w, ly = t + 12 + kLegendRow * static_cast<int>(i);
    if (e.line)
      o << fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2"{}/>)",
                       lx, ly - 4, lx + 18, ly - 4, e.colour, dash_attr(e.dasharray));
    else
      o << dot_svg(lx + 9, ly - 4, 3, e.colour, e.dot);
    // A name that would run past the SVG's edge is cut; the whole name stays as its tooltip.
    const bool cut = e.label.size() > kLegendChars;
    o << fmt::format(R"(<text x="{}" y="{}" class="lg">{}{}</text>)", lx + 24, ly,
                     esc(cut ? utf8_prefix(e.label, kLegendChars - 1) + "\u2026" : e.label),
                     cut ? "<title>" + esc(e.label) + "</title>" : "");
  }
  o << body.str() << "</svg>";
  return o.str();
}
}  // namespace parapick::review
