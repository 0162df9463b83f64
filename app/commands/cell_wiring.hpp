// Connecting the robot and the camera a command runs with: the simulated cell for dry runs (the
// in-process fake robot, or the HIWIN driver against a fake controller on loopback that the
// simulation follows), or the real cell (the HIWIN driver and the capture: camera).
#pragma once

#include <memory>
#include <string>

#include "drivers/fake/fake_robot.hpp"
#include "drivers/fake/mirror_robot.hpp"
#include "drivers/fake/rehearsal_robot.hpp"
#include "drivers/fake/sim_camera.hpp"
#include "drivers/fake/sim_truth.hpp"
#include "drivers/hiwin/hiwin_robot.hpp"
#include "drivers/record/snapshot.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"

namespace parapick::app {

/// config::load_cell_file, with each of its notices (a former setting the file still gives) logged
/// as a warning that names the file, line and key. Throws what load_cell_file throws.
config::CellConfig load_cell(const std::string& path);

struct CellWiring {
  std::shared_ptr<sim::SimWorld> world;  ///< dry runs only
  std::unique_ptr<drivers::FakeRobot> fake_robot;
  std::unique_ptr<hiwin::HiwinRobot> hiwin_robot;
  std::unique_ptr<drivers::MirrorRobot> mirror;
  std::unique_ptr<drivers::RehearsalRobot> rehearsal;  ///< dry runs with rehearsed robot failures
  std::unique_ptr<drivers::SimCamera> sim_camera;
  std::unique_ptr<ports::Camera> real_camera;
  std::unique_ptr<drivers::SimTruth> truth;     ///< dry runs only
  std::unique_ptr<record::SnapshotCamera> tap;  ///< keeps the newest frame for failure snapshots
  ports::Robot* robot = nullptr;
  ports::Camera* camera = nullptr;
};

/// Checks what may run (a dry run talks only to a controller whose hiwin.host is a loopback
/// address, common::is_loopback_address; a real run needs robot.driver: hiwin) and returns the
/// reason it may not, or "" when it may. Pure.
std::string wiring_refusal(const config::CellConfig& cell, const std::string& cell_name,
                           bool dry_run, const std::string& camera);

/// Connects everything (robot first: it is checked idle; then the camera), before anything
/// moves. Throws ports::RobotError or ports::CameraError. `same_sim_as`: a dry run's world of
/// this same cell whose renderer to share (see make_sim_world). `last_frame`: where the camera
/// leaves each frame it delivers, for failure snapshots. `metrics`: the robot link's figures (the
/// HIWIN driver's); it must outlive the wiring.
CellWiring wire_cell(const config::CellConfig& cell, const config::JobConfig& job, bool dry_run,
                     const std::string& camera, const sim::SimWorld* same_sim_as = nullptr,
                     std::shared_ptr<record::LastFrame> last_frame = nullptr,
                     ports::Metrics& metrics = ports::no_metrics());

}  // namespace parapick::app
