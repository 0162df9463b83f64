// The daemon's decisions, without the daemon: what a restart does with the state it finds, what an
// operator's answer does, which control lines are requests, and when the watchdog is withheld.
// tests/daemon/serve_test.py drives the same paths through a real `parapick serve`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lib/config/config_error.hpp"
#include "lib/config/state_file.hpp"
#include "lib/service/control_request.hpp"
#include "lib/service/health.hpp"
#include "lib/service/run_state.hpp"
#include "tests/support/vocabulary_checks.hpp"

namespace parapick::service {
namespace {

using namespace std::chrono_literals;
using config::kRunPhases;
using config::read_state;
using config::run_phase_from_string;
using config::RunPhase;
using config::RunState;
using config::write_state;
using ::testing::HasSubstr;

RunState at(int cycle, int operation, RunPhase phase, int cycles = 2) {
  RunState s;
  s.job = "demo.yaml";
  s.job_digest = 42;
  s.cycles = cycles;
  s.cycle = cycle;
  s.operation = operation;
  s.part = "red_block";
  s.phase = phase;
  return s;
}

TEST(ResumePlan, StartedResumesTheSameOperationPlacedTheNextHoldingAsks) {
  auto p = plan_resume(at(1, 2, RunPhase::started), 42, 3);
  EXPECT_EQ(p.kind, ResumePlan::Kind::resume);
  EXPECT_EQ(p.cycle, 1);
  EXPECT_EQ(p.operation, 2);
  p = plan_resume(at(0, 2, RunPhase::placed), 42, 3);  // the cycle's last operation: the next cycle
  EXPECT_EQ(p.kind, ResumePlan::Kind::resume);
  EXPECT_EQ(p.cycle, 1);
  EXPECT_EQ(p.operation, 0);
  EXPECT_EQ(plan_resume(at(1, 2, RunPhase::placed), 42, 3).kind,
            ResumePlan::Kind::fresh);  // that was the job's last
  p = plan_resume(at(0, 1, RunPhase::holding), 42, 3);
  EXPECT_EQ(p.kind, ResumePlan::Kind::ask_operator);
  EXPECT_THAT(p.reason, HasSubstr("may hold part 'red_block'"));
  EXPECT_THAT(p.reason, HasSubstr("ack retry"));
  EXPECT_EQ(plan_resume(at(0, 0, RunPhase::done), 42, 3).kind, ResumePlan::Kind::fresh);
  EXPECT_EQ(plan_resume(at(0, 0, RunPhase::idle), 42, 3).kind, ResumePlan::Kind::fresh);
}

TEST(ResumePlan, AnEndedJobIsNeverTakenForACrash) {
  // A crash while running: the only plan that an automatic resume may ever follow.
  EXPECT_TRUE(plan_resume(at(1, 2, RunPhase::started), 42, 3).after_crash);
  EXPECT_TRUE(plan_resume(at(0, 1, RunPhase::placed), 42, 3).after_crash);
  // Stopped, aborted, failed: resume where the daemon wrote, by an operator's start only.
  for (const RunPhase phase : {RunPhase::stopped, RunPhase::aborted, RunPhase::failed}) {
    const auto p = plan_resume(at(1, 2, phase), 42, 3);
    EXPECT_EQ(p.kind, ResumePlan::Kind::resume) << to_string(phase);
    EXPECT_EQ(p.cycle, 1) << to_string(phase);
    EXPECT_EQ(p.operation, 2) << to_string(phase);
    EXPECT_FALSE(p.after_crash) << to_string(phase);
    EXPECT_TRUE(is_terminal_phase(phase));
    EXPECT_EQ(plan_resume(at(1, 2, phase), 7, 3).kind, ResumePlan::Kind::fresh)
        << to_string(phase);  // another job: afresh
    EXPECT_EQ(plan_resume(at(2, 0, phase), 42, 3).kind, ResumePlan::Kind::fresh)
        << to_string(phase);  // nothing left
  }
  EXPECT_FALSE(is_terminal_phase(RunPhase::started));
  EXPECT_FALSE(is_terminal_phase(RunPhase::holding));
}

TEST(StateFile, AWriteThatCannotBeMadeThrowsNamingThePath) {
  const std::string path = ::testing::TempDir() + "/parapick-state-missing-dir/nope/state.json";
  try {
    write_state(path, at(0, 0, RunPhase::started));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

TEST(ResumePlan, AChangedJobIsNeverResumedAndAHeldPartIsAskedAboutEvenThen) {
  auto p = plan_resume(at(0, 1, RunPhase::started), 7, 3);
  EXPECT_EQ(p.kind, ResumePlan::Kind::ask_operator);
  EXPECT_THAT(p.reason, HasSubstr("job file changed"));
  EXPECT_EQ(plan_resume(at(0, 1, RunPhase::holding), 7, 3).kind, ResumePlan::Kind::ask_operator);
}

TEST(OperatorDecision, RetryRedoesSkipGoesOnAndAChangedJobOnlySkips) {
  const RunState held = at(0, 2, RunPhase::awaiting_operator);
  auto p = plan_after_ack(held, "retry", 42, 3);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->operation, 2);
  p = plan_after_ack(held, "skip", 42, 3);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->cycle, 1);
  EXPECT_EQ(p->operation, 0);
  EXPECT_FALSE(plan_after_ack(held, "retry", 7, 3));
  p = plan_after_ack(held, "skip", 7, 3);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, ResumePlan::Kind::fresh);
  EXPECT_FALSE(plan_after_ack(held, "maybe", 42, 3));
}

TEST(StateFile, RoundTripsAndADamagedFileNamesItself) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("parapick-state-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "state.json").string();
  EXPECT_FALSE(read_state(path));
  RunState s = at(1, 2, RunPhase::holding);
  s.job_digest = 0xfeedfacecafebeefull;
  config::write_state(path, s);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);  // no temporary
  const auto back = config::read_state(path);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->job_digest, s.job_digest);
  EXPECT_EQ(back->cycle, 1);
  EXPECT_EQ(back->phase, RunPhase::holding);
  // A phase this version does not write: the operator is asked, as for a part maybe held.
  std::ofstream(path)
      << R"({"schema": "parapick.state/1", "job": "demo.yaml", "job_digest": "000000000000002a",
    "cycles": 2, "cycle": 0, "operation": 1, "part": "red_block", "phase": "sideways"})";
  const auto odd = read_state(path);
  ASSERT_TRUE(odd);
  EXPECT_EQ(odd->phase, RunPhase::awaiting_operator);
  const auto plan = plan_resume(*odd, 42, 3);
  EXPECT_EQ(plan.kind, ResumePlan::Kind::ask_operator);
  EXPECT_THAT(plan.reason, HasSubstr("unknown phase 'sideways' in the state file"));
  // A digest that is not one: the state file is damaged (it is not the digest of "2a").
  std::ofstream(path) << R"({"schema": "parapick.state/1", "job": "demo.yaml", "job_digest": "2azz",
    "cycles": 2, "cycle": 0, "operation": 1, "part": "red_block", "phase": "holding"})";
  try {
    config::read_state(path);
    FAIL() << "a job digest of '2azz' was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("job_digest"));
    EXPECT_THAT(e.what(), HasSubstr("damaged state file: '2azz' is not a digest"));
  }
  std::ofstream(path) << "{\"schema\": \"parapick.state/1\", \"job\": ";
  try {
    config::read_state(path);
    FAIL() << "a truncated state file was read";
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("damaged state file"));
  }
  std::filesystem::remove_all(dir);
}

TEST(ControlRequest, EveryCommandParsesAndGarbageIsASentence) {
  auto r = parse_control_request(R"({"cmd": "start", "cycles": 3})");
  ASSERT_TRUE(std::holds_alternative<ControlRequest>(r));
  EXPECT_EQ(std::get<ControlRequest>(r).cycles, 3);
  r = parse_control_request(R"({"cmd": "load", "job": "/etc/parapick/jobs/a.yaml"})");
  ASSERT_TRUE(std::holds_alternative<ControlRequest>(r));
  EXPECT_EQ(std::get<ControlRequest>(r).job, "/etc/parapick/jobs/a.yaml");
  for (const char* ok :
       {R"({"cmd":"status"})", R"({"cmd":"pause"})", R"({"cmd":"resume"})", R"({"cmd":"stop"})",
        R"({"cmd":"abort"})", R"({"cmd":"ack","decision":"skip"})"})
    EXPECT_TRUE(std::holds_alternative<ControlRequest>(parse_control_request(ok))) << ok;
  for (const char* bad :
       {"", "hello", "[1,2]", R"({"cmd": "dance"})", R"({"cmd": "load"})",
        R"({"cmd": "ack", "decision": "maybe"})", R"({"cmd": "start", "cycles": -1})",
        R"({"cmd": 5})", "{\"cmd\": \"status\""})
    EXPECT_TRUE(std::holds_alternative<std::string>(parse_control_request(bad))) << bad;
}

TEST(ControlRequest, OnlyStrictJsonWithTheKeysOfItsCommand) {
  EXPECT_EQ(std::get<ControlRequest>(parse_control_request(R"({"cmd":"reset"})")).cmd,
            ControlCommand::reset);
  const std::pair<const char*, const char*> corpus[] = {
      {"cmd: status", "not JSON"},                           // YAML was accepted
      {R"({"cmd": "start", "cycles": 0x10})", "not JSON"},   // and so were hex numbers (16 cycles)
      {R"({"cmd":"status","cmd":"abort"})", "given twice"},  // the first one won
      {R"({"cmd":"status","force":true})", "takes no key \"force\""},
      {R"({"cmd":"load","job":"a.yaml","cycles":3})",
       "load takes no key \"cycles\" (it takes: job)"},
      {R"({"cmd":"start","cycles":2.5})", "not allowed"},
      {R"({"cmd":"start","cycles":1e3})", "not allowed"},
      {R"({"cmd":"start","cycles":"3"})", "whole number"},
      {R"({"cmd":"start","cycles":1000001})", "not allowed"},
      {R"({"cmd":"load","job":5})", "a string"},
      {R"({"cmd":["status"]})", "must be a string"},
      {R"({"cmd":"status"} {"cmd":"abort"})", "not JSON"},
      {"{'cmd':'status'}", "not JSON"},
  };
  for (const auto& [line, why] : corpus) {
    const auto r = parse_control_request(line);
    ASSERT_TRUE(std::holds_alternative<std::string>(r)) << line;
    EXPECT_THAT(std::get<std::string>(r), HasSubstr(why)) << line;
  }
}

TEST(Health, EachFaultWithholdsTheWatchdogAndSaysWhich) {
  HealthInputs in;
  in.job_running = true;
  in.sequencer_quiet = 2s;
  in.sequencer_limit = 30s;
  in.camera_frame_age = 40ms;
  in.camera_limit = 1s;
  EXPECT_TRUE(health_verdict(in).healthy());
  EXPECT_EQ(health_verdict(in).reason, "");
  in.sequencer_quiet = 31s;
  EXPECT_EQ(health_verdict(in).problem, HealthProblem::sequencer_quiet);
  EXPECT_THAT(health_verdict(in).reason, HasSubstr("sequencer has said nothing for 31 s"));
  in.job_running = false;  // idle: silence is expected
  EXPECT_TRUE(health_verdict(in).healthy());
  in.camera_frame_age = 1500ms;
  EXPECT_EQ(health_verdict(in).problem, HealthProblem::camera_stale);
  EXPECT_THAT(health_verdict(in).reason, HasSubstr("newest frame is 1500 ms old"));
  in.camera_frame_age.reset();  // a source that renders on request cannot be stale
  EXPECT_TRUE(health_verdict(in).healthy());
  in.robot_link_error = "no answer within 500 ms";
  EXPECT_EQ(health_verdict(in).problem, HealthProblem::robot_link);
  EXPECT_THAT(health_verdict(in).reason, HasSubstr("robot link: no answer"));
}

TEST(Health, AStaleFrameIsTenFramePeriodsAndTheLatencyButNeverUnderASecond) {
  config::CaptureConfig c;
  c.fps = 30;
  c.latency = 100ms;
  EXPECT_EQ(stale_frame_limit(c), std::chrono::steady_clock::duration(1s));
  c.fps = 5;
  EXPECT_EQ(std::chrono::duration_cast<std::chrono::milliseconds>(stale_frame_limit(c)).count(),
            2100);
}

TEST(Vocabulary, RunPhasesAndControlCommandsAreTheirWireStringsAndUnknownOnesAreNone) {
  using P = RunPhase;
  testing::expect_wire_strings(kRunPhases,
                               {{P::started, "started"},
                                {P::holding, "holding"},
                                {P::placed, "placed"},
                                {P::idle, "idle"},
                                {P::done, "done"},
                                {P::stopped, "stopped"},
                                {P::aborted, "aborted"},
                                {P::failed, "failed"},
                                {P::awaiting_operator, "awaiting_operator"}},
                               run_phase_from_string);
  using C = ControlCommand;
  testing::expect_wire_strings(kControlCommands,
                               {{C::status, "status"},
                                {C::load, "load"},
                                {C::start, "start"},
                                {C::pause, "pause"},
                                {C::resume, "resume"},
                                {C::stop, "stop"},
                                {C::abort, "abort"},
                                {C::reset, "reset"},
                                {C::ack, "ack"}},
                               control_command_from_string);
  // A client's unknown command gets the answer it always got.
  EXPECT_EQ(std::get<std::string>(parse_control_request(R"({"cmd": "dance"})")),
            "unknown cmd 'dance': status, load, start, pause, resume, stop, abort, reset, ack");
}

}  // namespace
}  // namespace parapick::service
