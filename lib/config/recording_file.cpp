#include "lib/config/recording_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/config/config_error.hpp"

namespace parapick::config {

using common::Json;

namespace {

Json pose_json(const geometry::Pose& p) {
  Json m = Json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.push(p.linear()(r, c));
  for (int r = 0; r < 3; ++r) m.push(p.translation()(r));
  Json o = Json::object();
  o.set("m", m);
  return o;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in)
    throw ConfigError(p.string(), 0, 0, "",
                      "cannot open: is this a recording directory (parapick run --record DIR)?");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* call_name(Interaction::Call c) {
  switch (c) {
    case Interaction::Call::pose:
      return "pose";
    case Interaction::Call::move:
      return "move";
    case Interaction::Call::gripper:
      return "gripper";
    case Interaction::Call::frame:
      return "frame";
  }
  return "?";
}

}  // namespace

std::string to_line(const Interaction& i) {
  Json o = Json::object();
  o.set("call", call_name(i.call));
  switch (i.call) {
    case Interaction::Call::pose:
      o.set("pose", pose_json(i.pose));
      break;
    case Interaction::Call::move:
      o.set("target", pose_json(i.pose));
      break;
    case Interaction::Call::gripper:
      o.set("closed", i.closed);
      break;
    case Interaction::Call::frame:
      o.set("file", i.file);
      break;
  }
  if (i.error_kind) {
    Json e = Json::object();
    e.set("kind", *i.error_kind).set("message", i.error_message);
    o.set("error", e);
  }
  return o.dump();
}

Recording load_recording(const std::string& dir) {
  namespace fs = std::filesystem;
  Recording r;
  r.dir = dir;
  r.cell_text = read_all(fs::path(dir) / "cell.yaml");
  r.job_text = read_all(fs::path(dir) / "job.yaml");
  const fs::path ip = fs::path(dir) / "interactions.jsonl";
  std::istringstream in(read_all(ip));
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    auto fail = [&](const std::string& why) {
      throw ConfigError(ip.string(), line_no, 1, "", why);
    };
    YAML::Node n;
    try {
      n = YAML::Load(line);
    } catch (const YAML::Exception& e) {
      fail(std::string("not valid JSON: ") + e.what());
    }
    Interaction i;
    const std::string call = n["call"] ? n["call"].as<std::string>() : "";
    auto pose = [&](const char* key) {
      const YAML::Node m = n[key]["m"];
      if (!m || !m.IsSequence() || m.size() != 12)
        fail(fmt::format("{}: expected {{\"m\": [12 numbers]}}", key));
      geometry::Pose p = geometry::Pose::Identity();
      for (int k = 0; k < 9; ++k) p.linear()(k / 3, k % 3) = m[k].as<double>();
      for (int k = 0; k < 3; ++k) p.translation()(k) = m[9 + k].as<double>();
      return p;
    };
    try {
      if (call == "pose") {
        i.call = Interaction::Call::pose;
        i.pose = pose("pose");
      } else if (call == "move") {
        i.call = Interaction::Call::move;
        i.pose = pose("target");
      } else if (call == "gripper") {
        i.call = Interaction::Call::gripper;
        i.closed = n["closed"].as<bool>();
      } else if (call == "frame") {
        i.call = Interaction::Call::frame;
        i.file = n["file"].as<std::string>();
        // A recording names its frames relative to itself; a path that climbs out of it would make
        // replay read whatever file the line names.
        if (!common::stays_inside(i.file))
          fail(fmt::format(
              "file '{}' is not inside the recording directory (a relative path without '..' is)",
              i.file));
      } else {
        fail(fmt::format("call '{}' is not allowed: pose, move, gripper or frame", call));
      }
      if (n["error"]) {
        i.error_kind = n["error"]["kind"].as<int>();
        i.error_message = n["error"]["message"].as<std::string>();
      }
    } catch (const YAML::Exception& e) {
      fail(std::string("malformed entry: ") + e.what());
    }
    r.interactions.push_back(i);
  }
  std::istringstream ev(read_all(fs::path(dir) / "events.jsonl"));
  for (std::string line; std::getline(ev, line);)
    if (!line.empty()) r.events.push_back(line);
  return r;
}

}  // namespace parapick::config
