#include "lib/cell/run_state.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lib/cell/config_error.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/common/time.hpp"

namespace parapick::cell {

ResumePlan next_after(const RunState& s, std::size_t ops) {
  ResumePlan p{ResumePlan::Kind::resume, s.cycle, s.operation + 1, ""};
  if (static_cast<std::size_t>(p.operation) >= ops) {
    p.operation = 0;
    ++p.cycle;
  }
  if (p.cycle >= s.cycles) p.kind = ResumePlan::Kind::fresh;  // that was the last operation
  return p;
}

namespace {

std::string unknown_phase_note(std::string_view phase) {
  return fmt::format("unknown phase '{}' in the state file: answer `parapick ctl ack skip` to go on", phase);
}

}  // namespace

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
  j.set("schema", kStateSchema).set("job", s.job).set("job_digest", fmt::format("{:016x}", s.job_digest));
  j.set("cycles", s.cycles).set("cycle", s.cycle).set("operation", s.operation).set("part", s.part);
  j.set("phase", std::string(to_string(s.phase)));
  if (!s.note.empty()) j.set("note", s.note);
  if (!s.ending.empty()) j.set("ending", s.ending);
  j.set("updated", common::iso_utc_s(common::utc_ms(std::chrono::system_clock::now())));
  // 0640: the service group may read where a job stands; nobody else. The daemon owns its state
  // file: one left by a run as root is taken over, not a reason to stop the job.
  common::write_file_atomically(path, j.dump(2) + "\n", {.new_file_mode = 0640, .owner_required = false});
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
      throw ConfigError(path, 0, 0, "schema", fmt::format("not {}: written by another version?", kStateSchema));
    s.job = n["job"].as<std::string>();
    s.job_digest = std::stoull(n["job_digest"].as<std::string>(), nullptr, 16);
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

bool is_terminal_phase(RunPhase phase) {
  switch (phase) {
    case RunPhase::idle:
    case RunPhase::done:
    case RunPhase::stopped:
    case RunPhase::aborted:
    case RunPhase::failed: return true;
    case RunPhase::started:
    case RunPhase::holding:
    case RunPhase::placed:
    case RunPhase::awaiting_operator: return false;
  }
  return false;
}

ResumePlan plan_resume(const RunState& s, std::uint64_t job_digest, std::size_t ops) {
  ResumePlan fresh;
  using P = RunPhase;
  if (s.phase == P::idle || s.phase == P::done) return fresh;
  if (is_terminal_phase(s.phase)) {
    // Ended, not crashed: nothing is held; where to go on is written down. Another job starts afresh.
    if (s.job_digest != job_digest || s.cycle >= s.cycles || static_cast<std::size_t>(s.operation) >= ops) return fresh;
    return {ResumePlan::Kind::resume, s.cycle, s.operation, "", false};
  }
  if (s.phase == P::holding || s.phase == P::awaiting_operator) {
    ResumePlan p{ResumePlan::Kind::ask_operator, s.cycle, s.operation,
                 s.phase == P::awaiting_operator && !s.note.empty()
                     ? s.note
                     : fmt::format("the gripper may hold part '{}' (cycle {}, operation {}): the daemon stopped between picking "
                                   "and placing it. Look, then answer: `parapick ctl ack retry` (gripper empty, part back at "
                                   "its pick place: redo the operation) or `parapick ctl ack skip` (part taken out by hand: go "
                                   "on with the next operation)",
                                   s.part, s.cycle, s.operation)};
    return p;
  }
  if (s.job_digest != job_digest) {
    return {ResumePlan::Kind::ask_operator, s.cycle, s.operation,
            fmt::format("the job file changed since the interrupted run (stopped at cycle {}, operation {}, phase {}): answer "
                        "`parapick ctl ack skip` to start it afresh",
                        s.cycle, s.operation, to_string(s.phase))};
  }
  const bool crashed = s.ending.empty();  // not while an operator's stop, abort or pause was under way
  if (s.phase == P::started) return {ResumePlan::Kind::resume, s.cycle, s.operation, "", crashed};  // nothing was picked yet
  if (s.phase == P::placed) {
    ResumePlan p = next_after(s, ops);
    p.after_crash = crashed && p.kind == ResumePlan::Kind::resume;
    return p;
  }
  return {ResumePlan::Kind::ask_operator, s.cycle, s.operation, unknown_phase_note(to_string(s.phase))};
}

std::optional<ResumePlan> plan_after_ack(const RunState& s, const std::string& decision, std::uint64_t job_digest,
                                         std::size_t ops) {
  if (s.job_digest != job_digest) return decision == "skip" ? std::optional<ResumePlan>(ResumePlan{}) : std::nullopt;
  if (decision == "retry") return ResumePlan{ResumePlan::Kind::resume, s.cycle, s.operation, ""};
  if (decision == "skip") return next_after(s, ops);
  return std::nullopt;
}

}  // namespace parapick::cell
