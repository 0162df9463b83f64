// A peer server started as a child process for a test: it prints "ready PORT" once listening;
// the destructor stops it (SIGTERM, then SIGKILL after a second) and reaps it. Bounded waits only.
#pragma once

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace parapick::testing {

class PeerProcess {
 public:
  /// Starts `argv` and waits up to `ready_timeout` for its "ready PORT" line. Throws
  /// std::runtime_error naming the program and what it printed when it does not come.
  explicit PeerProcess(std::vector<std::string> argv,
                       std::chrono::milliseconds ready_timeout = std::chrono::seconds(20)) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
    if (rc != 0) {
      close(out_);
      throw std::runtime_error("cannot start " + argv[0]);
    }
    const auto deadline = std::chrono::steady_clock::now() + ready_timeout;
    std::string text;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char buf[256];
      const ssize_t n = read(out_, buf, sizeof buf);
      if (n <= 0) break;  // it exited
      text.append(buf, static_cast<std::size_t>(n));
      const auto at = text.find("ready ");
      if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
        port_ = static_cast<std::uint16_t>(std::stoi(text.substr(at + 6)));
        return;
      }
    }
    stop();
    throw std::runtime_error(argv[0] + " " + (argv.size() > 1 ? argv[1] : "") +
                             " did not become ready; it printed: " + text);
  }
  ~PeerProcess() { stop(); }
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  std::uint16_t port() const { return port_; }

 private:
  void stop() noexcept {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = 0;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = 0;
    }
    if (out_ >= 0) close(out_);
    out_ = -1;
  }

  pid_t pid_ = 0;
  int out_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace parapick::testing
