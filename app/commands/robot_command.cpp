// parapick robot status|move|gripper|stop --cell CELL.yaml [--host H] [--port P] [--json]
// Day-one tools for an integrator on a HIWIN controller, through the cell file's hiwin: section.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <numeric>

#include "app/commands/abort_on_signal.hpp"
#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/hiwin/hiwin_robot.hpp"
#include "lib/common/json.hpp"
#include "lib/config/cell_file.hpp"

namespace parapick::app {

namespace {

struct RobotOptions {
  std::string cell;
  std::string host;
  int port = 0;
  bool json = false;
  std::vector<double> to;
  bool yes = false;
  double timeout_s = 30.0;
  std::string gripper;
};

common::Json pose_json(const geometry::XyzAbc& p) {
  auto j = common::Json::object();
  j.set("x_mm", p.x_mm)
      .set("y_mm", p.y_mm)
      .set("z_mm", p.z_mm)
      .set("a_deg", p.a_deg)
      .set("b_deg", p.b_deg)
      .set("c_deg", p.c_deg);
  return j;
}

std::string pose_text(const geometry::XyzAbc& p) {
  return fmt::format("X {:.3f}  Y {:.3f}  Z {:.3f} mm   A {:.3f}  B {:.3f}  C {:.3f} deg", p.x_mm,
                     p.y_mm, p.z_mm, p.a_deg, p.b_deg, p.c_deg);
}

int status(hiwin::HiwinRobot& robot, const RobotOptions& opt) {
  robot.connect(false);
  const auto pose = robot.xyzabc();
  const auto joints = robot.joints_deg();
  const int state = robot.motion_state();
  // Link latency: the median of a few one-register reads.
  std::vector<double> rtt;
  for (int i = 0; i < 9; ++i) {
    robot.motion_state();
    rtt.push_back(std::chrono::duration<double, std::milli>(robot.link_latency()).count());
  }
  std::nth_element(rtt.begin(), rtt.begin() + 4, rtt.end());
  const double latency_ms = rtt[4];
  const std::string state_name = hiwin::motion_state_name(state, robot.map().motion_idle);
  const std::string unsupported = "not supported by this register map";
  if (opt.json) {
    auto j = common::Json::object();
    auto js = common::Json::array();
    for (double v : joints) js.push(v);
    j.set("controller", fmt::format("{}:{}", robot.map().host, robot.map().port));
    j.set("pose", pose_json(pose))
        .set("joints_deg", js)
        .set("motion_state", state)
        .set("motion_state_name", state_name);
    j.set("idle", state == robot.map().motion_idle).set("link_latency_ms", latency_ms);
    j.set("servo", unsupported).set("alarms", unsupported).set("speed_override", unsupported);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("controller   {}:{} (unit id {})\n", robot.map().host,
                             robot.map().port, robot.map().unit_id)
              << fmt::format("pose         {}\n", pose_text(pose))
              << fmt::format("joints       {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} deg\n",
                             joints[0], joints[1], joints[2], joints[3], joints[4], joints[5])
              << fmt::format("motion       {} ({})\n", state, state_name)
              << fmt::format("link         {:.3f} ms round trip (median of 9)\n", latency_ms)
              << fmt::format("servo, alarms, speed override: {}\n", unsupported);
  }
  return kExitOk;
}

int move(hiwin::HiwinRobot& robot, const config::CellConfig& cell, const RobotOptions& opt) {
  const geometry::XyzAbc target{opt.to[0], opt.to[1], opt.to[2], opt.to[3], opt.to[4], opt.to[5]};
  const Eigen::Vector3d p(target.x_mm, target.y_mm, target.z_mm);
  if (!cell.limits.in_workspace(p)) {
    const auto& lo = cell.limits.workspace_min_mm;
    const auto& hi = cell.limits.workspace_max_mm;
    std::cerr << fmt::format(
        "parapick robot move: {}, {}, {} mm is outside the workspace box of {} "
        "(limits.workspace_mm: min [{}, {}, {}], max "
        "[{}, {}, {}]); not moving\n",
        p.x(), p.y(), p.z(), opt.cell, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
    return kExitBadInput;
  }
  if (!opt.yes) {
    std::cerr << fmt::format(
        "parapick robot move: this moves the arm to {} at velocity {} %. Clear the cell, keep the "
        "E-stop "
        "at hand, and repeat with --yes\n",
        pose_text(target), robot.map().ptp_velocity);
    return kExitBadInput;
  }
  // Ctrl-C (or SIGTERM) during the move: STOP, the move fails "stopped on request", exit 3.
  AbortOnSignal signals;
  robot.connect(true);
  signals.on_signal(
      [&robot](int) { robot.stop(); });  // sticky: a signal before this refuses the move
  robot.move_ptp(geometry::pose_from_xyzabc(target),
                 std::chrono::milliseconds(static_cast<long long>(opt.timeout_s * 1000)));
  signals.on_signal(nullptr);
  const auto reached = robot.xyzabc();
  if (opt.json) {
    auto j = common::Json::object();
    j.set("moved", true).set("pose", pose_json(reached));
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "reached      " << pose_text(reached) << "\n";
  }
  return kExitOk;
}

int gripper(hiwin::HiwinRobot& robot, const RobotOptions& opt) {
  const bool close = opt.gripper == "close";
  robot.connect(false);
  robot.set_gripper(close, std::chrono::seconds(10));
  if (opt.json) {
    auto j = common::Json::object();
    j.set("gripper", opt.gripper).set("do", robot.map().gripper_do);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("gripper {} (DO{} {})\n", close ? "closed" : "open",
                             robot.map().gripper_do,
                             close == robot.map().gripper_closed_when_on ? "on" : "off");
  }
  return kExitOk;
}

int stop(hiwin::HiwinRobot& robot, const RobotOptions& opt) {
  robot.connect(false);
  robot.stop();
  const int state = robot.motion_state();
  if (robot.stops_sent() == 0)
    throw ports::RobotError(ports::RobotError::Kind::link_lost, "STOP could not be sent");
  if (opt.json) {
    auto j = common::Json::object();
    j.set("stop_sent", true).set("motion_state", state);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("STOP sent; motion state {} ({})\n", state,
                             hiwin::motion_state_name(state, robot.map().motion_idle));
  }
  return kExitOk;
}

int run_robot(const std::string& action, const RobotOptions& opt) {
  return guard_command("parapick robot " + action, Blame::robot, [&] {
    config::CellConfig cell = load_cell(opt.cell);
    if (!opt.host.empty()) cell.hiwin.host = opt.host;
    if (opt.port != 0) cell.hiwin.port = static_cast<std::uint16_t>(opt.port);
    hiwin::HiwinRobot robot(cell.hiwin);
    if (action == "status") return status(robot, opt);
    if (action == "move") return move(robot, cell, opt);
    if (action == "gripper") return gripper(robot, opt);
    return stop(robot, opt);
  });
}

}  // namespace

void add_robot_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RobotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "robot",
      "Talk to the HIWIN controller of the cell file's hiwin: section (Modbus TCP): status, one "
      "move, the gripper, STOP.\n"
      "Exit status: 0 done, 2 bad input or refused by a check, 3 the controller could not be "
      "reached or refused.\n"
      "Examples: parapick robot status --cell config/cell.fake-hiwin.yaml --json\n"
      "          parapick robot move --cell cell.yaml --to 450,0,400,180,0,90 --yes");
  cmd->require_subcommand(1);
  auto common_options = [opt](CLI::App* sub) {
    sub->add_option(
           "--cell", opt->cell,
           "Cell file (YAML) whose hiwin: section names the controller and its register map")
        ->required();
    sub->add_option("--host", opt->host, "Controller address, overriding hiwin.host");
    sub->add_option("--port", opt->port, "Controller port, overriding hiwin.port")
        ->check(CLI::Range(1, 65535));
    sub->add_flag("--json", opt->json, "Print JSON");
  };
  CLI::App* st =
      cmd->add_subcommand("status", "Pose, joints, motion state and link latency (moves nothing)");
  common_options(st);
  st->callback([opt, &exit_code] { exit_code = run_robot("status", *opt); });

  CLI::App* mv = cmd->add_subcommand(
      "move", "One PTP move of the tool; checks the workspace box; needs --yes");
  common_options(mv);
  mv->add_option("--to", opt->to, "Target X,Y,Z,A,B,C of the tool in the active base (mm, degrees)")
      ->required()
      ->delimiter(',')
      ->expected(6);
  mv->add_flag("--yes", opt->yes, "Confirm that the cell is clear and the arm may move");
  mv->add_option("--timeout-s", opt->timeout_s, "Longest the move may take")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  mv->callback([opt, &exit_code] { exit_code = run_robot("move", *opt); });

  CLI::App* gr =
      cmd->add_subcommand("gripper", "Open or close the gripper (its digital output only)");
  common_options(gr);
  gr->add_option("state", opt->gripper, "open or close")
      ->required()
      ->check(CLI::IsMember({"open", "close"}));
  gr->callback([opt, &exit_code] { exit_code = run_robot("gripper", *opt); });

  CLI::App* sp = cmd->add_subcommand("stop", "Send STOP (mailbox command 6) now");
  common_options(sp);
  sp->callback([opt, &exit_code] { exit_code = run_robot("stop", *opt); });
}

}  // namespace parapick::app
