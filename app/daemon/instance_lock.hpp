// One daemon per state directory and per control socket: an flock(2)-held lock file, which the
// kernel releases when the process ends however it ends (no stale lock after a crash or SIGKILL).
// The file holds the holder's pid, so that the refusal can name it.
#pragma once

#include <string>

namespace parapick::app {

class InstanceLock {
 public:
  /// Takes the lock at `path` (created 0640 if missing). Throws std::runtime_error naming the
  /// path and, when another process holds it, that process's pid.
  explicit InstanceLock(const std::string& path);
  ~InstanceLock();
  InstanceLock(const InstanceLock&) = delete;
  InstanceLock& operator=(const InstanceLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace parapick::app
