// systemd's notify protocol, without libsystemd: datagrams to the socket named by $NOTIFY_SOCKET
// (a path, or an abstract name starting with '@'), as documented in sd_notify(3). Without the
// variable every call does nothing, so the daemon runs the same outside systemd.
// Thread-safety: notify() may be called from any thread.
#pragma once

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

namespace parapick::service {

class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC (and WATCHDOG_PID, which must be ours if set).
  SystemdNotifier();
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool enabled() const { return fd_ >= 0; }
  /// Sends "KEY=VALUE\n..." lines; false when not enabled or the send failed (logged once).
  bool notify(const std::string& state);
  /// The watchdog interval systemd expects pings within; none when the watchdog is off.
  std::optional<std::chrono::microseconds> watchdog() const { return watchdog_; }

 private:
  int fd_ = -1;
  std::string address_;
  std::optional<std::chrono::microseconds> watchdog_;
  std::mutex mutex_;
  bool warned_ = false;
};

}  // namespace parapick::service
