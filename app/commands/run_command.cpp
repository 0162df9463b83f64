// parapick run [JOB.yaml --cell CELL.yaml [--dry-run | --camera SOURCE]] [--strategy paper|fast]
// [--seed N]
//              [--summary-json FILE] [--log-dir DIR]
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "app/commands/abort_on_signal.hpp"
#include "app/commands/cell_wiring.hpp"
#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "app/commands/console_progress.hpp"
#include "app/commands/event_logging.hpp"
#include "app/commands/metrics_setup.hpp"
#include "app/embedded/demo_config.hpp"
#include "drivers/camera/image_file.hpp"
#include "drivers/record/recorder.hpp"
#include "lib/cell/job_report_json.hpp"
#include "lib/cell/metrics_sink.hpp"
#include "lib/cell/motion_guard.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/cell/sim_cell.hpp"
#include "lib/common/file_io.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/cell_file_edit.hpp"
#include "lib/config/job_file.hpp"

namespace parapick::app {

namespace {

struct RunOptions {
  std::string job;
  std::string cell;
  bool dry_run = false;
  std::string strategy;
  std::optional<std::uint64_t> seed;
  std::string summary_json;
  std::string log_dir;
  std::string record;
  std::string camera;
};

int run_job(const RunOptions& opt) {
  return guard_command("parapick run", Blame::input, [&] {
    // No job: the embedded demo, which is always a dry run.
    const bool demo = opt.job.empty();
    if (demo && !opt.cell.empty()) {
      std::cerr << "parapick run: --cell without a job: give JOB.yaml too, or neither for the "
                   "embedded demo\n";
      return kExitBadInput;
    }
    if (!demo && opt.cell.empty()) {
      std::cerr << "parapick run: --cell CELL.yaml is required with a job file\n";
      return kExitBadInput;
    }
    config::CellConfig cell =
        demo ? config::load_cell_text(embedded::kDemoCellName, embedded::kDemoCell)
             : load_cell(opt.cell);
    const config::JobConfig job =
        demo ? config::load_job_text(embedded::kDemoJobName, embedded::kDemoJob)
             : config::load_job_file(opt.job);
    if (job.sequence.empty()) {
      std::cerr << fmt::format(
          "parapick run: {}: sequence: the job has no operations (add sequence: [{{part, "
          "target}}])\n",
          opt.job);
      return kExitBadInput;
    }
    if (!opt.strategy.empty())
      cell.alignment.strategy =
          opt.strategy == "paper" ? control::Strategy::paper : control::Strategy::fast;
    if (opt.seed) {
      cell.sim.seed = *opt.seed;
      cell.sim.effects.noise_seed = *opt.seed;
    }
    const bool dry_run = opt.dry_run || demo;
    if (const std::string why = wiring_refusal(cell, opt.cell, dry_run, opt.camera); !why.empty()) {
      std::cerr << "parapick run: " << why << "\n";
      return kExitBadInput;
    }
    // In the simulation the arm's settling is simulated time too.
    if (dry_run)
      cell.robot.settle = std::chrono::milliseconds(static_cast<long long>(
          std::llround(static_cast<double>(cell.robot.settle.count()) * cell.sim.time_scale)));
    EventLogging logging = open_event_logging(cell.logging, opt.log_dir);
    // metrics: in the cell file: the same figures as `serve`'s, for as long as the job runs.
    const auto prometheus = start_metrics(cell);

    // Before the wiring starts any thread: a signal during the job halts the move under way.
    AbortOnSignal signals;
    CellWiring wiring;
    // Only the wiring blames the hardware (exit 3: an arm or a camera that cannot be reached); the
    // job reports its own robot and camera failures in its outcomes.
    const int wired = guard_command("parapick run", Blame::robot_and_camera, [&] {
      wiring = wire_cell(cell, job, dry_run, opt.camera, nullptr, logging.last_frame,
                         prometheus ? *prometheus : ports::no_metrics());
      return kExitOk;
    });
    if (wired != kExitOk) return wired;
    ports::Robot* robot = wiring.robot;
    ports::Camera* camera = wiring.camera;
    // --record: every call to the robot and the camera, every frame and every decision.
    std::unique_ptr<record::Recorder> recorder;
    std::unique_ptr<record::RecordingRobot> recording_robot;
    std::unique_ptr<record::RecordingCamera> recording_camera;
    std::unique_ptr<record::RecordingSink> recording_sink;
    if (!opt.record.empty()) {
      const std::string cell_name = demo ? embedded::kDemoCellName : opt.cell;
      std::string cell_text = demo ? std::string(embedded::kDemoCell) : common::read_file(opt.cell);
      if (!opt.strategy.empty())
        cell_text = config::with_strategy(cell_name, cell_text, opt.strategy);
      recorder = std::make_unique<record::Recorder>(
          opt.record, cell_text,
          demo ? std::string(embedded::kDemoJob) : common::read_file(opt.job));
      recording_robot = std::make_unique<record::RecordingRobot>(*robot, *recorder);
      recording_camera = std::make_unique<record::RecordingCamera>(*camera, *recorder);
      recording_sink = std::make_unique<record::RecordingSink>(*recorder);
      robot = recording_robot.get();
      camera = recording_camera.get();
    }
    std::unique_ptr<cell::MetricsEventSink> metrics_sink;
    if (prometheus)
      metrics_sink = std::make_unique<cell::MetricsEventSink>(*prometheus, job, cell.camera);
    ConsoleProgress progress(job.sequence.size(), job.cycles, ::isatty(STDOUT_FILENO) != 0);
    cell::FanoutSink sinks;
    if (metrics_sink) sinks.add(*metrics_sink);
    sinks.add(progress);
    if (logging.log) sinks.add(*logging.log);
    if (logging.snapshots) sinks.add(*logging.snapshots);
    if (recording_sink) sinks.add(*recording_sink);
    // Every motion command passes the guard: an abort (a signal) latches it, so nothing moves
    // after.
    cell::MotionGuard guard(robot);
    std::optional<cell::MeteredRobot> metered;
    if (prometheus) metered.emplace(guard, *prometheus);
    cell::Sequencer sequencer(cell, job, metered ? static_cast<ports::Robot&>(*metered) : guard,
                              *camera, sinks, wiring.truth.get());
    // A dry run of several cycles restocks its cell between them, as `serve` does: the placed parts
    // leave the targets and a new scatter of parts arrives.
    if (wiring.world)
      sequencer.set_before_cycle([&](int c) { cell::resupply(*wiring.world, cell, job, c); });
    signals.on_signal([&](int sig) {
      std::cerr << fmt::format(
          "parapick run: signal {}: STOP, nothing more moves (again to end at once)\n", sig);
      guard.abort(fmt::format("signal {}", sig));
      sequencer.request_abort();
    });
    cell::JobReport report;
    try {
      report = sequencer.run();
    } catch (...) {
      signals.on_signal(nullptr);  // its action refers to the guard and the sequencer
      throw;
    }
    signals.on_signal(nullptr);

    const auto summary = cell::to_json(
        report, std::string(control::to_string(cell.alignment.strategy)), cell.sim.seed);
    if (!opt.summary_json.empty())
      common::write_file_atomically(opt.summary_json, summary.dump(2) + "\n");
    int ok = 0;
    for (const auto& r : report.operations) ok += r.outcome == config::Outcome::ok;
    std::cout << fmt::format("{} of {} operations succeeded in {:.2f} s (strategy {}, seed {}){}\n",
                             ok, report.operations.size(), report.duration_s,
                             control::to_string(cell.alignment.strategy), cell.sim.seed,
                             report.stopped ? "; stopped: " + report.stop_reason : "");
    for (const auto& r : report.operations) {
      std::cout << fmt::format("  {:<14} -> {:<14} {:<18}", r.part, r.target,
                               config::to_string(r.outcome));
      if (r.pick.done)
        std::cout << fmt::format(" pick {}+{} moves", r.pick.moves_coarse, r.pick.moves_fine);
      if (r.place.done)
        std::cout << fmt::format(", place {}+{} moves", r.place.moves_coarse, r.place.moves_fine);
      if (r.place.placed_error_mm)
        std::cout << fmt::format(", placed within {:.2f} mm / {:.2f} deg", *r.place.placed_error_mm,
                                 std::abs(*r.place.placed_yaw_deg));
      if (const auto& m = r.place.measured_offset)
        std::cout << fmt::format(" (seen {:.2f} mm / {:.2f} deg off)", m->mm(), m->deg());
      std::cout << "\n";
    }
    const bool all_ok = ok == static_cast<int>(report.operations.size()) && !report.stopped &&
                        static_cast<int>(report.operations.size()) ==
                            static_cast<int>(job.sequence.size()) * job.cycles;
    return all_ok ? kExitOk : kExitNotFound;
  });
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run a pick-and-place job. With --dry-run against the simulated cell of the cell file's sim: "
      "section.\n"
      "Without --dry-run: the real cell, robot.driver: hiwin and the capture: section's camera.\n"
      "Exit status: 0 every operation succeeded, 1 any failed, 2 bad input, 3 the robot or the "
      "camera could not be "
      "reached or refused.\n"
      "Examples: parapick run   (the embedded demo, dry run)\n"
      "          parapick run config/jobs/demo.yaml --cell config/cell.yaml --dry-run "
      "--summary-json summary.json");
  cmd->add_option("job", opt->job,
                  "Job file (YAML): markers, parts, targets, sequence, cycles. Without one: a dry "
                  "run of the embedded "
                  "demo job and cell (config/jobs/demo.yaml, config/cell.yaml as built)");
  cmd->add_option("--cell", opt->cell, "Cell file (YAML); required with a job file");
  cmd->add_flag("--dry-run", opt->dry_run,
                "Run against the simulated cell: rendered camera; the in-process fake robot, or "
                "with robot.driver: hiwin the HIWIN "
                "driver talking to a fake controller on loopback (parapick-fake-hiwin)");
  cmd->add_option("--strategy", opt->strategy, "Alignment strategy, overriding the cell file")
      ->check(CLI::IsMember({"paper", "fast"}));
  cmd->add_option("--seed", opt->seed, "Seed of the simulated cell, overriding the cell file");
  cmd->add_option("--summary-json", opt->summary_json,
                  "Write the run's summary here (JSON; keys in the README)");
  cmd->add_option("--log-dir", opt->log_dir,
                  "Append the JSON-lines event log to DIR/events-YYYY-MM-DD.jsonl (per day or "
                  "shift: the cell's logging: section) and failure snapshots to DIR/snapshots");
  cmd->add_option("--camera", opt->camera,
                  "The real cell's frame source, overriding capture.source: a V4L2 device, "
                  "images:DIR or video:FILE");
  cmd->add_option("--record", opt->record,
                  "Record every frame, robot call and decision into the new directory DIR, for "
                  "`parapick replay DIR`");
  cmd->callback([opt, &exit_code] { exit_code = run_job(*opt); });
}

}  // namespace parapick::app
