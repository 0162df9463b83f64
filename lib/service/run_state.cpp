#include "lib/service/run_state.hpp"

#include <fmt/format.h>

namespace parapick::service {

using config::RunPhase;
using config::RunState;

ResumePlan next_after(const RunState& s, std::size_t ops) {
  ResumePlan p{ResumePlan::Kind::resume, s.cycle, s.operation + 1, ""};
  if (static_cast<std::size_t>(p.operation) >= ops) {
    p.operation = 0;
    ++p.cycle;
  }
  if (p.cycle >= s.cycles) p.kind = ResumePlan::Kind::fresh;  // that was the last operation
  return p;
}

bool is_terminal_phase(RunPhase phase) {
  switch (phase) {
    case RunPhase::idle:
    case RunPhase::done:
    case RunPhase::stopped:
    case RunPhase::aborted:
    case RunPhase::failed:
      return true;
    case RunPhase::started:
    case RunPhase::holding:
    case RunPhase::placed:
    case RunPhase::awaiting_operator:
      return false;
  }
  return false;
}

ResumePlan plan_resume(const RunState& s, std::uint64_t job_digest, std::size_t ops) {
  ResumePlan fresh;
  using P = RunPhase;
  if (s.phase == P::idle || s.phase == P::done) return fresh;
  if (is_terminal_phase(s.phase)) {
    // Ended, not crashed: nothing is held; where to go on is written down. Another job starts
    // afresh.
    if (s.job_digest != job_digest || s.cycle >= s.cycles ||
        static_cast<std::size_t>(s.operation) >= ops)
      return fresh;
    return {ResumePlan::Kind::resume, s.cycle, s.operation, "", false};
  }
  if (s.phase == P::holding || s.phase == P::awaiting_operator) {
    ResumePlan p{ResumePlan::Kind::ask_operator, s.cycle, s.operation,
                 s.phase == P::awaiting_operator && !s.note.empty()
                     ? s.note
                     : fmt::format("the gripper may hold part '{}' (cycle {}, operation {}): the "
                                   "daemon stopped between picking "
                                   "and placing it. Look, then answer: `parapick ctl ack retry` "
                                   "(gripper empty, part back at "
                                   "its pick place: redo the operation) or `parapick ctl ack skip` "
                                   "(part taken out by hand: go "
                                   "on with the next operation)",
                                   s.part, s.cycle, s.operation)};
    return p;
  }
  if (s.job_digest != job_digest) {
    return {ResumePlan::Kind::ask_operator, s.cycle, s.operation,
            fmt::format("the job file changed since the interrupted run (stopped at cycle {}, "
                        "operation {}, phase {}): answer "
                        "`parapick ctl ack skip` to start it afresh",
                        s.cycle, s.operation, to_string(s.phase))};
  }
  const bool crashed =
      s.ending.empty();  // not while an operator's stop, abort or pause was under way
  if (s.phase == P::started)
    return {ResumePlan::Kind::resume, s.cycle, s.operation, "", crashed};  // nothing was picked yet
  if (s.phase == P::placed) {
    ResumePlan p = next_after(s, ops);
    p.after_crash = crashed && p.kind == ResumePlan::Kind::resume;
    return p;
  }
  return {ResumePlan::Kind::ask_operator, s.cycle, s.operation,
          config::unknown_phase_note(to_string(s.phase))};
}

std::optional<ResumePlan> plan_after_ack(const RunState& s, const std::string& decision,
                                         std::uint64_t job_digest, std::size_t ops) {
  if (s.job_digest != job_digest)
    return decision == "skip" ? std::optional<ResumePlan>(ResumePlan{}) : std::nullopt;
  if (decision == "retry") return ResumePlan{ResumePlan::Kind::resume, s.cycle, s.operation, ""};
  if (decision == "skip") return next_after(s, ops);
  return std::nullopt;
}

}  // namespace parapick::service
