// Record and replay: a recorded dry run replays with exactly its decisions; other settings, an
// injected fault and a damaged recording are reported, not hidden.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "drivers/record/recorder.hpp"
#include "drivers/record/replay.hpp"
#include "lib/config/config_error.hpp"
#include "tests/support/sim_run.hpp"

namespace parapick::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Recorded {
  explicit Recorded(const std::string& name, bool fault = false)
      : dir((fs::temp_directory_path() /
             ("parapick-record-" + name + "-" + std::to_string(::getpid())))
                .string()) {
    fs::remove_all(dir);
    // One frame per stop: what is recorded and replayed does not depend on how many, and the
    // shipped average over several makes every recording two to three times longer to make.
    std::string cell_text = text_of(source_path("config/cell.yaml"));
    const auto at = cell_text.find("frames_per_look: 3");
    if (at == std::string::npos)
      throw std::runtime_error("config/cell.yaml: no 'frames_per_look: 3' to change");
    cell_text.replace(at, 18, "frames_per_look: 1");
    const std::string job_text = text_of(source_path("config/jobs/demo.yaml"));
    cell = config::load_cell_text("cell.yaml", cell_text);
    job = config::load_job_text("job.yaml", job_text);
    SimRun sim(cell, job);
    if (fault)
      sim.robot.on_move([&sim](int n) {
        if (n == 12) sim.robot.fail_next_move(ports::RobotError::Kind::fault);
      });
    record::Recorder rec(dir, cell_text, job_text);
    record::RecordingRobot robot(sim.robot, rec);
    record::RecordingCamera camera(sim.camera, rec);
    record::RecordingSink sink(rec);
    cell::Sequencer s(sim.cell, job, robot, camera, sink, &sim.truth);
    report = s.run();
  }
  ~Recorded() { fs::remove_all(dir); }
  std::string dir;
  config::CellConfig cell;
  config::JobConfig job;
  cell::JobReport report;
};

TEST(Replay, ARecordedDryRunReplaysWithExactlyItsDecisions) {
  Recorded r("same");
  ASSERT_EQ(r.report.operations.size(), 3u);
  const auto rec = config::load_recording(r.dir);
  EXPECT_GT(rec.interactions.size(), 50u);
  EXPECT_GT(rec.events.size(), 20u);
  EXPECT_TRUE(fs::exists(fs::path(r.dir) / "frames" / "000001.png"));
  const auto rep = record::replay(rec, r.cell, r.job);
  EXPECT_TRUE(rep.identical()) << (rep.differences.empty() ? rep.diverged.value_or("")
                                                           : rep.differences.front().what);
  EXPECT_EQ(rep.replayed, rec.interactions.size());
  EXPECT_EQ(rep.events_same, rec.events.size());
  EXPECT_GT(rep.frames, 10u);
  EXPECT_GT(rep.moves, 20u);
}

TEST(Replay, OtherSettingsAreReportedWhereTheyDecideDifferently) {
  Recorded r("tight");
  config::CellConfig tight = r.cell;
  tight.alignment.lateral_tol_mm = 0.005;
  const auto rep = record::replay(config::load_recording(r.dir), tight, r.job);
  EXPECT_FALSE(rep.identical());
  ASSERT_FALSE(rep.differences.empty());
  EXPECT_THAT(rep.differences.front().recorded, HasSubstr("\"kind\":\"aligned\""));
  EXPECT_THAT(rep.differences.front().today, HasSubstr("\"kind\":\"step\""));
  ASSERT_TRUE(rep.diverged.has_value());
  EXPECT_THAT(*rep.diverged, HasSubstr("today's code asks for a frame, the recording has"));
}

TEST(Replay, ARecordedRobotFaultIsReplayedAsTheSameFault) {
  Recorded r("fault", true);
  ASSERT_TRUE(r.report.stopped);
  const auto rep = record::replay(config::load_recording(r.dir), r.cell, r.job);
  EXPECT_TRUE(rep.identical()) << rep.diverged.value_or("");
  bool saw_fault = false;
  for (const auto& e : config::load_recording(r.dir).events)
    saw_fault |= e.find("robot_fault") != std::string::npos;
  EXPECT_TRUE(saw_fault);
}

TEST(Replay, ADamagedRecordingIsNamedWithFileAndLine) {
  Recorded r("damaged");
  {
    std::ofstream out(fs::path(r.dir) / "interactions.jsonl", std::ios::app);
    out << "{\"call\":\"teleport\"}\n";
  }
  try {
    config::load_recording(r.dir);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("interactions.jsonl:"));
    EXPECT_THAT(e.what(),
                HasSubstr("call 'teleport' is not allowed: pose, move, gripper or frame"));
  }
  EXPECT_THROW(config::load_recording(r.dir + "-missing"), config::ConfigError);
  EXPECT_THROW(record::Recorder(r.dir, "", ""), std::runtime_error);  // never over an old recording
}

TEST(Replay, AFramePathThatLeavesTheRecordingIsRefused) {
  Recorded r("escape");
  const fs::path lines = fs::path(r.dir) / "interactions.jsonl";
  const std::string recorded = text_of(lines.string());
  for (const char* bad : {"../outside.png", "frames/../../outside.png", "/etc/passwd", "", "."}) {
    std::ofstream(lines) << recorded << "{\"call\":\"frame\",\"file\":\"" << bad << "\"}\n";
    try {
      config::load_recording(r.dir);
      ADD_FAILURE() << bad;
    } catch (const config::ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("interactions.jsonl:"));
      EXPECT_THAT(e.what(), HasSubstr("is not inside the recording directory")) << bad;
    }
  }
  std::ofstream(lines) << recorded << "{\"call\":\"frame\",\"file\":\"frames/./a/../b.png\"}\n";
  EXPECT_NO_THROW(config::load_recording(r.dir));
}

}  // namespace
}  // namespace parapick::testing
