#include "lib/service/control_request.hpp"

#include <fmt/format.h>

#include <map>
#include <set>

#include "lib/common/json_read.hpp"

namespace parapick::service {

namespace {

using common::JsonReader;

/// The keys each command takes besides "cmd".
const std::map<std::string, std::set<std::string>, std::less<>>& commands() {
  static const std::map<std::string, std::set<std::string>, std::less<>> c{
      {"status", {}}, {"load", {"job"}}, {"start", {"cycles"}},
      {"pause", {}},  {"resume", {}},    {"stop", {}},
      {"abort", {}},  {"reset", {}},     {"ack", {"decision"}},
  };
  return c;
}

std::string clip(std::string_view s) {
  return std::string(s.substr(0, 40));
}

}  // namespace

std::string control_command_list() {
  std::string list;
  for (const auto c : kControlCommands) list += (list.empty() ? "" : ", ") + std::string(c);
  return list;
}

std::variant<ControlRequest, std::string> parse_control_request(const std::string& line) {
  if (line.size() > kMaxControlRequestBytes)
    return fmt::format("request too long ({} bytes; the limit is {})", line.size(),
                       kMaxControlRequestBytes);
  // Strict JSON: one object, no YAML ("cmd: status"), no hex numbers, no repeated or unknown keys.
  JsonReader json;
  if (!json.parse(line))
    return fmt::format("not JSON ({}): send one object per line, e.g. {{\"cmd\": \"status\"}}",
                       json.error());
  const JsonReader::Value& root = json.root();
  const JsonReader::Value* cmd = json.find(root, "cmd");
  if (root.type != JsonReader::Type::object || !cmd)
    return std::string("not a request: expected {\"cmd\": \"...\"}");
  if (cmd->type != JsonReader::Type::string)
    return std::string("\"cmd\" must be a string, e.g. {\"cmd\": \"status\"}");
  ControlRequest r;
  r.cmd = std::string(cmd->text);
  const auto known = commands().find(r.cmd);
  if (known == commands().end())
    return fmt::format("unknown cmd '{}': {}", clip(r.cmd), control_command_list());
  std::set<std::string_view> seen;
  for (std::uint32_t i = 0; i < root.count; ++i) {
    const JsonReader::Value& m = *json.member(root, i);
    if (!seen.insert(m.key).second) return fmt::format("key \"{}\" is given twice", clip(m.key));
    if (m.key != "cmd" && !known->second.count(std::string(m.key))) {
      std::string allowed;
      for (const auto& k : known->second) allowed += (allowed.empty() ? "" : ", ") + k;
      return fmt::format("{} takes no key \"{}\"{}", r.cmd, clip(m.key),
                         allowed.empty() ? "" : " (it takes: " + allowed + ")");
    }
  }
  const auto string_of = [&](const char* key) -> const JsonReader::Value* {
    const JsonReader::Value* v = json.find(root, key);
    return v && v->type == JsonReader::Type::string ? v : nullptr;
  };
  if (r.cmd == "load") {
    const auto* job = string_of("job");
    if (!job) return std::string("load needs \"job\": the job file's path, a string");
    r.job = std::string(job->text);
  }
  if (r.cmd == "start") {
    if (const JsonReader::Value* c = json.find(root, "cycles")) {
      if (c->type != JsonReader::Type::number)
        return std::string(
            "cycles must be a whole number, e.g. {\"cmd\": \"start\", \"cycles\": 3}");
      // A whole number as JSON writes it: digits only (no sign, fraction or exponent).
      const bool whole = c->type == JsonReader::Type::number && !c->text.empty() &&
                         c->text.find_first_not_of("0123456789") == std::string_view::npos &&
                         c->text.size() <= 7;
      const double n = whole ? JsonReader::number(*c) : 0;
      if (!whole || n < 1 || n > 1000000)
        return fmt::format("cycles {} is not allowed: a whole number, 1 to 1000000",
                           clip(c->text.empty() ? "?" : c->text));
      r.cycles = static_cast<int>(n);
    }
  }
  if (r.cmd == "ack") {
    const auto* d = string_of("decision");
    if (!d) return std::string("ack needs \"decision\": retry or skip");
    r.decision = std::string(d->text);
    if (r.decision != "retry" && r.decision != "skip")
      return fmt::format(
          "decision '{}' is not allowed: retry (redo the operation) or skip (go on with the next)",
          clip(r.decision));
  }
  return r;
}

}  // namespace parapick::service
