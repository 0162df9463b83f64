#include "app/commands/cell_wiring.hpp"

#include <fmt/format.h>

#include "drivers/camera/recorded_camera.hpp"
#include "lib/cell/sim_cell.hpp"
#include "lib/common/address.hpp"
#include "lib/common/log.hpp"

namespace parapick::app {

namespace {
const parapick::log::Part wiring_log("config");  // lib/common/log.hpp
}  // namespace

config::CellConfig load_cell(const std::string& path) {
  config::CellConfig cell = config::load_cell_file(path);
  for (const auto& n : cell.notices) wiring_log->warn("{}", n);
  return cell;
}

std::string wiring_refusal(const config::CellConfig& cell, const std::string& cell_name,
                           bool dry_run, const std::string& camera) {
  const bool hiwin = cell.robot.driver == "hiwin";
  if (!dry_run && !hiwin)
    return fmt::format(
        "{}: robot.driver: fake is the simulated cell: add --dry-run, or set robot.driver: hiwin "
        "for the real arm",
        cell_name);
  if (dry_run && hiwin && !common::is_loopback_address(cell.hiwin.host))
    return fmt::format(
        "{}: hiwin.host is {}: a dry run with robot.driver: hiwin talks only to a fake controller "
        "on a loopback "
        "address (127.0.0.0/8, ::1 or localhost), never to a real arm",
        cell_name, cell.hiwin.host);
  if (dry_run && !camera.empty())
    return "--camera is for the real cell; a dry run renders its frames";
  return "";
}

CellWiring wire_cell(const config::CellConfig& cell, const config::JobConfig& job, bool dry_run,
                     const std::string& camera, const sim::SimWorld* same_sim_as,
                     std::shared_ptr<record::LastFrame> last_frame, ports::Metrics& metrics) {
  CellWiring w;
  if (dry_run) {
    w.world = cell::make_sim_world(cell, job, same_sim_as);
    w.fake_robot = std::make_unique<drivers::FakeRobot>(w.world, cell.sim.time_scale);
    w.sim_camera = std::make_unique<drivers::SimCamera>(w.world);
    w.truth = std::make_unique<drivers::SimTruth>(w.world);
    w.robot = w.fake_robot.get();
    w.camera = w.sim_camera.get();
  }
  if (cell.robot.driver == "hiwin") {
    w.hiwin_robot = std::make_unique<hiwin::HiwinRobot>(cell.hiwin, metrics);
    w.hiwin_robot->connect();
    w.robot = w.hiwin_robot.get();
    if (dry_run) {  // the simulated cell follows the pose the (fake) controller reports
      w.mirror = std::make_unique<drivers::MirrorRobot>(*w.hiwin_robot, w.world);
      w.mirror->sync();
      w.robot = w.mirror.get();
    }
  }
  if (dry_run && (!job.sim_robot_fault_moves.empty() || !job.sim_robot_error_moves.empty())) {
    w.rehearsal = std::make_unique<drivers::RehearsalRobot>(*w.robot, job.sim_robot_fault_moves,
                                                            job.sim_robot_error_moves);
    w.robot = w.rehearsal.get();
  }
  if (!dry_run) {
    config::CaptureConfig capture = cell.capture;
    if (!camera.empty()) capture.source = camera;
    w.real_camera = drivers::open_camera(capture);
    w.camera = w.real_camera.get();
  }
  if (last_frame) {
    w.tap = std::make_unique<record::SnapshotCamera>(*w.camera, std::move(last_frame));
    w.camera = w.tap.get();
  }
  return w;
}

}  // namespace parapick::app
