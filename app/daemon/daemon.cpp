#include "app/daemon/daemon.hpp"

#include <fmt/format.h>
#include <grp.h>
#include <malloc.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <atomic>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "app/commands/cell_wiring.hpp"
#include "app/commands/commands.hpp"
#include "app/commands/event_logging.hpp"
#include "drivers/camera/image_file.hpp"
#include "drivers/service/systemd_notify.hpp"
#include "lib/cell/cell_file.hpp"
#include "lib/cell/config_error.hpp"
#include "lib/cell/control_request.hpp"
#include "lib/cell/events.hpp"
#include "lib/cell/health.hpp"
#include "lib/cell/job_file.hpp"
#include "lib/cell/run_state.hpp"
#include "lib/cell/sequencer.hpp"
#include "lib/common/json.hpp"

namespace parapick::app {

namespace {

namespace asio = boost::asio;
using local = asio::local::stream_protocol;
using common::Json;
using Clock = std::chrono::steady_clock;

/// Keeps state.json in step with the sequencer's events, and the counters for `status`.
class Progress final : public cell::EventSink {
 public:
  Progress(std::string path, cell::RunState base, std::size_t operations)
      : path_(std::move(path)), state_(std::move(base)), operations_(static_cast<int>(operations)) {}

  void emit(const cell::Event& e) noexcept override {
    // The file is written outside the status lock: an fsync must never hold up `status`.
    std::lock_guard write_lock(write_mutex_);
    std::unique_lock lock(mutex_);
    last_event_ = Clock::now();
    last_kind_ = e.kind;
    bool write = true;
    if (e.kind == "operation_start") {
      state_.cycle = e.cycle;
      state_.operation = e.operation;
      state_.part = e.part;
      state_.phase = "started";
    } else if (e.kind == "gripping" && e.phase == "pick") {
      state_.phase = "holding";  // the gripper is about to close: from now on a part may be held
    } else if (e.kind == "pick") {
      state_.phase = "holding";
      ++picks_;
    } else if (e.kind == "place") {
      state_.phase = "placed";
    } else if (e.kind == "operation_end") {
      ++(e.outcome == "ok" ? succeeded_ : failed_);
      last_outcome_ = e.outcome;
      write = false;  // the phase already says what matters
    } else if (e.kind == "job_end") {
      // One run per cycle in dry runs: only the last operation of the last cycle ends the job.
      const bool last = state_.cycle + 1 >= state_.cycles && state_.operation + 1 >= operations_;
      if (e.outcome == "done" && last) state_.phase = "done";
      else write = false;  // stopped, or more cycles to come: the phase left says where to resume
    } else {
      write = false;
    }
    if (!write) return;
    const cell::RunState snapshot = state_;
    lock.unlock();
    try {
      cell::write_state(path_, snapshot);
    } catch (const std::exception& ex) {
      spdlog::error("state: {}", ex.what());
    }
  }
  Json status() const {
    std::lock_guard lock(mutex_);
    Json j = Json::object();
    j.set("cycle", state_.cycle).set("operation", state_.operation).set("part", state_.part).set("phase", state_.phase);
    j.set("succeeded", succeeded_).set("failed", failed_).set("picks", picks_);
    if (!last_outcome_.empty()) j.set("last_outcome", last_outcome_);
    return j;
  }
  /// A reload at a cycle boundary: the cycles to come run this job.
  void job_changed(std::string job, std::uint64_t digest, std::size_t operations) {
    std::lock_guard lock(mutex_);
    state_.job = std::move(job);
    state_.job_digest = digest;
    operations_ = static_cast<int>(operations);
  }
  Clock::duration since_last_event() const {
    std::lock_guard lock(mutex_);
    return Clock::now() - last_event_;
  }

 private:
  std::string path_;
  std::mutex write_mutex_;  // keeps the writes in event order
  mutable std::mutex mutex_;
  cell::RunState state_;
  int operations_ = 0;
  int succeeded_ = 0, failed_ = 0, picks_ = 0;
  std::string last_outcome_, last_kind_;
  Clock::time_point last_event_ = Clock::now();
};

class Daemon {
 public:
  explicit Daemon(DaemonOptions o) : opt_(std::move(o)), signals_(io_, SIGTERM, SIGINT, SIGHUP), acceptor_(io_), watchdog_(io_) {}

  int run() {
    namespace fs = std::filesystem;
    try {
      load_cell(opt_.cell);
      if (!opt_.job.empty()) load_job(opt_.job);
      std::error_code ec;
      for (const auto& d : {opt_.state_dir, opt_.log_dir, fs::path(opt_.socket).parent_path().string()})
        if (!d.empty()) fs::create_directories(d, ec);
      state_path_ = (fs::path(opt_.state_dir) / "state.json").string();
      logging_ = open_event_logging(cell_.logging, opt_.log_dir);
      previous_ = cell::read_state(state_path_);
    } catch (const std::runtime_error& e) {  // ConfigError and files
      spdlog::error("{}", e.what());
      notifier_.notify("STATUS=bad input: " + std::string(e.what()));
      return kExitBadInput;
    }
    try {
      connect();
    } catch (const ports::RobotError& e) {
      spdlog::error("robot: {}", e.what());
      notifier_.notify(fmt::format("STATUS=robot unreachable: {}", e.what()));
      return kExitRobot;
    } catch (const ports::CameraError& e) {
      spdlog::error("camera: {}", e.what());
      notifier_.notify(fmt::format("STATUS=camera unreachable: {}", e.what()));
      return kExitRobot;
    }
    if (!listen()) return kExitBadInput;
    signals_.async_wait([this](const boost::system::error_code& ec, int sig) { on_signal(ec, sig); });
    notifier_.notify("READY=1\nSTATUS=ready");
    spdlog::info("serving on {} ({})", opt_.socket, opt_.dry_run ? "dry run" : "real cell");
    plan_startup();
    if (const auto w = notifier_.watchdog()) ping_watchdog(*w / 2);
    io_.run();
    join_sequencer();
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    ::unlink(opt_.socket.c_str());
    return kExitOk;
  }

 private:
  // --- files and wiring (io thread only)
  void load_cell(const std::string& path) {
    cell_ = cell::load_cell_file(path);
    if (opt_.dry_run) cell_.robot.settle = std::chrono::milliseconds(0);
    sim_assets_.reset();  // the camera or the table may have changed
  }
  void load_job(const std::string& path) {
    const std::string text = drivers::read_text_file(path);
    cell::JobConfig j = cell::load_job_text(path, text);
    if (j.sequence.empty()) throw cell::ConfigError(path, 0, 0, "sequence", "the job has no operations");
    job_ = std::move(j);
    job_path_ = path;
    job_digest_ = cell::text_digest(text);
  }
  void connect() {
    if (const std::string why = wiring_refusal(cell_, opt_.cell, opt_.dry_run, ""); !why.empty())
      throw ports::RobotError(ports::RobotError::Kind::fault, why);
    cell::JobConfig none;
    none.source = "(none)";
    auto fresh = std::make_unique<CellWiring>(wire_cell(cell_, job_ ? *job_ : none, opt_.dry_run, "", sim_assets_.get(), logging_.last_frame));
    std::lock_guard lock(wiring_mutex_);
    wiring_.swap(fresh);
    if (!sim_assets_) sim_assets_ = wiring_->world;
  }
  bool listen() {
    ::unlink(opt_.socket.c_str());  // a socket left by a crash
    boost::system::error_code ec;
    acceptor_.open(local(), ec);
    if (!ec) acceptor_.bind(local::endpoint(opt_.socket), ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      spdlog::error("control socket {}: {}", opt_.socket, ec.message());
      return false;
    }
    ::chmod(opt_.socket.c_str(), 0660);
    if (const group* g = ::getgrnam("parapick")) {
      if (::chown(opt_.socket.c_str(), static_cast<uid_t>(-1), g->gr_gid) != 0) spdlog::warn("control socket: cannot chown to group parapick");
    }
    accept();
    return true;
  }

  // --- the job (io thread starts it; the sequencer thread runs it)
  std::string mode() const {
    std::lock_guard lock(mutex_);
    return mode_;
  }
  void set_mode(const std::string& m, const std::string& detail = "") {
    {
      std::lock_guard lock(mutex_);
      mode_ = m;
      detail_ = detail;
    }
    notifier_.notify("STATUS=" + m + (detail.empty() ? "" : ": " + detail));
  }

  void plan_startup() {
    if (!previous_ || !job_) {
      set_mode(job_ ? "ready" : "idle");
      return;
    }
    const auto plan = cell::plan_resume(*previous_, job_digest_, job_->sequence.size());
    if (plan.kind == cell::ResumePlan::Kind::ask_operator) {
      cell::RunState s = *previous_;
      s.phase = "awaiting_operator";
      s.note = plan.reason;
      write_state(s);
      set_mode("awaiting_operator", plan.reason);
      spdlog::warn("{}", plan.reason);
      return;
    }
    if (plan.kind == cell::ResumePlan::Kind::resume) {
      spdlog::info("resuming {} at cycle {}, operation {}", job_path_, plan.cycle, plan.operation);
      start(plan.cycle, plan.operation, previous_->cycles);
      return;
    }
    set_mode("ready");
  }

  void write_state(const cell::RunState& s) {
    try {
      cell::write_state(state_path_, s);
    } catch (const std::exception& e) {
      spdlog::error("state: {}", e.what());
    }
  }

  std::string start(int cycle, int operation, int cycles) {
    if (!job_) return "no job loaded: send load first";
    const std::string m = mode();
    if (m == "running" || m == "paused" || m == "stopping") return "a job is already running";
    if (m == "awaiting_operator") return "an operator decision is needed first: ack retry or ack skip";
    join_sequencer();
    if (opt_.dry_run) {
      try {
        connect();  // a fresh simulated cell for the job
      } catch (const std::exception& e) {
        return std::string("cannot set up the simulated cell: ") + e.what();
      }
    }
    cell::RunState base;
    base.job = job_path_;
    base.job_digest = job_digest_;
    base.cycles = cycles > 0 ? cycles : job_->cycles;
    base.cycle = cycle;
    base.operation = operation;
    progress_ = std::make_unique<Progress>(state_path_, base, job_->sequence.size());
    fanout_ = std::make_unique<cell::FanoutSink>();
    fanout_->add(*logging_.log);  // the log first: what happened is on disk before the state moves on
    fanout_->add(*logging_.snapshots);
    fanout_->add(*progress_);
    sequencer_ = std::make_unique<cell::Sequencer>(cell_, *job_, *wiring_->robot, *wiring_->camera, *fanout_, wiring_->truth.get());
    set_mode("running", fmt::format("{} from cycle {}, operation {}", job_path_, cycle, operation));
    worker_ = std::thread([this, cycle, operation, total = base.cycles] {
      cell::JobReport r;
      // One sequencer run per cycle, so that the boundary between cycles is a place to act: a
      // reload asked for by SIGHUP applies there, and a dry run gets a freshly stocked simulated
      // cell there, as a real cell gets a new tray.
      for (int c = cycle; c < total && !r.stopped; ++c) {
        if (c != cycle) {
          // The real cell keeps its robot link and camera across a reload: the connection settings
          // (hiwin:, capture:) take effect when the service restarts; the rest with the next cycle.
          reload_at_boundary();
          std::unique_ptr<CellWiring> fresh;
          if (opt_.dry_run) {
            try {
              fresh = std::make_unique<CellWiring>(wire_cell(cell_, *job_, opt_.dry_run, "", sim_assets_.get(), logging_.last_frame));
            } catch (const std::exception& e) {
              r.stopped = true;
              r.stop_reason = std::string("cannot connect the cell for the next cycle: ") + e.what();
              spdlog::error("{}", r.stop_reason);
              break;
            }
          }
          CellWiring& w = fresh ? *fresh : *wiring_;
          auto seq = std::make_unique<cell::Sequencer>(cell_, *job_, *w.robot, *w.camera, *fanout_, w.truth.get());
          std::lock_guard lock(wiring_mutex_);
          if (stop_all_) {  // asked during the last operation of the cycle before
            r.stopped = true;
            r.stop_reason = "stop requested";
            break;
          }
          if (pause_wanted_) seq->request_pause();  // a pause asked for at the end of a cycle holds
          sequencer_.swap(seq);
          if (fresh) wiring_.swap(fresh);
          if (!sim_assets_ && wiring_->world) sim_assets_ = wiring_->world;
        }  // the previous cycle's sequencer (and cell) go here: nothing else can reach them now
        r = sequencer_->run_from(c, c == cycle ? operation : 0, c + 1);
      }
      asio::post(io_, [this, stopped = r.stopped, reason = r.stop_reason] { on_job_end(stopped, reason); });
    });
    return "";
  }

  /// On the sequencer thread between two cycles: a pending reload runs on the io thread (which owns
  /// the files) while this thread waits; nothing moves meanwhile. True when new files were taken.
  bool reload_at_boundary() {
    if (!reload_pending_.exchange(false)) return false;
    auto done = std::make_shared<std::promise<bool>>();
    auto taken = done->get_future();
    asio::post(io_, [this, done] { done->set_value(reload()); });
    if (taken.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      spdlog::error("reload at the cycle boundary did not run: keeping the files loaded before");
      return false;
    }
    if (!taken.get()) return false;
    progress_->job_changed(job_path_, job_digest_, job_->sequence.size());
    return true;
  }

  void on_job_end(bool stopped, const std::string& reason) {
    join_sequencer();
    // A job that ended with a part possibly in the gripper (a fault or an abort between pick and
    // place) must not be followed by a start: the operator decides first, as after a crash.
    std::optional<cell::RunState> left;
    try {
      left = cell::read_state(state_path_);
    } catch (const std::exception& e) {
      spdlog::error("state: {}", e.what());
    }
    if (left && left->phase == "holding" && job_) {
      const auto plan = cell::plan_resume(*left, job_digest_, job_->sequence.size());
      previous_ = left;
      cell::RunState s = *left;
      s.phase = "awaiting_operator";
      s.note = plan.reason;
      write_state(s);
      set_mode("awaiting_operator", (stopped ? "stopped: " + reason + "; " : "") + plan.reason);
      spdlog::warn("{}", plan.reason);
      if (shutting_down_) io_.stop();
      return;
    }
    set_mode(job_ ? "ready" : "idle", stopped ? "stopped: " + reason : "job done");
    if (reload_pending_) reload();
    if (shutting_down_) io_.stop();
  }

  void join_sequencer() {
    if (worker_.joinable()) worker_.join();
    stop_all_ = false;
    pause_wanted_ = false;
  }

  // --- signals
  void on_signal(const boost::system::error_code& ec, int sig) {
    if (ec) return;
    if (sig == SIGHUP) {
      const std::string m = mode();
      if (m == "running" || m == "paused") {
        reload_pending_ = true;
        spdlog::info("SIGHUP: reloading at the next cycle boundary (or when the job ends)");
      } else {
        reload();
      }
      signals_.async_wait([this](const boost::system::error_code& e, int s) { on_signal(e, s); });
      return;
    }
    spdlog::info("signal {}: stopping at the next safe point", sig);
    shutting_down_ = true;
    notifier_.notify("STOPPING=1");
    if (sequencer_ && worker_.joinable()) {
      set_mode("stopping", "finishing the operation under way");
      std::lock_guard lock(wiring_mutex_);
      stop_all_ = true;
      sequencer_->request_stop();
    } else {
      io_.stop();
    }
  }

  bool reload() {
    reload_pending_ = false;
    try {
      cell::CellConfig old_cell = cell_;
      load_cell(opt_.cell);
      try {
        if (!job_path_.empty()) load_job(job_path_);
      } catch (...) {
        cell_ = old_cell;
        throw;
      }
      spdlog::info("reloaded {}{}{}", opt_.cell, job_path_.empty() ? "" : " and " + job_path_,
                   opt_.dry_run ? "" : " (robot and camera connection settings apply when the service restarts)");
      notifier_.notify("STATUS=reloaded");
      return true;
    } catch (const std::runtime_error& e) {
      spdlog::error("reload refused, keeping the files loaded before: {}", e.what());
      notifier_.notify(std::string("STATUS=reload refused: ") + e.what());
      return false;
    }
  }

  // --- watchdog: pinged only while the daemon is healthy
  void ping_watchdog(std::chrono::microseconds every) {
    watchdog_.expires_after(every);
    watchdog_.async_wait([this, every](const boost::system::error_code& ec) {
      if (ec) return;
      const std::string why = health();
      if (why.empty()) notifier_.notify("WATCHDOG=1");
      else spdlog::error("watchdog withheld: {}", why);
      ping_watchdog(every);
    });
  }
  std::string health() {
    cell::HealthInputs in;
    const std::string m = mode();
    in.job_running = (m == "running" || m == "stopping") && progress_;
    if (in.job_running) in.sequencer_quiet = progress_->since_last_event();
    in.sequencer_limit = cell_.robot.move_timeout * 2 + std::chrono::seconds(10);
    in.camera_limit = cell::stale_frame_limit(cell_.capture);
    std::lock_guard lock(wiring_mutex_);
    if (wiring_ && wiring_->camera) in.camera_frame_age = wiring_->camera->newest_frame_age();
    if (wiring_ && wiring_->hiwin_robot && m != "running") {
      try {
        (void)wiring_->hiwin_robot->motion_state();  // the link answers
      } catch (const ports::RobotError& e) {
        in.robot_link_error = e.what();
      }
    }
    return cell::health_verdict(in);
  }

  // --- the control socket
  struct Session : std::enable_shared_from_this<Session> {
    Session(Daemon& d, local::socket s) : daemon(d), socket(std::move(s)), buffer(cell::kMaxControlRequestBytes + 1) {}
    void read() {
      asio::async_read_until(socket, buffer, '\n', [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
        if (ec == asio::error::not_found) {  // more than the limit without a newline
          self->reply(Json::object().set("ok", false).set("error", fmt::format("request too long (limit {} bytes)",
                                                                                 cell::kMaxControlRequestBytes)),
                      false);
          return;
        }
        if (ec) return;
        std::string line(asio::buffers_begin(self->buffer.data()), asio::buffers_begin(self->buffer.data()) + static_cast<std::ptrdiff_t>(n));
        self->buffer.consume(n);
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
        if (line.empty()) return self->read();
        self->reply(self->daemon.handle(line), true);
      });
    }
    void reply(Json j, bool keep) {
      out = j.dump() + "\n";
      asio::async_write(socket, asio::buffer(out), [self = shared_from_this(), keep](const boost::system::error_code& ec, std::size_t) {
        if (!ec && keep) self->read();
      });
    }
    Daemon& daemon;
    local::socket socket;
    asio::streambuf buffer;
    std::string out;
  };

  void accept() {
    acceptor_.async_accept([this](const boost::system::error_code& ec, local::socket s) {
      if (ec) return;
      std::make_shared<Session>(*this, std::move(s))->read();
      accept();
    });
  }

  Json error(const std::string& why) { return Json::object().set("ok", false).set("error", why); }

  Json handle(const std::string& line) {
    auto parsed = cell::parse_control_request(line);
    if (auto* why = std::get_if<std::string>(&parsed)) return error(*why);
    const auto& r = std::get<cell::ControlRequest>(parsed);
    if (r.cmd == "status") return status();
    if (r.cmd == "load") {
      const std::string m = mode();
      if (m == "running" || m == "paused" || m == "stopping") return error("a job is running: stop it first");
      try {
        load_job(r.job);
        if (opt_.dry_run) connect();
      } catch (const std::exception& e) {
        return error(e.what());
      }
      if (m != "awaiting_operator") set_mode("ready", "loaded " + r.job);
      return status();
    }
    if (r.cmd == "start") {
      if (const std::string why = start(0, 0, r.cycles); !why.empty()) return error(why);
      return status();
    }
    if (r.cmd == "pause" || r.cmd == "resume" || r.cmd == "stop" || r.cmd == "abort") {
      const std::string m = mode();
      if (!sequencer_ || !(m == "running" || m == "paused")) return error("no job is running");
      {
        std::lock_guard lock(wiring_mutex_);
        if (r.cmd == "pause") {
          pause_wanted_ = true;
          sequencer_->request_pause();
        } else if (r.cmd == "resume") {
          pause_wanted_ = false;
          sequencer_->resume();
        } else {
          stop_all_ = true;
          if (r.cmd == "abort") wiring_->robot->stop();  // the move under way too
          sequencer_->request_stop();
        }
      }
      if (r.cmd == "pause") set_mode("paused", "after the operation under way");
      else if (r.cmd == "resume") set_mode("running");
      else set_mode("stopping", r.cmd == "abort" ? "aborted" : "after the operation under way");
      return status();
    }
    // ack
    if (mode() != "awaiting_operator" || !previous_) return error("no decision is awaited");
    const auto plan = cell::plan_after_ack(*previous_, r.decision, job_ ? job_digest_ : 0, job_ ? job_->sequence.size() : 0);
    if (!plan) return error(fmt::format("'{}' does not apply here: the job changed, only skip (start afresh) does", r.decision));
    spdlog::warn("operator decision: {} (cycle {}, operation {})", r.decision, previous_->cycle, previous_->operation);
    previous_.reset();
    cell::RunState s;
    s.job = job_path_;
    s.job_digest = job_digest_;
    write_state(s);  // the decision is taken: nothing is awaited any more
    set_mode("ready", "operator decision: " + r.decision);
    if (plan->kind == cell::ResumePlan::Kind::resume) {
      if (const std::string why = start(plan->cycle, plan->operation, 0); !why.empty()) return error(why);
    }
    return status();
  }

  Json status() {
    Json j = Json::object();
    j.set("ok", true);
    {
      std::lock_guard lock(mutex_);
      j.set("state", mode_);
      if (!detail_.empty()) j.set("detail", detail_);
    }
    j.set("dry_run", opt_.dry_run).set("cell", opt_.cell).set("job", job_path_.empty() ? Json() : Json(job_path_));
    if (progress_) j.set("progress", progress_->status());
    {
      std::lock_guard lock(wiring_mutex_);
      // "paused" is the request; this says the sequencer has reached the boundary and holds.
      if (sequencer_ && worker_.joinable()) j.set("holding_at_boundary", sequencer_->paused());
    }
    return j;
  }

  DaemonOptions opt_;
  asio::io_context io_;
  asio::signal_set signals_;
  local::acceptor acceptor_;
  asio::steady_timer watchdog_;
  service::SystemdNotifier notifier_;

  cell::CellConfig cell_;
  std::optional<cell::JobConfig> job_;
  std::string job_path_;
  std::uint64_t job_digest_ = 0;
  std::string state_path_;
  std::optional<cell::RunState> previous_;
  EventLogging logging_;
  std::unique_ptr<CellWiring> wiring_;
  std::shared_ptr<const sim::SimWorld> sim_assets_;  // dry runs: whose renderer the next cells share
  std::unique_ptr<Progress> progress_;
  std::unique_ptr<cell::FanoutSink> fanout_;
  std::unique_ptr<cell::Sequencer> sequencer_;
  std::thread worker_;
  std::mutex wiring_mutex_;  // the worker swaps in a fresh simulated cell per cycle
  bool stop_all_ = false;
  bool pause_wanted_ = false;

  mutable std::mutex mutex_;
  std::string mode_ = "starting", detail_;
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
