#include "lib/service/control_request.hpp"

#include <fmt/format.h>

#include <map>
#include <set>

#include "lib/common/json_read.hpp"

namespace parapick::service {

namespace {

using common::JsonReader;

/// The keys each command takes besides "cmd".
const std::set<std::string>& keys_of(ControlCommand c) {
  static const std::map<ControlCommand, std::set<std::string>> keys{
      {ControlCommand::load, {"job"}},
      {ControlCommand::start, {"cycles"}},
      {ControlCommand::ack, {"decision"}}};
  static const std::set<std::string> none;
  const auto k = keys.find(c);
  return k == keys.end() ? none : k->second;
}

std::string clip(std::string_view s) {
  return std::string(s.substr(0, 40));
}

}  // namespace

std::string control_command_list() {
  std::string list;
  for (const auto& entry : kControlCommands.entries)
    list += (list.empty() ? "" : ", ") + std::string(entry.second);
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
  const auto known = control_command_from_string(cmd->text);
  if (!known) return fmt::format("unknown cmd '{}': {}", clip(cmd->text), control_command_list());
  r.cmd = *known;
  const std::set<std::string>& keys = keys_of(r.cmd);
  std::set<std::string_view> seen;
  for (std::uint32_t i = 0; i < root.count; ++i) {
    const JsonReader::Value& m = *json.member(root, i);
    if (!seen.insert(m.key).second) return fmt::format("key \"{}\" is given twice", clip(m.key));
    if (m.key != "cmd" && !keys.count(std::string(m.key))) {
      std::string allowed;
      for (const auto& k : keys) allowed += (allowed.empty() ? "" : ", ") + k;
      return fmt::format("{} takes no key \"{}\"{}", to_string(r.cmd), clip(m.key),
                         allowed.empty() ? "" : " (it takes: " + allowed + ")");
    }
  }
  const auto string_of = [&](const char* key) -> const JsonReader::Value* {
    const JsonReader::Value* v = json.find(root, key);
    return v && v->type == JsonReader::Type::string ? v : nullptr;
  };
  if (r.cmd == ControlCommand::load) {
    const auto* job = string_of("job");
    if (!job) return std::string("load needs \"job\": the job file's path, a string");
    r.job = std::string(job->text);
  }
  if (r.cmd == ControlCommand::start) {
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
  if (r.cmd == ControlCommand::ack) {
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
