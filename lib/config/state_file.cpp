#include "lib/config/state_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/common/time.hpp"
#include "lib/config/config_error.hpp"
#include "lib/config/yaml_access.hpp"

namespace parapick::config {

std::string unknown_phase_note(std::string_view phase) {
  return fmt::format(
      "unknown phase '{}' in the state file: answer `parapick ctl ack skip` to go on", phase);
}

std::uint64_t text_digest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void write_state(const std::string& path, const RunState& s) {
  common::Json j = common::Json::object();
  j.set("schema", kStateSchema)
      .set("job", s.job)
      .set("job_digest", fmt::format("{:016x}", s.job_digest));
  j.set("cycles", s.cycles).set("cycle", s.cycle).set("operation", s.operation).set("part", s.part);
  j.set("phase", std::string(to_string(s.phase)));
  if (!s.note.empty()) j.set("note", s.note);
  if (!s.ending.empty()) j.set("ending", s.ending);
  j.set("updated", common::iso_utc_s(common::utc_ms(std::chrono::system_clock::now())));
  // 0640: the service group may read where a job stands; nobody else. The daemon owns its state
  // file: one left by a run as root is taken over, not a reason to stop the job.
  common::write_file_atomically(path, j.dump(2) + "\n",
                                {.new_file_mode = 0640, .owner_required = false});
}

std::optional<RunState> read_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  RunState s;
  try {
    const YAML::Node n = YAML::Load(text.str());
    if (!n["schema"] || n["schema"].as<std::string>() != kStateSchema)
      throw ConfigError(path, 0, 0, "schema",
                        fmt::format("not {}: written by another version?", kStateSchema));
    s.job = n["job"].as<std::string>();
    s.job_digest = detail::hex_digest(n["job_digest"].as<std::string>(), path, "job_digest",
                                      "damaged state file");
    s.cycles = n["cycles"].as<int>();
    s.cycle = n["cycle"].as<int>();
    s.operation = n["operation"].as<int>();
    s.part = n["part"].as<std::string>();
    const std::string phase = n["phase"].as<std::string>();
    if (const auto p = run_phase_from_string(phase)) {
      s.phase = *p;
    } else {
      s.phase = RunPhase::awaiting_operator;
      s.note = unknown_phase_note(phase);
    }
    if (n["note"] && s.note.empty()) s.note = n["note"].as<std::string>();
    if (n["ending"]) s.ending = n["ending"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, 0, 0, "", std::string("damaged state file: ") + e.what());
  } catch (const std::logic_error& e) {
    throw ConfigError(path, 0, 0, "job_digest", std::string("damaged state file: ") + e.what());
  }
  return s;
}

}  // namespace parapick::config
