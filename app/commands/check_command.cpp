// parapick check --cell CELL.yaml [--dry-run | --camera SOURCE] [--store] [--json]
// Views the reference marker of the cell file's check: section from its view pose and compares
// its pose with the stored observation: has the calibration drifted?
#include <fmt/format.h>

#include <iostream>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "lib/cell/calibration_check.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/config/cell_file_edit.hpp"

namespace parapick::app {

namespace {

struct CheckOptions {
  std::string cell;
  bool dry_run = false;
  std::string camera;
  bool store = false;
  bool json = false;
};

int run_check_command(const CheckOptions& opt) {
  return guard_command("parapick check", Blame::robot_and_camera, [&] {
    config::CellConfig cell = load_cell(opt.cell);
    if (!cell.check) {
      std::cerr << fmt::format(
          "parapick check: {}: no check: section (a reference marker and the pose to view it from; "
          "see the "
          "README)\n",
          opt.cell);
      return kExitBadInput;
    }
    if (opt.dry_run && !cell.sim.reference_marker_at) {
      std::cerr << fmt::format(
          "parapick check: {}: sim.reference_marker_at: missing: a dry run needs to know where the "
          "simulated reference marker lies\n",
          opt.cell);
      return kExitBadInput;
    }
    if (const std::string why = wiring_refusal(cell, opt.cell, opt.dry_run, opt.camera);
        !why.empty()) {
      std::cerr << "parapick check: " << why << "\n";
      return kExitBadInput;
    }
    const auto& p = cell.check->view_pose.translation();
    if (!cell.limits.in_workspace(p)) {
      std::cerr << fmt::format(
          "parapick check: {}: check.view_pose [{:.1f}, {:.1f}, {:.1f}] mm is outside "
          "limits.workspace_mm\n",
          opt.cell, p.x(), p.y(), p.z());
      return kExitBadInput;
    }
    if (opt.dry_run) cell.robot.settle = std::chrono::milliseconds(0);
    config::JobConfig nothing;
    nothing.source = "(check)";
    CellWiring w = wire_cell(cell, nothing, opt.dry_run, opt.camera);
    const cell::CheckResult r = cell::run_check(cell, *cell.check, *w.robot, *w.camera);
    const bool seen = r.off_mm.has_value() || r.detail.rfind("no stored", 0) == 0;
    if (opt.store && seen) {
      common::write_file_atomically(
          opt.cell, config::with_check_observation(opt.cell, common::read_file(opt.cell),
                                                   r.observed_cam_T_marker));
    }
    if (opt.json) {
      common::Json j = common::Json::object();
      j.set("found", seen).set("within_tolerance", r.within).set("detail", r.detail);
      if (r.off_mm) j.set("off_mm", *r.off_mm).set("off_deg", *r.off_deg);
      const auto& t = r.observed_cam_T_marker.translation();
      if (seen) j.set("observed_t_mm", common::Json::array({t.x(), t.y(), t.z()}));
      j.set("tolerance_mm", cell.check->tolerance_mm)
          .set("tolerance_deg", cell.check->tolerance_deg)
          .set("stored", opt.store && seen);
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << r.detail << "\n";
      if (opt.store && seen)
        std::cout << "stored this observation in " << opt.cell
                  << " (check.expected_cam_T_marker)\n";
    }
    if (!seen) return kExitNotFound;
    if (opt.store) return kExitOk;
    return r.within ? kExitOk : kExitNotFound;
  });
}

}  // namespace

void add_check_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Has the calibration drifted? Views the check: section's reference marker from its view pose "
      "and compares\n"
      "its pose with the stored one. Exit status: 0 within tolerance, 1 drifted or not found, 2 "
      "bad input, 3 robot\n"
      "or camera unreachable.\n"
      "Example: parapick check --cell /etc/parapick/cell.yaml   (after calibrating: --store)");
  cmd->add_option("--cell", opt->cell, "Cell file with a check: section")->required();
  cmd->add_flag("--dry-run", opt->dry_run,
                "The simulated cell (its reference marker at sim.reference_marker_at)");
  cmd->add_option("--camera", opt->camera,
                  "The real cell's frame source, overriding capture.source");
  cmd->add_flag("--store", opt->store,
                "Store this observation as the reference (right after calibrating)");
  cmd->add_flag("--json", opt->json,
                "Print JSON: found, within_tolerance, off_mm, off_deg, detail");
  cmd->callback([opt, &exit_code] { exit_code = run_check_command(*opt); });
}

}  // namespace parapick::app
