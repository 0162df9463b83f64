// parapick serve --cell CELL.yaml [--job JOB.yaml] [--dry-run] [--socket PATH] [--state-dir DIR]
// [--log-dir DIR] parapick ctl [--socket PATH] status|load JOB|start
// [CYCLES]|pause|resume|stop|abort|reset|ack retry|skip
#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "app/commands/commands.hpp"
#include "app/daemon/daemon.hpp"
#include "lib/common/json.hpp"
#include "lib/common/json_read.hpp"
#include "lib/service/control_request.hpp"

namespace parapick::app {

namespace {

struct CtlOptions {
  std::string socket = "/run/parapick/control.sock";
  std::vector<std::string> words;
  int timeout_s = 10;
};

/// One request, one reply line, within the timeout. Returns the exit status.
int ctl(const CtlOptions& opt) {
  const std::string& cmd = opt.words.at(0);
  const auto command = service::control_command_from_string(cmd);
  common::Json req = common::Json::object();
  req.set("cmd", cmd);
  const auto arg = [&]() -> std::optional<std::string> {
    if (opt.words.size() < 2) return std::nullopt;
    return opt.words[1];
  }();
  if (command == service::ControlCommand::load) {
    if (!arg) {
      std::cerr << "parapick ctl load: give the job file: parapick ctl load JOB.yaml\n";
      return kExitBadInput;
    }
    req.set(
        "job",
        std::filesystem::absolute(*arg).string());  // the daemon's working directory is not ours
  } else if (command == service::ControlCommand::start && arg) {
    // The whole argument: "3x" is not 3 cycles.
    int cycles = 0;
    const char* end = arg->data() + arg->size();
    const auto [ptr, ec] = std::from_chars(arg->data(), end, cycles);
    if (ec != std::errc() || ptr != end || cycles < 1) {
      std::cerr << fmt::format(
          "parapick ctl start: '{}' is not a number of cycles (a whole number, 1 or more)\n", *arg);
      return kExitBadInput;
    }
    req.set("cycles", cycles);
  } else if (command == service::ControlCommand::ack) {
    if (!arg) {
      std::cerr << "parapick ctl ack: give the decision: retry (redo the operation) or skip (go on "
                   "with the next)\n";
      return kExitBadInput;
    }
    req.set("decision", *arg);
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (opt.socket.size() >= sizeof addr.sun_path) {
    std::cerr << "parapick ctl: --socket path too long\n";
    return kExitBadInput;
  }
  std::memcpy(addr.sun_path, opt.socket.c_str(), opt.socket.size());
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::cerr << fmt::format(
        "parapick ctl: cannot reach the daemon at {}: {} (is parapick serve running? systemctl "
        "status "
        "parapick)\n",
        opt.socket, std::strerror(errno));
    if (fd >= 0) ::close(fd);
    return kExitRobot;
  }
  const std::string line = req.dump() + "\n";
  if (::send(fd, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
    std::cerr << "parapick ctl: sending failed: " << std::strerror(errno) << "\n";
    ::close(fd);
    return kExitRobot;
  }
  std::string reply;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(opt.timeout_s);
  while (reply.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) {
      std::cerr << fmt::format("parapick ctl: no reply within {} s\n", opt.timeout_s);
      ::close(fd);
      return kExitRobot;
    }
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (reply.empty()) {
    std::cerr << "parapick ctl: the daemon closed the connection without a reply\n";
    return kExitRobot;
  }
  reply = reply.substr(0, reply.find('\n'));
  std::cout << reply << "\n";
  // The reply's own "ok", read as JSON: never a substring that could stand anywhere in it.
  common::JsonReader json;
  const common::JsonReader::Value* ok = json.parse(reply) ? json.find(json.root(), "ok") : nullptr;
  if (!ok || ok->type != common::JsonReader::Type::boolean) {
    std::cerr << "parapick ctl: the reply is not a JSON object with \"ok\""
              << (json.error().empty() ? "" : ": " + json.error()) << "\n";
    return kExitRobot;
  }
  return ok->boolean ? kExitOk : kExitNotFound;
}

}  // namespace

void add_serve_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<DaemonOptions>();
  CLI::App* cmd =
      app.add_subcommand("serve",
                         "Run as the cell's daemon (systemd service Type=notify): robot and camera "
                         "connected before READY=1, a\n"
                         "control socket for parapick ctl, progress in STATE_DIR/state.json, "
                         "resume after a restart without a second\n"
                         "pick. SIGTERM/SIGINT during a job: STOP now and latch (as ctl abort), "
                         "then exit. SIGHUP: reload the files.\n"
                         "A restart never moves the arm by itself: ctl start (or ack) does.\n"
                         "Example: parapick serve --cell config/cell.yaml --job "
                         "config/jobs/demo.yaml --dry-run --socket /tmp/p.sock "
                         "--state-dir /tmp/p --log-dir /tmp/p");
  cmd->add_option("--cell", opt->cell, "Cell file")->required();
  cmd->add_option("--job", opt->job, "Job file to load at start (or later: parapick ctl load)");
  cmd->add_flag("--dry-run", opt->dry_run, "The simulated cell of the cell file");
  cmd->add_option("--socket", opt->socket, "Control socket (mode 0660, group parapick)")
      ->capture_default_str();
  cmd->add_option("--state-dir", opt->state_dir, "Where state.json lives")->capture_default_str();
  cmd->add_option("--log-dir", opt->log_dir, "Where the event log goes")->capture_default_str();
  cmd->add_option_function<double>(
         "--session-idle-s",
         [opt](double s) {
           opt->session_idle = std::chrono::milliseconds(static_cast<long long>(s * 1000));
         },
         "Close a control session that sends nothing for this long (default 60)")
      ->check(CLI::Range(0.1, 86400.0));
  cmd->callback([opt, &exit_code] { exit_code = run_daemon(*opt); });

  auto c = std::make_shared<CtlOptions>();
  CLI::App* ctl_cmd = app.add_subcommand(
      "ctl",
      "Talk to a running parapick serve over its control socket; prints the JSON reply.\n"
      "Commands:\n"
      "  status            mode, progress, \"latched\", \"resume_plan\"\n"
      "  load JOB.yaml     load a job (starts afresh)\n"
      "  start [CYCLES]    run the job: from the resume plan if there is one, else from its "
      "start;\n"
      "                    CYCLES: that many cycles from the start\n"
      "  pause | resume    hold before the next operation, go on\n"
      "  stop              finish the operation under way, park at home, idle\n"
      "  abort             STOP now, and latch: nothing moves until reset\n"
      "  reset             clear the abort latch (reply: what is known of the arm)\n"
      "  ack retry|skip    the operator's decision when a part may be held\n"
      "Exit status: 0 done, 1 the daemon refused (reply says why), 2 bad input, 3 no daemon.");
  ctl_cmd->add_option("--socket", c->socket, "The daemon's control socket")->capture_default_str();
  ctl_cmd->add_option("--timeout-s", c->timeout_s, "Longest wait for the reply")
      ->capture_default_str()
      ->check(CLI::Range(1, 600));
  ctl_cmd->add_option("command", c->words, "The command and its argument")
      ->required()
      ->check(
          [](const std::string& w) { return w.empty() ? std::string("empty") : std::string(); });
  ctl_cmd->callback([c, &exit_code] {
    if (!service::control_command_from_string(c->words.front())) {
      std::cerr << fmt::format("parapick ctl: '{}' is not a command: {}\n", c->words.front(),
                               service::control_command_list());
      exit_code = kExitBadInput;
      return;
    }
    exit_code = ctl(*c);
  });
}

}  // namespace parapick::app
