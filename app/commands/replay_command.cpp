// parapick replay DIR [--cell CELL.yaml] [--json]
// Re-runs detection and the control law on a recording (parapick run --record DIR) and reports
// where today's code decides differently.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "drivers/record/replay.hpp"
#include "lib/common/json.hpp"

namespace parapick::app {

namespace {

struct ReplayOptions {
  std::string dir;
  std::string cell;
  bool json = false;
};

int run_replay(const ReplayOptions& opt) {
  return guard_command("parapick replay", Blame::input, [&] {
    const config::Recording rec = config::load_recording(opt.dir);
    const std::string recorded_cell = (std::filesystem::path(opt.dir) / "cell.yaml").string();
    const config::CellConfig cell = opt.cell.empty()
                                        ? config::load_cell_text(recorded_cell, rec.cell_text)
                                        : load_cell(opt.cell);
    const config::JobConfig job =
        config::load_job_text((std::filesystem::path(opt.dir) / "job.yaml").string(), rec.job_text);
    const record::ReplayReport r = record::replay(rec, cell, job);
    if (opt.json) {
      common::Json j = common::Json::object();
      j.set("recording", opt.dir).set("cell", opt.cell.empty() ? recorded_cell : opt.cell);
      j.set("identical", r.identical()).set("interactions", static_cast<int>(r.interactions));
      j.set("replayed", static_cast<int>(r.replayed))
          .set("moves", static_cast<int>(r.moves))
          .set("frames", static_cast<int>(r.frames));
      j.set("events_recorded", static_cast<int>(r.events_recorded))
          .set("events_today", static_cast<int>(r.events_today));
      j.set("events_same", static_cast<int>(r.events_same))
          .set("differences", static_cast<int>(r.difference_count));
      common::Json list = common::Json::array();
      for (const auto& d : r.differences) {
        common::Json o = common::Json::object();
        o.set("at", static_cast<int>(d.index))
            .set("what", d.what)
            .set("recorded", d.recorded)
            .set("today", d.today);
        list.push(o);
      }
      j.set("first_differences", list);
      if (r.diverged) j.set("diverged", *r.diverged);
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format(
          "replayed {} of {} interactions: {} frames, {} moves; {} of {} events the same\n",
          r.replayed, r.interactions, r.frames, r.moves, r.events_same, r.events_recorded);
      if (r.identical())
        std::cout << "today's code decides exactly as recorded\n";
      else if (r.difference_count > 0)
        std::cout << fmt::format(
            "{} differences{}\n", r.difference_count,
            r.difference_count > r.differences.size() ? " (first 100 below)" : ":");
      for (const auto& d : r.differences)
        std::cout << fmt::format("  at {}: {}\n    recorded: {}\n    today:    {}\n", d.index,
                                 d.what, d.recorded, d.today);
      // Departing before any event differs is a difference too: the events after it were never
      // compared, so "0 differences" would read as a pass.
      if (r.diverged)
        std::cout << (r.difference_count > 0 ? "stopped: " : "stopped before any event differed: ")
                  << *r.diverged << "\n";
      else if (!r.identical() && r.difference_count == 0)
        std::cout << fmt::format(
            "every event compared is the same, but today's code made {} events where the "
            "recording has {}\n",
            r.events_today, r.events_recorded);
    }
    return r.identical() ? kExitOk : kExitNotFound;
  });
}

}  // namespace

void add_replay_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Run today's detection and control law on a recording (parapick run --record DIR), offline, "
      "and report\n"
      "where it decides differently. Exit status: 0 identical, 1 differences, 2 bad input.\n"
      "Example: parapick replay /var/lib/parapick/records/shift-42 --cell new-gains.yaml");
  cmd->add_option("dir", opt->dir, "The recording directory")->required();
  cmd->add_option("--cell", opt->cell,
                  "Replay with this cell file instead of the recorded one (e.g. new gains)");
  cmd->add_flag("--json", opt->json, "Print JSON: identical, counts, first_differences, diverged");
  cmd->callback([opt, &exit_code] { exit_code = run_replay(*opt); });
}

}  // namespace parapick::app
