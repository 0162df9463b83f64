// Running a job against the simulated cell, for tests and benchmarks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/fake/fake_robot.hpp"
#include "drivers/fake/sim_camera.hpp"
#include "drivers/fake/sim_truth.hpp"
#include "lib/cell/cell_file.hpp"
#include "lib/cell/job_file.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/cell/sim_cell.hpp"

namespace parapick::testing {

/// Keeps every event, for assertions.
class CollectingSink final : public cell::EventSink {
 public:
  void emit(const cell::Event& e) noexcept override { events.push_back(e); }
  std::vector<cell::Event> events;
  int count(const std::string& kind, const std::string& outcome = "") const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind && (outcome.empty() || e.outcome == outcome);
    return n;
  }
};

/// A simulated cell wired to a sequencer.
struct SimRun {
  SimRun(const cell::CellConfig& c, const cell::JobConfig& j)
      : cell(c), job(j), world(cell::make_sim_world(cell, job)), robot(world, 0.0), camera(world), truth(world) {
    cell.robot.settle = std::chrono::milliseconds(0);
  }
  cell::JobReport run() {
    cell::Sequencer s(cell, job, robot, camera, sink, &truth);
    return s.run();
  }
  cell::CellConfig cell;
  cell::JobConfig job;
  std::shared_ptr<sim::SimWorld> world;
  drivers::FakeRobot robot;
  drivers::SimCamera camera;
  drivers::SimTruth truth;
  CollectingSink sink;
};

inline std::string source_path(const std::string& relative) { return std::string(PARAPICK_SOURCE_DIR) + "/" + relative; }

}  // namespace parapick::testing
