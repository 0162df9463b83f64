#include "app/daemon/daemon.hpp"

#include <fmt/format.h>
#include <malloc.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/commands.hpp"
#include "app/commands/event_logging.hpp"
#include "app/commands/metrics_setup.hpp"
#include "app/daemon/control_server.hpp"
#include "app/daemon/instance_lock.hpp"
#include "app/daemon/mode.hpp"
#include "app/daemon/run_progress.hpp"
#include "drivers/camera/image_file.hpp"
#include "drivers/service/systemd_notify.hpp"
#include "lib/cell/events.hpp"
#include "lib/cell/metrics_sink.hpp"
#include "lib/cell/motion_guard.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/cell/sim_cell.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/common/log.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/config_error.hpp"
#include "lib/config/corrections_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/state_file.hpp"
#include "lib/service/control_request.hpp"
#include "lib/service/health.hpp"
#include "lib/service/run_state.hpp"

namespace {
const parapick::log::Part daemon_log("daemon");  // lib/common/log.hpp
}  // namespace

namespace parapick::app {

namespace {

namespace asio = boost::asio;
using common::Json;

/// The files a job runs with: the worker's own copy. A reload replaces the daemon's, and reaches
/// the worker only at a cycle boundary, handed over through a promise.
struct JobFiles {
  std::shared_ptr<const config::CellConfig> cell;
  std::shared_ptr<const config::JobConfig> job;
  std::string job_path;
  std::uint64_t job_digest = 0;
  std::shared_ptr<const sim::SimWorld>
      sim_assets;  ///< dry runs: whose renderer the next cells share
};

/// What the worker hands back to the io thread when a job ends.
struct JobEnding {
  cell::JobEnd end = cell::JobEnd::completed;
  std::string reason;
  bool part_maybe_held = false;
  bool state_not_saved = false;  ///< the last operation could not record a step
};

// clang-format off
std::string held_note(const config::RunState& at, const std::string& why) {
  return fmt::format("the gripper may hold part '{}' (cycle {}, operation {}): the job ended with {}. Look, then answer: "
                     "`parapick ctl ack retry` (gripper empty, part back at its pick place: redo the operation) or "
                     "`parapick ctl ack skip` (part taken out by hand: go on with the next operation)",
                     at.part, at.cycle, at.operation, why);
}

std::string unsaved_note(const config::RunState& at, const std::string& why) {
  return fmt::format("the state file could not be written ({}): nothing more was commanded. Free the disk or fix the "
                     "directory, look at the cell, then `parapick ctl reset` and `parapick ctl ack retry` (redo "
                     "operation {} of cycle {}) or `parapick ctl ack skip`",
                     why, at.operation, at.cycle);
}
// clang-format on

class Daemon {
 public:
  explicit Daemon(DaemonOptions o)
      : opt_(std::move(o)),
        signals_(io_, SIGTERM, SIGINT, SIGHUP),
        control_(
            io_, opt_.socket, [this](const std::string& line) { return handle(line); },
            opt_.session_idle),
        watchdog_(io_),
        metrics_timer_(io_) {}

  int run() {
    namespace fs = std::filesystem;
    try {
      load_cell(opt_.cell);
      if (!opt_.job.empty()) load_job(opt_.job);
      std::error_code ec;
      for (const auto& d :
           {opt_.state_dir, opt_.log_dir, fs::path(opt_.socket).parent_path().string()})
        if (!d.empty()) fs::create_directories(d, ec);
      // One daemon per state directory and per socket: a second one would share state.json and
      // unlink the first one's socket.
      state_lock_.emplace((fs::path(opt_.state_dir) / "parapick.lock").string());
      socket_lock_.emplace(opt_.socket + ".lock");
      state_path_ = (fs::path(opt_.state_dir) / "state.json").string();
      start_metrics();  // after the locks: a second daemon of this state directory binds nothing
      logging_ = open_event_logging(cell_->logging, opt_.log_dir);
      previous_ = config::read_state(state_path_);
      load_learned_tables(opt_.state_dir);
    } catch (const std::runtime_error& e) {  // ConfigError and files
      daemon_log->error("{}", e.what());
      notifier_.notify("STATUS=bad input: " + std::string(e.what()));
      return kExitBadInput;
    }
    try {
      connect();
    } catch (const ports::RobotError& e) {
      daemon_log->error("robot: {}", e.what());
      notifier_.notify(fmt::format("STATUS=robot unreachable: {}", e.what()));
      return kExitRobot;
    } catch (const ports::CameraError& e) {
      daemon_log->error("camera: {}", e.what());
      notifier_.notify(fmt::format("STATUS=camera unreachable: {}", e.what()));
      return kExitRobot;
    }
    if (!control_.listen()) return kExitBadInput;
    signals_.async_wait(
        [this](const boost::system::error_code& ec, int sig) { on_signal(ec, sig); });
    notifier_.notify("READY=1\nSTATUS=ready");
    daemon_log->info("serving on {} ({})", opt_.socket, opt_.dry_run ? "dry run" : "real cell");
    plan_startup();
    if (const auto w = notifier_.watchdog()) ping_watchdog(*w / 2);
    if (prometheus_) sample_metrics();
    // A handler that throws must not end the process with the arm running: halt, latch, go on.
    for (;;) {
      try {
        io_.run();
        break;
      } catch (const std::exception& e) {
        unexpected(std::string("control loop: ") + e.what());
      } catch (...) {
        unexpected("control loop: an error of unknown type");
      }
    }
    join_worker();
    control_.close();
    return kExitOk;
  }

 private:
  // --- files and wiring (io thread only)
  void load_cell(const std::string& path) {
    auto c = std::make_shared<config::CellConfig>(app::load_cell(path));
    if (opt_.dry_run) c->robot.settle = std::chrono::milliseconds(0);
    cell_ = std::move(c);
    sim_assets_.reset();  // the camera or the table may have changed
  }
  void load_job(const std::string& path) {
    const std::string text = common::read_file(path);
    config::JobConfig j = config::load_job_text(path, text);
    if (j.sequence.empty())
      throw config::ConfigError(path, 0, 0, "sequence", "the job has no operations");
    job_ = std::make_shared<const config::JobConfig>(std::move(j));
    job_path_ = path;
    job_digest_ = config::text_digest(text);
  }
  JobFiles files() const { return {cell_, job_, job_path_, job_digest_, sim_assets_}; }
  std::unique_ptr<CellWiring> make_wiring(const JobFiles& f) const {
    config::JobConfig none;
    none.source = "(none)";
    return std::make_unique<CellWiring>(wire_cell(*f.cell, f.job ? *f.job : none, opt_.dry_run, "",
                                                  f.sim_assets.get(), logging_.last_frame,
                                                  *metrics_));
  }
  void connect() {
    if (const std::string why = wiring_refusal(*cell_, opt_.cell, opt_.dry_run, ""); !why.empty())
      throw ports::RobotError(ports::RobotError::Kind::fault, why);
    auto fresh = make_wiring(files());
    std::lock_guard lock(wiring_mutex_);
    guard_.attach(fresh->robot);  // before the old wiring goes
    wiring_.swap(fresh);
    if (!wiring_->hiwin_robot) metrics_->robot_link(true);  // in-process: no link to lose
    if (!sim_assets_) sim_assets_ = wiring_->world;
  }

  // --- mode
  Mode mode() const {
    std::lock_guard lock(mutex_);
    return mode_;
  }
  void set_mode(Mode m, const std::string& detail = "") {
    {
      std::lock_guard lock(mutex_);
      mode_ = m;
      detail_ = detail;
    }
    notifier_.notify(fmt::format("STATUS={}{}", to_string(m), detail.empty() ? "" : ": " + detail));
    metrics_->mode(to_string(m));
  }

  // --- metrics (cell file `metrics: {listen: ...}`; absent: metrics_ records nothing)
  /// Listens where the cell file says, and only there. Throws metrics::MetricsError (a bad start:
  /// the operator asked for the figures and would not get them). A reload keeps the listener: a
  /// changed address takes effect when the service restarts.
  void start_metrics() {
    std::vector<std::string> modes;
    for (const Mode m : {Mode::starting, Mode::idle, Mode::ready, Mode::running, Mode::paused,
                         Mode::stopping, Mode::awaiting_operator})
      modes.emplace_back(to_string(m));
    prometheus_ = app::start_metrics(*cell_, std::move(modes));
    if (!prometheus_) return;
    metrics_ = prometheus_.get();
    metered_ = std::make_unique<cell::MeteredRobot>(guard_, *metrics_);
    metrics_->mode(to_string(mode()));
  }
  /// What is a state rather than an event, once a second: the abort latch (the guard also latches
  /// by itself, on an arm halted from outside) and the camera's newest frame's age.
  void sample_metrics() {
    metrics_->abort_latch(guard_.latched());
    {
      std::lock_guard lock(wiring_mutex_);
      if (wiring_ && wiring_->camera)
        if (const auto age = wiring_->camera->newest_frame_age())
          metrics_->camera_frame_age(std::chrono::duration<double>(*age).count());
    }
    metrics_timer_.expires_after(std::chrono::seconds(1));
    metrics_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) sample_metrics();
    });
  }

  void write_state(const config::RunState& s) {
    try {
      config::write_state(state_path_, s);
    } catch (const std::exception& e) {
      daemon_log->error("state: {}", e.what());
    }
  }

  /// Where `start` goes on, for the job loaded now (its digest) and that many cycles in all.
  void set_plan(const service::ResumePlan& plan, int cycles) {
    plan_ = plan;
    plan_digest_ = job_digest_;
    plan_cycles_ = cycles;
  }

  std::string plan_text(const service::ResumePlan& p) const {
    return fmt::format("resume {} at cycle {}, operation {}: parapick ctl start", job_path_,
                       p.cycle, p.operation);
  }

  /// After a restart: never a motion unless the cell opted in and it is a crash with nothing held.
  void plan_startup() {
    if (previous_ && !job_ &&
        (previous_->phase == config::RunPhase::holding ||
         previous_->phase == config::RunPhase::awaiting_operator)) {
      // No job given, but the gripper may hold a part: nothing starts before the operator's ack.
      const auto plan = service::plan_resume(*previous_, 0, 0);
      config::RunState s = *previous_;
      s.phase = config::RunPhase::awaiting_operator;
      s.note = plan.reason;
      write_state(s);
      previous_ = s;
      set_mode(Mode::awaiting_operator, plan.reason);
      daemon_log->warn("{}", plan.reason);
      return;
    }
    if (!previous_ || !job_) {
      set_mode(job_ ? Mode::ready : Mode::idle);
      return;
    }
    const auto plan = service::plan_resume(*previous_, job_digest_, job_->sequence.size());
    if (plan.kind == service::ResumePlan::Kind::ask_operator) {
      config::RunState s = *previous_;
      s.phase = config::RunPhase::awaiting_operator;
      s.note = plan.reason;
      write_state(s);
      set_mode(Mode::awaiting_operator, plan.reason);
      daemon_log->warn("{}", plan.reason);
      return;
    }
    if (plan.kind != service::ResumePlan::Kind::resume) {
      set_mode(Mode::ready);
      return;
    }
    set_plan(plan, previous_->cycles);
    daemon_log->info("{}", plan_text(plan));
    set_mode(Mode::ready, plan_text(plan));
    if (plan.after_crash && cell_->service.resume_after_crash_automatic) {
      // Posted: a SIGTERM already queued (systemd stopping us) is handled first, and wins.
      asio::post(io_, [this] {
        if (shutting_down_ || !plan_ || guard_.latched() || mode() != Mode::ready) return;
        if (const auto verdict = health(); !verdict.healthy()) {
          daemon_log->warn("not resuming by itself: {}", verdict.reason);
          return;
        }
        daemon_log->warn(
            "resuming {} at cycle {}, operation {} after a crash (service.resume_after_crash: "
            "automatic)",
            job_path_, plan_->cycle, plan_->operation);
        if (const std::string refused = start(0); !refused.empty())
          daemon_log->warn("not resuming: {}", refused);
      });
    }
  }

  // --- the job (io thread starts it; the worker thread runs it)

  /// `cycles` 0: the resume plan if there is one, else the job from its start; > 0: that many
  /// cycles from the start. "" when started, else why not.
  std::string start(int cycles) {
    if (!job_) return "no job loaded: send load first";
    const Mode m = mode();
    if (job_active(m)) return "a job is already running";
    if (m == Mode::awaiting_operator)
      return "an operator decision is needed first: ack retry or ack skip";
    if (guard_.latched())
      return fmt::format(
          "motion is latched after an abort ({}): look at the cell, then parapick ctl reset",
          guard_.latch_reason());
    join_worker();
    int cycle = 0, operation = 0, total = cycles > 0 ? cycles : job_->cycles;
    if (plan_ && cycles == 0 && plan_digest_ == job_digest_) {
      cycle = plan_->cycle;
      operation = plan_->operation;
      total = plan_cycles_;
    } else if (plan_) {
      daemon_log->info("the resume plan (cycle {}, operation {}) is dropped: {}", plan_->cycle,
                       plan_->operation,
                       cycles > 0 ? "a number of cycles was given" : "the job changed");
    }
    if (opt_.dry_run) {
      try {
        connect();  // a fresh simulated cell for the job, stocked for the cycle it starts in
        if (cycle > 0 && wiring_->world) cell::resupply(*wiring_->world, *cell_, *job_, cycle);
      } catch (const std::exception& e) {
        return std::string("cannot set up the simulated cell: ") + e.what();
      }
    }
    plan_.reset();
    config::RunState base;
    base.job = job_path_;
    base.job_digest = job_digest_;
    base.cycles = total;
    base.cycle = cycle;
    base.operation = operation;
    progress_ = std::make_unique<RunProgress>(
        state_path_, base,
        opt_.dry_run ? cell::event_kind_from_string(job_->sim_state_write_fails_at) : std::nullopt);
    fanout_ = std::make_unique<cell::FanoutSink>();
    fanout_->add(
        *logging_.log);  // the log first: what happened is on disk before the state moves on
    fanout_->add(*logging_.snapshots);
    fanout_->add(*progress_);
    if (prometheus_) {
      metrics_sink_ = std::make_unique<cell::MetricsEventSink>(*metrics_, *job_, cell_->camera);
      fanout_->add(*metrics_sink_);
    }
    JobFiles f = files();
    auto seq = make_sequencer(f, *wiring_);
    {
      std::lock_guard lock(wiring_mutex_);
      sequencer_.swap(seq);
    }
    set_mode(Mode::running,
             fmt::format("{} from cycle {}, operation {}", job_path_, cycle, operation));
    worker_ = std::thread([this, f = std::move(f), cycle, operation, total]() mutable {
      work(std::move(f), cycle, operation, total);
    });
    return "";
  }

  std::unique_ptr<cell::Sequencer> make_sequencer(const JobFiles& f, CellWiring& w) {
    // Its own copies: a reload replaces cell_ and job_, never what a running sequencer reads.
    // Through the counting decorator when metrics are on; it passes everything to the guard.
    ports::Robot& robot = metered_ ? static_cast<ports::Robot&>(*metered_) : guard_;
    auto seq =
        std::make_unique<cell::Sequencer>(f.cell, f.job, robot, *w.camera, *fanout_, w.truth.get());
    seq->set_checkpoint(progress_.get());
    // Learned on the worker thread, saved there: nothing else touches the table during a job.
    seq->set_corrections(corrections_.get(),
                         saver<control::CorrectionTable>(
                             corrections_path_, config::write_corrections, "learned corrections"));
    seq->set_placements(placements_.get(),
                        saver<control::PlacementTable>(placements_path_, config::write_placements,
                                                       "learned placement offsets"));
    return seq;
  }

  template <class Table>
  static std::function<void(const Table&)> saver(const std::string& path,
                                                 void (*write)(const std::string&, const Table&),
                                                 const char* what) {
    return [path, write, what](const Table& t) {
      try {
        write(path, t);
      } catch (const std::exception& e) {
        daemon_log->warn("{} not saved (the job goes on; a restart relearns them): {}", what,
                         e.what());
      }
    };
  }

  /// What earlier jobs learned: the first-move corrections (strategy fast) and the placement
  /// offsets. Configured by the cell file at start; a reload keeps the tables (each entry is
  /// dropped when the calibration or its station changes). A damaged file costs what was learned,
  /// not the start.
  void load_learned_tables(const std::string& state_dir) {
    corrections_path_ = (std::filesystem::path(state_dir) / "corrections.json").string();
    placements_path_ = (std::filesystem::path(state_dir) / "placements.json").string();
    corrections_ = load_learned(std::make_unique<control::CorrectionTable>(cell_->learn),
                                corrections_path_, config::read_corrections, "learned corrections");
    placements_ =
        load_learned(std::make_unique<control::PlacementTable>(cell_->placement.learn),
                     placements_path_, config::read_placements, "learned placement offsets");
  }

  template <class Table>
  static std::unique_ptr<Table> load_learned(std::unique_ptr<Table> table, const std::string& path,
                                             bool (*read)(const std::string&, Table&),
                                             const char* what) {
    try {
      if (read(path, *table))
        daemon_log->info("{}: {} station(s) from {}", what, table->entries().size(), path);
    } catch (const std::exception& e) {
      table->clear();
      daemon_log->warn("{} not read, starting without them: {}", what, e.what());
    }
    return table;
  }

  /// The worker thread. One sequencer run per cycle, so that the boundary between cycles is a
  /// place to act: a reload asked for by SIGHUP applies there, and a dry run gets a freshly
  /// stocked simulated cell there, as a real cell gets a new tray.
  void work(JobFiles files, int cycle, int operation, int total) {
    JobEnding ending;
    try {
      cell::JobReport r;
      for (int c = cycle; c < total && !r.stopped; ++c) {
        if (c != cycle && !next_cycle(files, r, c)) break;
        r = sequencer_->run_from(c, c == cycle ? operation : 0, c + 1);
      }
      ending.end = r.end;
      ending.reason = r.stop_reason;
      ending.part_maybe_held = r.part_maybe_held;
      ending.state_not_saved =
          !r.operations.empty() && r.operations.back().outcome == config::Outcome::state_not_saved;
    } catch (const std::exception& e) {
      ending = unexpected_in_worker(e.what());
    } catch (...) {
      ending = unexpected_in_worker("an error of unknown type");
    }
    asio::post(io_, [this, ending] { on_job_end(ending); });
  }

  JobEnding unexpected_in_worker(const std::string& what) {
    const std::string why = "unexpected error in the job: " + what;
    daemon_log->critical("{}; STOP sent, motion latched", why);
    guard_.abort(why);
    JobEnding e;
    e.end = cell::JobEnd::aborted;
    e.reason = why;
    std::lock_guard lock(wiring_mutex_);
    e.part_maybe_held = !sequencer_ || sequencer_->part_maybe_held();
    return e;
  }

  /// Between two cycles, on the worker: reload, fresh simulated cell. False when the job ends here
  /// (`r` says why).
  bool next_cycle(JobFiles& files, cell::JobReport& r, int cycle) {
    // The real cell keeps its robot link and camera across a reload: the connection settings
    // (hiwin:, capture:) take effect when the service restarts; the rest with the next cycle.
    if (auto reloaded = reload_at_boundary()) files = std::move(*reloaded);
    std::unique_ptr<CellWiring> fresh;
    // A dry run's fresh cell, its parts as `parapick run` restocks its one cell for this cycle:
    // the same new scatter in both (cell/sim_cell.hpp, resupply).
    try {
      if (opt_.dry_run) {
        fresh = make_wiring(files);
        if (fresh->world && files.job)
          cell::resupply(*fresh->world, *files.cell, *files.job, cycle);
      }
    } catch (const std::exception& e) {
      r.stopped = true;
      r.end = cell::JobEnd::failed;
      r.stop_reason =
          std::string("cannot set up the simulated cell for the next cycle: ") + e.what();
      daemon_log->error("{}", r.stop_reason);
      return false;
    }
    std::unique_ptr<cell::Sequencer> seq = make_sequencer(files, fresh ? *fresh : *wiring_);
    std::lock_guard lock(wiring_mutex_);
    if (stop_all_) {  // asked during the last operation of the cycle before
      r.stopped = true;
      r.end = abort_all_ ? cell::JobEnd::aborted : cell::JobEnd::stopped;
      r.stop_reason = abort_all_ ? "aborted" : "stop requested";
      return false;
    }
    if (pause_wanted_) seq->request_pause();  // a pause asked for at the end of a cycle holds
    sequencer_.swap(seq);
    if (fresh) {
      guard_.attach(fresh->robot);
      wiring_.swap(fresh);
    }
    if (!files.sim_assets && wiring_->world) files.sim_assets = wiring_->world;
    return true;
  }  // the previous cycle's sequencer, then its cell, go here: nothing else can reach them now

  /// On the worker between two cycles: a pending reload runs on the io thread (which owns the
  /// files) while this thread waits; nothing moves meanwhile. The new files, when taken.
  std::optional<JobFiles> reload_at_boundary() {
    if (!reload_pending_.exchange(false)) return std::nullopt;
    auto done = std::make_shared<std::promise<std::optional<JobFiles>>>();
    auto taken = done->get_future();
    asio::post(io_,
               [this, done] { done->set_value(reload() ? std::optional(files()) : std::nullopt); });
    if (taken.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      daemon_log->error(
          "reload at the cycle boundary did not run: keeping the files loaded before");
      return std::nullopt;
    }
    auto f = taken.get();
    if (f) progress_->job_changed(f->job_path, f->job_digest);
    return f;
  }

  /// On the io thread when the worker has ended: what the job's end leaves on disk, and the mode.
  void on_job_end(const JobEnding& ending) {
    join_worker();
    const config::RunState at = progress_ ? progress_->snapshot() : config::RunState{};
    const std::string why = ending.end == cell::JobEnd::completed
                                ? ""
                                : fmt::format("{}: {}", to_string(ending.end), ending.reason);
    if (ending.part_maybe_held || ending.state_not_saved) {
      // The sequencer's own knowledge, not the file's: a part may be in the gripper, or the file
      // could not follow. Nothing moves before the operator has looked.
      config::RunState s = at;
      s.phase = config::RunPhase::awaiting_operator;
      s.note = ending.part_maybe_held ? held_note(at, why) : unsaved_note(at, why);
      previous_ = s;
      write_state(s);
      daemon_log->warn("{}", s.note);
      set_mode(Mode::awaiting_operator, s.note);
    } else if (ending.end == cell::JobEnd::completed) {
      config::RunState s = at;
      s.phase = config::RunPhase::done;
      write_state(s);
      set_mode(Mode::ready, "job done");
    } else {
      // Ended, not crashed: the phase says so, and cycle/operation say where `start` goes on.
      config::RunState s = at;
      if (at.phase ==
          config::RunPhase::placed) {  // that operation is done: go on with the next one
        const auto next = service::next_after(at, job_->sequence.size());
        s.cycle = next.cycle;
        s.operation = next.operation;
      }
      s.phase = ending.end == cell::JobEnd::stopped   ? config::RunPhase::stopped
                : ending.end == cell::JobEnd::aborted ? config::RunPhase::aborted
                                                      : config::RunPhase::failed;
      const auto plan = service::plan_resume(s, job_digest_, job_->sequence.size());
      if (plan.kind == service::ResumePlan::Kind::resume)
        set_plan(plan, s.cycles);
      else
        s.phase = config::RunPhase::done;  // the stop came with the last operation: nothing is left
                                           // to resume
      write_state(s);
      set_mode(job_ ? Mode::ready : Mode::idle,
               why + (plan_ ? "; " + plan_text(*plan_) : "") +
                   (guard_.latched() ? "; motion latched: parapick ctl reset" : ""));
    }
    if (reload_pending_) reload();
    if (shutting_down_) io_.stop();
  }

  void join_worker() {
    if (worker_.joinable()) worker_.join();
    std::lock_guard lock(wiring_mutex_);
    stop_all_ = false;
    abort_all_ = false;
    pause_wanted_ = false;
  }

  /// Halt now and latch: ctl abort, SIGTERM/SIGINT, an unexpected error.
  void abort_now(const std::string& why) {
    guard_.abort(why);
    metrics_->abort_latch(true);
    bool running = false;
    {
      std::lock_guard lock(wiring_mutex_);
      if (sequencer_ && worker_.joinable()) {
        running = true;
        stop_all_ = true;
        abort_all_ = true;
        sequencer_->request_abort();
      }
    }
    // After the STOP: the disk may be slow. A restart must not take this job for a crashed one.
    if (running && progress_) progress_->set_ending("abort");
  }

  void unexpected(const std::string& what) {
    daemon_log->critical("unexpected error ({}): STOP sent, motion latched; the daemon goes on",
                         what);
    abort_now("unexpected error: " + what);
  }

  // --- signals
  void on_signal(const boost::system::error_code& ec, int sig) {
    if (ec) return;
    if (sig == SIGHUP) {
      // Whatever the mode: a worker still running holds its own copies, but the reload must not
      // change what it will read at the next cycle boundary underneath it either.
      if (worker_.joinable()) {
        reload_pending_ = true;
        daemon_log->info("SIGHUP: reloading at the next cycle boundary (or when the job ends)");
        // Also for systemd's status line: an operator who sent it sees it was taken.
        notifier_.notify(
            "STATUS=reload pending: at the next cycle boundary (or when the job ends)");
      } else {
        reload();
      }
      signals_.async_wait([this](const boost::system::error_code& e, int s) { on_signal(e, s); });
      return;
    }
    shutting_down_ = true;
    notifier_.notify("STOPPING=1");
    if (worker_.joinable()) {
      daemon_log->warn(
          "signal {}: STOP now (the move under way halts), motion latched; exiting when the job "
          "has ended",
          sig);
      abort_now(fmt::format("signal {}", sig));
      set_mode(Mode::stopping, fmt::format("signal {}: aborted", sig));
      signals_.async_wait([this](const boost::system::error_code& e, int s) { on_signal(e, s); });
    } else {
      daemon_log->info("signal {}: exiting", sig);
      io_.stop();
    }
  }

  bool reload() {
    reload_pending_ = false;
    try {
      auto old_cell = cell_;
      load_cell(opt_.cell);
      try {
        // A dry run rewires its simulated cell every cycle from these files: never to a real arm.
        if (const std::string why = wiring_refusal(*cell_, opt_.cell, opt_.dry_run, "");
            !why.empty())
          throw std::runtime_error(why);
        if (!job_path_.empty()) load_job(job_path_);
      } catch (...) {
        cell_ = old_cell;
        throw;
      }
      daemon_log->info(
          "reloaded {}{}{}", opt_.cell, job_path_.empty() ? "" : " and " + job_path_,
          opt_.dry_run ? ""
                       : " (robot and camera connection settings apply when the service restarts)");
      notifier_.notify("STATUS=reloaded");
      return true;
    } catch (const std::runtime_error& e) {
      daemon_log->error("reload refused, keeping the files loaded before: {}", e.what());
      notifier_.notify(std::string("STATUS=reload refused: ") + e.what());
      return false;
    }
  }

  // --- watchdog: pinged only while the daemon is healthy
  void ping_watchdog(std::chrono::microseconds every) {
    watchdog_.expires_after(every);
    watchdog_.async_wait([this, every](const boost::system::error_code& ec) {
      if (ec) return;
      const auto verdict = health();
      if (verdict.healthy()) {
        notifier_.notify("WATCHDOG=1");
        if (auto line = watchdog_withheld_.clear()) daemon_log->warn("{}", *line);
      } else if (auto line = watchdog_withheld_.note(
                     std::to_string(static_cast<int>(verdict.problem)),
                     "watchdog withheld: " + verdict.reason, std::chrono::steady_clock::now())) {
        daemon_log->error("{}", *line);
      }
      ping_watchdog(every);
    });
  }
  service::HealthVerdict health() {
    service::HealthInputs in;
    const Mode m = mode();
    in.job_running = (m == Mode::running || m == Mode::stopping) && progress_;
    if (in.job_running) in.sequencer_quiet = progress_->since_last_event();
    in.sequencer_limit = cell_->robot.move_timeout * 2 + std::chrono::seconds(10);
    in.camera_limit = service::stale_frame_limit(cell_->capture);
    std::lock_guard lock(wiring_mutex_);
    if (wiring_ && wiring_->camera) in.camera_frame_age = wiring_->camera->newest_frame_age();
    if (wiring_ && wiring_->hiwin_robot && m != Mode::running) {
      try {
        (void)wiring_->hiwin_robot->motion_state();  // the link answers
      } catch (const ports::RobotError& e) {
        in.robot_link_error = e.what();
      }
    }
    return service::health_verdict(in);
  }

  // --- requests (io thread)
  Json error(const std::string& why) { return Json::object().set("ok", false).set("error", why); }

  Json handle(const std::string& line) {
    auto parsed = service::parse_control_request(line);
    if (auto* why = std::get_if<std::string>(&parsed)) {
      metrics_->control_request("invalid");
      return error(*why);
    }
    const auto& r = std::get<service::ControlRequest>(parsed);
    metrics_->control_request(to_string(r.cmd));
    using C = service::ControlCommand;
    if (r.cmd == C::status) return status();
    if (r.cmd == C::load) {
      const Mode m = mode();
      if (job_active(m)) return error("a job is running: stop it first");
      try {
        load_job(r.job);
        if (opt_.dry_run) connect();
      } catch (const std::exception& e) {
        return error(e.what());
      }
      plan_.reset();  // a job loaded starts afresh
      if (m != Mode::awaiting_operator) set_mode(Mode::ready, "loaded " + r.job);
      return status();
    }
    if (r.cmd == C::start) {
      if (const std::string why = start(r.cycles); !why.empty()) return error(why);
      return status();
    }
    if (r.cmd == C::abort) {
      // Any time, job or not: STOP, and nothing moves until reset.
      daemon_log->warn("ctl abort: STOP now, motion latched");
      abort_now("parapick ctl abort");
      if (job_active(mode())) set_mode(Mode::stopping, "aborted");
      return status();
    }
    if (r.cmd == C::reset) return reset();
    if (r.cmd == C::pause || r.cmd == C::resume || r.cmd == C::stop) {
      const Mode m = mode();
      {
        std::lock_guard lock(wiring_mutex_);
        if (!sequencer_ || !worker_.joinable() || !(m == Mode::running || m == Mode::paused))
          return error("no job is running");
        if (r.cmd == C::pause) {
          pause_wanted_ = true;
          sequencer_->request_pause();
        } else if (r.cmd == C::resume) {
          pause_wanted_ = false;
          sequencer_->resume();
        } else {
          stop_all_ = true;
          sequencer_->request_stop();
        }
      }
      // On disk at once: a restart during a pause or a stop never resumes by itself.
      if (progress_) progress_->set_ending(r.cmd == C::resume ? "" : std::string(to_string(r.cmd)));
      if (r.cmd == C::pause)
        set_mode(Mode::paused, "after the operation under way");
      else if (r.cmd == C::resume)
        set_mode(Mode::running);
      else
        set_mode(Mode::stopping, "after the operation under way, then home");
      return status();
    }
    return ack(r.decision);
  }

  Json reset() {
    if (worker_.joinable())
      return error(
          "the job is still ending: wait until the state is no longer stopping, then reset");
    const std::string reason = guard_.latch_reason();
    if (!guard_.reset()) return error("nothing is latched");
    metrics_->abort_latch(false);
    daemon_log->warn("ctl reset: the abort latch ({}) is cleared by the operator", reason);
    Json j = status();
    Json known = Json::object();
    known.set("cleared", reason);
    // What is known about the arm, for the operator who decides what comes next.
    const bool maybe_held = mode() == Mode::awaiting_operator;
    known.set("part_maybe_held", maybe_held);
    try {
      const geometry::Pose p = guard_.base_T_tool();
      const auto& t = p.translation();
      known.set("tool_xyz_mm", Json::array({t.x(), t.y(), t.z()}));
    } catch (const std::exception& e) {
      known.set("pose_error", e.what());
    }
    j.set("reset", known);
    return j;
  }

  Json ack(const std::string& decision) {
    if (mode() != Mode::awaiting_operator || !previous_) return error("no decision is awaited");
    if (guard_.latched())
      return error(fmt::format("motion is latched after an abort ({}): parapick ctl reset first",
                               guard_.latch_reason()));
    const auto plan = service::plan_after_ack(*previous_, decision, job_ ? job_digest_ : 0,
                                              job_ ? job_->sequence.size() : 0);
    if (!plan)
      return error(fmt::format(
          "'{}' does not apply here: the job changed, only skip (start afresh) does", decision));
    daemon_log->warn("operator decision: {} (cycle {}, operation {})", decision, previous_->cycle,
                     previous_->operation);
    const int cycles = previous_->cycles;
    previous_.reset();
    config::RunState s;
    s.job = job_path_;
    s.job_digest = job_digest_;
    write_state(s);  // the decision is taken: nothing is awaited any more
    set_mode(Mode::ready, "operator decision: " + decision);
    plan_.reset();
    if (plan->kind == service::ResumePlan::Kind::resume) {
      set_plan(*plan, cycles);
      if (const std::string why = start(0); !why.empty()) return error(why);
    }
    return status();
  }

  Json status() {
    Json j = Json::object();
    j.set("ok", true);
    Mode m;
    {
      std::lock_guard lock(mutex_);
      m = mode_;
      j.set("state", std::string(to_string(mode_)));
      if (!detail_.empty()) j.set("detail", detail_);
    }
    j.set("dry_run", opt_.dry_run)
        .set("cell", opt_.cell)
        .set("job", job_path_.empty() ? Json() : Json(job_path_));
    j.set("latched", guard_.latched());
    if (guard_.latched()) j.set("latch_reason", guard_.latch_reason());
    if (m == Mode::awaiting_operator && previous_) {
      j.set("resume_plan", Json::object()
                               .set("cycle", previous_->cycle)
                               .set("operation", previous_->operation)
                               .set("action", "ack"));
    } else if (plan_ && !job_active(m)) {
      j.set("resume_plan", Json::object()
                               .set("cycle", plan_->cycle)
                               .set("operation", plan_->operation)
                               .set("action", "start"));
    }
    if (progress_) j.set("progress", progress_->status());
    {
      std::lock_guard lock(wiring_mutex_);
      // "paused" is the request; this says the sequencer has reached the boundary and holds.
      if (sequencer_ && worker_.joinable()) j.set("holding_at_boundary", sequencer_->paused());
    }
    return j;
  }

  DaemonOptions opt_;
  std::optional<InstanceLock> state_lock_, socket_lock_;
  asio::io_context io_;
  asio::signal_set signals_;
  ControlServer control_;
  asio::steady_timer watchdog_;
  asio::steady_timer metrics_timer_;
  // The watchdog is asked every few seconds; a condition that lasts is one line a minute, keyed by
  // the check that failed (its text changes with every figure and reconnect error).
  log::RepeatLimiter watchdog_withheld_{std::chrono::minutes(1)};
  service::SystemdNotifier notifier_;
  // Metrics: off (no_metrics) unless the cell file has a metrics: section. Set once at start, read
  // from every thread after that.
  std::unique_ptr<metrics::PrometheusMetrics> prometheus_;
  ports::Metrics* metrics_ = &ports::no_metrics();

  // Files: replaced whole by a reload; a running sequencer keeps the ones it started with.
  std::shared_ptr<const config::CellConfig> cell_;
  std::shared_ptr<const config::JobConfig> job_;
  std::string job_path_;
  std::uint64_t job_digest_ = 0;
  std::string state_path_;
  std::string corrections_path_;
  std::unique_ptr<control::CorrectionTable> corrections_;  ///< used and saved by the worker only
  std::string placements_path_;
  std::unique_ptr<control::PlacementTable> placements_;  ///< the same
  std::optional<config::RunState> previous_;  ///< awaiting_operator: what the decision is about
  std::optional<service::ResumePlan> plan_;   ///< ready: where `start` goes on
  std::uint64_t plan_digest_ = 0;
  int plan_cycles_ = 1;
  EventLogging logging_;

  cell::MotionGuard guard_;  ///< the abort latch: every motion command of the process passes here
  std::unique_ptr<CellWiring> wiring_;
  std::shared_ptr<const sim::SimWorld>
      sim_assets_;  // dry runs: whose renderer the next cells share
  std::unique_ptr<RunProgress> progress_;
  std::unique_ptr<cell::FanoutSink> fanout_;
  std::unique_ptr<cell::MetricsEventSink> metrics_sink_;  ///< in fanout_ when metrics are on
  std::unique_ptr<cell::MeteredRobot> metered_;           ///< in front of guard_, metrics on
  std::unique_ptr<cell::Sequencer> sequencer_;
  std::thread worker_;
  std::mutex wiring_mutex_;  // wiring_, sequencer_ and the three flags: the worker swaps per cycle
  bool stop_all_ = false;
  bool abort_all_ = false;
  bool pause_wanted_ = false;

  mutable std::mutex mutex_;  // mode_, detail_
  Mode mode_ = Mode::starting;
  std::string detail_;
  std::atomic<bool> reload_pending_{false};
  bool shutting_down_ = false;
};

}  // namespace

int run_daemon(const DaemonOptions& options) {
  // A process that runs for weeks and handles a few MB per frame: a fixed mmap threshold sends
  // every buffer over 256 KiB straight back to the system when freed. glibc's default threshold
  // rises with the first large free, after which frames are carved from (and kept by) the heap.
  ::mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  Daemon d(options);
  return d.run();
}

}  // namespace parapick::app
