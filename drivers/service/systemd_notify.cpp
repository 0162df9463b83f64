#include "drivers/service/systemd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "lib/common/log.hpp"

namespace {
const parapick::log::Part systemd_log("systemd");  // lib/common/log.hpp
}  // namespace

namespace parapick::service {

SystemdNotifier::SystemdNotifier() {
  const char* socket_name = std::getenv("NOTIFY_SOCKET");
  if (socket_name && *socket_name && (socket_name[0] == '/' || socket_name[0] == '@')) {
    address_ = socket_name;
    if (address_.size() < sizeof(sockaddr_un::sun_path))
      fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  }
  const char* usec = std::getenv("WATCHDOG_USEC");
  const char* pid = std::getenv("WATCHDOG_PID");
  if (usec && *usec && (!pid || std::atol(pid) == static_cast<long>(::getpid()))) {
    const long long v = std::atoll(usec);
    if (v > 0) watchdog_ = std::chrono::microseconds(v);
  }
}

SystemdNotifier::~SystemdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool SystemdNotifier::notify(const std::string& state) {
  if (fd_ < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, address_.data(), address_.size());
  if (address_[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  const socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size());
  std::lock_guard lock(mutex_);
  // Never block: a notification lost is better than a daemon stuck behind a full socket queue.
  if (::sendto(fd_, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
               reinterpret_cast<const sockaddr*>(&addr), len) < 0) {
    if (!warned_) systemd_log->warn("notify to {} failed: {}", address_, std::strerror(errno));
    warned_ = true;
    return false;
  }
  return true;
}

}  // namespace parapick::service
