// Running a job against the simulated cell, for tests and benchmarks.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/fake/fake_robot.hpp"
#include "drivers/fake/sim_camera.hpp"
#include "drivers/fake/sim_truth.hpp"
#include "lib/cell/motion_guard.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/cell/sim_cell.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"

namespace parapick::testing {

/// Keeps every event, for assertions.
class CollectingSink final : public cell::EventSink {
 public:
  void emit(const cell::Event& e) noexcept override { events.push_back(e); }
  std::vector<cell::Event> events;
  int count(cell::EventKind kind, const std::string& outcome = "") const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind && (outcome.empty() || e.outcome == outcome);
    return n;
  }
};

/// A simulated cell wired to a sequencer, through the motion guard as in the daemon.
struct SimRun {
  SimRun(const config::CellConfig& c, const config::JobConfig& j)
      : cell(c),
        job(j),
        world(cell::make_sim_world(cell, job)),
        robot(world, 0.0),
        guard(&robot),
        camera(world),
        truth(world) {
    cell.robot.settle = std::chrono::milliseconds(0);
  }
  /// `setup` sees the sequencer before it runs (a checkpoint, a hook that stops it).
  cell::JobReport run(const std::function<void(cell::Sequencer&)>& setup = nullptr) {
    cell::Sequencer s(cell, job, guard, camera, sink, &truth);
    sequencer = &s;
    if (setup) setup(s);
    cell::JobReport r = s.run();
    sequencer = nullptr;
    return r;
  }
  config::CellConfig cell;
  config::JobConfig job;
  std::shared_ptr<sim::SimWorld> world;
  drivers::FakeRobot robot;
  cell::MotionGuard guard;
  cell::Sequencer* sequencer = nullptr;  ///< while run() runs
  drivers::SimCamera camera;
  drivers::SimTruth truth;
  CollectingSink sink;
};

// Appended piece by piece: with precompiled headers, GCC 12 reports `std::string(DIR) + "/"` as
// out of bounds (-Warray-bounds) once the source path is 15 characters or more, which broke CI.
inline std::string source_path(const std::string& relative) {
  std::string path = PARAPICK_SOURCE_DIR;
  path += '/';
  path += relative;
  return path;
}

}  // namespace parapick::testing
