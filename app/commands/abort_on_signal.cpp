#include "app/commands/abort_on_signal.hpp"

#include <pthread.h>

#include <cerrno>
#include <ctime>

namespace parapick::app {

AbortOnSignal::AbortOnSignal() {
  sigemptyset(&signals_);
  sigaddset(&signals_, SIGINT);
  sigaddset(&signals_, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
  watcher_ = std::thread([this] { watch(); });
}

AbortOnSignal::~AbortOnSignal() {
  done_ = true;
  watcher_.join();
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

void AbortOnSignal::on_signal(std::function<void(int)> action) {
  std::lock_guard lock(mutex_);
  action_ = std::move(action);
  // A signal that came before there was anything to stop (while connecting) still counts.
  if (action_ && received_ != 0) action_(received_);
}

void AbortOnSignal::watch() {
  // Polled, so that the destructor never has to signal this thread to end it.
  const timespec slice{0, 100'000'000};
  while (!done_) {
    const int sig = sigtimedwait(&signals_, nullptr, &slice);
    if (sig <= 0) continue;  // EAGAIN (nothing in this slice) or EINTR
    if (received_.exchange(sig) != 0) {
      // A second signal: the operator insists. The first one has sent STOP already.
      signal(sig, SIG_DFL);
      pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
      raise(sig);
      continue;
    }
    std::lock_guard lock(mutex_);
    if (action_) action_(sig);
  }
}

}  // namespace parapick::app
