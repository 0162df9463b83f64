#include "lib/cell/control_request.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <set>

namespace parapick::cell {

std::variant<ControlRequest, std::string> parse_control_request(const std::string& line) {
  if (line.size() > kMaxControlRequestBytes)
    return fmt::format("request too long ({} bytes; the limit is {})", line.size(), kMaxControlRequestBytes);
  YAML::Node n;
  try {
    n = YAML::Load(line);
  } catch (const YAML::Exception&) {
    return std::string("not JSON: send one object per line, e.g. {\"cmd\": \"status\"}");
  }
  if (!n.IsMap() || !n["cmd"] || !n["cmd"].IsScalar()) return std::string("not a request: expected {\"cmd\": \"...\"}");
  ControlRequest r;
  r.cmd = n["cmd"].as<std::string>();
  static const std::set<std::string> known{"status", "load", "start", "pause", "resume", "stop", "abort", "reset", "ack"};
  if (!known.count(r.cmd))
    return fmt::format("unknown cmd '{}': status, load, start, pause, resume, stop, abort, reset or ack", r.cmd.substr(0, 40));
  try {
    if (r.cmd == "load") {
      if (!n["job"] || !n["job"].IsScalar()) return std::string("load needs \"job\": the job file's path");
      r.job = n["job"].as<std::string>();
    }
    if (r.cmd == "start" && n["cycles"]) {
      r.cycles = n["cycles"].as<int>();
      if (r.cycles < 1 || r.cycles > 1000000) return fmt::format("cycles {} is not allowed: 1 to 1000000", r.cycles);
    }
    if (r.cmd == "ack") {
      if (!n["decision"] || !n["decision"].IsScalar()) return std::string("ack needs \"decision\": retry or skip");
      r.decision = n["decision"].as<std::string>();
      if (r.decision != "retry" && r.decision != "skip")
        return fmt::format("decision '{}' is not allowed: retry (redo the operation) or skip (go on with the next)",
                           r.decision.substr(0, 40));
    }
  } catch (const YAML::Exception&) {
    return std::string("a value has the wrong type (cycles is a whole number, job and decision are strings)");
  }
  return r;
}

}  // namespace parapick::cell
