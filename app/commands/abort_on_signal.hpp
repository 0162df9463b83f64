// SIGINT and SIGTERM for the one-shot commands that move the arm (`parapick run`, `parapick robot
// move`): instead of ending the process with a move still under way (the controller would finish
// it), the signal takes the abort path: the action given (STOP through the motion guard) runs on
// a watcher thread, once; the command then ends on its own. A second signal ends the process.
//
// Construct it before any thread is started (the signals are blocked in the constructing thread
// and so in every thread it starts later); the destructor restores the signal mask.
#pragma once

#include <signal.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

namespace parapick::app {

class AbortOnSignal {
 public:
  AbortOnSignal();
  ~AbortOnSignal();
  AbortOnSignal(const AbortOnSignal&) = delete;
  AbortOnSignal& operator=(const AbortOnSignal&) = delete;

  /// What a signal does from now on (replaces the previous action); run at once when a signal came
  /// already. Thread-safe.
  void on_signal(std::function<void(int)> action);
  /// The signal taken, or 0.
  int received() const { return received_; }

 private:
  void watch();

  sigset_t signals_{}, previous_{};
  std::mutex mutex_;
  std::function<void(int)> action_;
  std::atomic<int> received_{0};
  std::atomic<bool> done_{false};
  std::thread watcher_;
};

}  // namespace parapick::app
