#include "lib/config/cell_file_edit.hpp"

#include <fmt/format.h>

#include <sstream>
#include <vector>

#include "lib/config/cell_file.hpp"
#include "lib/config/config_error.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::config {

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::size_t indent_of(const std::string& l) {
  return l.find_first_not_of(' ');
}
bool blank_or_comment(const std::string& l) {
  const auto i = indent_of(l);
  return i == std::string::npos || l[i] == '#';
}

/// Sets `section.key` to the flow-style `value`, replacing the key's line and any lines nested
/// under it; adds the key (and the section) when missing.
void set_key(std::vector<std::string>& lines, const std::string& section, const std::string& key,
             const std::string& value) {
  std::size_t s = 0;
  while (s < lines.size() && lines[s].rfind(section + ":", 0) != 0) ++s;
  if (s == lines.size()) {
    lines.push_back("");
    lines.push_back(section + ":");
    lines.push_back("  " + key + ": " + value);
    return;
  }
  std::size_t end = s + 1;  // the section's lines: until the next top-level key
  while (end < lines.size() && (blank_or_comment(lines[end]) || indent_of(lines[end]) > 0)) ++end;
  for (std::size_t i = s + 1; i < end; ++i) {
    if (blank_or_comment(lines[i])) continue;
    const std::size_t ind = indent_of(lines[i]);
    if (lines[i].compare(ind, key.size() + 1, key + ":") != 0) continue;
    // Keep a trailing comment on the key's own line: whatever follows the flow value's closing
    // bracket (found by matching, since the comment may hold brackets too).
    std::string comment;
    std::size_t at = lines[i].find_first_not_of(' ', ind + key.size() + 1);
    if (at != std::string::npos && (lines[i][at] == '[' || lines[i][at] == '{')) {
      int depth = 0;
      for (; at < lines[i].size(); ++at) {
        depth += lines[i][at] == '[' || lines[i][at] == '{';
        depth -= lines[i][at] == ']' || lines[i][at] == '}';
        if (depth == 0) break;
      }
      const auto hash = lines[i].find('#', at);
      if (hash != std::string::npos) comment = "   " + lines[i].substr(hash);
    } else if (at != std::string::npos && lines[i][at] == '#') {  // no value on the line, a comment
      comment = "   " + lines[i].substr(at);
    } else if (at !=
               std::string::npos) {  // a scalar ends where " #" starts a comment, after its quotes
      std::size_t from = at;
      if (lines[i][at] == '"' || lines[i][at] == '\'') {
        const auto close = lines[i].find(lines[i][at], at + 1);
        from = close == std::string::npos ? lines[i].size() : close;
      }
      const auto hash = lines[i].find(" #", from);
      if (hash != std::string::npos) comment = "   " + lines[i].substr(hash + 1);
    }
    std::size_t j = i + 1;
    while (j < end && !blank_or_comment(lines[j]) && indent_of(lines[j]) > ind) ++j;
    lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i + 1),
                lines.begin() + static_cast<std::ptrdiff_t>(j));
    std::string line(ind, ' ');
    line.append(key).append(": ").append(value).append(comment);
    lines[i] = std::move(line);
    return;
  }
  // Not there: after the section's last non-blank line.
  std::size_t at = end;
  while (at > s + 1 && blank_or_comment(lines[at - 1])) --at;
  lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), "  " + key + ": " + value);
}

std::string number(double v) {
  return fmt::format("{:.10g}", v);
}

}  // namespace

std::string response_yaml(const vision::Response& r) {
  switch (r.kind) {
    case vision::Response::Kind::linear:
      return "linear";
    case vision::Response::Kind::srgb:
      return "srgb";
    case vision::Response::Kind::gamma:
      break;
  }
  return "{gamma: " + number(r.gamma) + "}";
}

std::string with_camera_calibration(const std::string& name, const std::string& text,
                                    const vision::CameraModel& c, bool with_response) {
  (void)load_cell_text(name, text);  // refuse to edit a file that is already broken
  auto lines = lines_of(text);
  set_key(lines, "camera", "image_size_px", fmt::format("[{}, {}]", c.width_px, c.height_px));
  set_key(lines, "camera", "intrinsics",
          fmt::format("{{ku: {}, kv: {}, gamma: {}, u0: {}, v0: {}}}", number(c.ku), number(c.kv),
                      number(c.gamma), number(c.u0), number(c.v0)));
  std::string d = "[";
  for (std::size_t i = 0; i < c.distortion.size(); ++i)
    d += (i ? ", " : "") + number(c.distortion[i]);
  set_key(lines, "camera", "distortion", d + "]");
  if (with_response) set_key(lines, "camera", "response", response_yaml(c.response));
  std::string out = joined(lines);  // not const: returned by move
  const CellConfig back = load_cell_text(name, out);
  const auto& b = back.camera;
  auto same = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(x));
  };
  bool ok = b.width_px == c.width_px && b.height_px == c.height_px && same(b.ku, c.ku) &&
            same(b.kv, c.kv) && same(b.gamma, c.gamma) && same(b.u0, c.u0) && same(b.v0, c.v0) &&
            b.distortion.size() == c.distortion.size();
  for (std::size_t i = 0; ok && i < c.distortion.size(); ++i)
    ok = same(b.distortion[i], c.distortion[i]);
  if (with_response)
    ok = ok && b.response.kind == c.response.kind &&
         (c.response.kind != vision::Response::Kind::gamma ||
          same(b.response.gamma, c.response.gamma));
  if (!ok)
    throw ConfigError(name, 0, 0, "camera",
                      "could not be rewritten in place (an unusual layout): edit it by hand");
  return out;
}

std::string with_hand_eye(const std::string& name, const std::string& text,
                          const geometry::Pose& tool_T_cam) {
  (void)load_cell_text(name, text);
  auto lines = lines_of(text);
  const auto p = geometry::xyzabc_from_pose(tool_T_cam);
  set_key(
      lines, "hand_eye", "tool_T_cam",
      fmt::format("{{xyz_mm: [{}, {}, {}], abc_deg: [{}, {}, {}]}}", number(p.x_mm), number(p.y_mm),
                  number(p.z_mm), number(p.a_deg), number(p.b_deg), number(p.c_deg)));
  std::string out = joined(lines);  // not const: returned by move
  const CellConfig back = load_cell_text(name, out);
  if ((back.tool_T_cam.translation() - tool_T_cam.translation()).norm() > 1e-6 ||
      !back.tool_T_cam.rotation().isApprox(tool_T_cam.rotation(), 1e-6))
    throw ConfigError(name, 0, 0, "hand_eye.tool_T_cam",
                      "could not be rewritten in place (an unusual layout): edit it by hand");
  return out;
}

std::string with_strategy(const std::string& name, const std::string& text,
                          const std::string& strategy) {
  auto lines = lines_of(text);
  set_key(lines, "strategy", "name", strategy);
  std::string out = joined(lines);  // not const: returned by move
  (void)load_cell_text(name, out);
  return out;
}

std::string with_check_observation(const std::string& name, const std::string& text,
                                   const geometry::Pose& cam_T_marker) {
  (void)load_cell_text(name, text);
  auto lines = lines_of(text);
  const auto& r = cam_T_marker.linear();
  const auto& t = cam_T_marker.translation();
  set_key(lines, "check", "expected_cam_T_marker",
          fmt::format("{{R: [[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]], t_mm: [{}, {}, {}]}}",
                      number(r(0, 0)), number(r(0, 1)), number(r(0, 2)), number(r(1, 0)),
                      number(r(1, 1)), number(r(1, 2)), number(r(2, 0)), number(r(2, 1)),
                      number(r(2, 2)), number(t.x()), number(t.y()), number(t.z())));
  std::string out = joined(lines);  // not const: returned by move
  const CellConfig back = load_cell_text(name, out);
  if (!back.check || !back.check->expected_cam_T_marker ||
      (back.check->expected_cam_T_marker->translation() - t).norm() > 1e-6)
    throw ConfigError(name, 0, 0, "check.expected_cam_T_marker",
                      "could not be written in place (an unusual layout): edit it by hand");
  return out;
}

}  // namespace parapick::config
