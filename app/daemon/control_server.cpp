#include "app/daemon/control_server.hpp"

#include <fmt/format.h>
#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <variant>

#include "lib/common/log.hpp"
#include "lib/service/control_request.hpp"

namespace {
const parapick::log::Part control_log("control");  // lib/common/log.hpp
}  // namespace

namespace parapick::app {

namespace asio = boost::asio;
using local = asio::local::stream_protocol;
using common::Json;

struct ControlServer::Session : std::enable_shared_from_this<Session> {
  Session(const Handler& h, local::socket s, std::shared_ptr<int> open,
          std::chrono::milliseconds idle)
      : handler(h),
        socket(std::move(s)),
        idle_timer(socket.get_executor()),
        buffer(service::kMaxControlRequestBytes + 1),
        open_count(std::move(open)),
        idle_timeout(idle) {
    ++*open_count;
  }
  ~Session() { --*open_count; }

  void read() {
    arm_idle_timer();
    asio::async_read_until(
        socket, buffer, '\n',
        [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
          self->idle_timer.cancel();
          if (ec == asio::error::not_found) {  // more than the limit without a newline
            self->reply(Json::object()
                            .set("ok", false)
                            .set("error", fmt::format("request too long (limit {} bytes)",
                                                      service::kMaxControlRequestBytes)),
                        false);
            return;
          }
          if (ec) return;
          std::string line(
              asio::buffers_begin(self->buffer.data()),
              asio::buffers_begin(self->buffer.data()) + static_cast<std::ptrdiff_t>(n));
          self->buffer.consume(n);
          while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
          if (line.empty()) return self->read();
          if (self->over_limit) {
            // Over the cap, one request is still read: an operator's abort or stop must get
            // through.
            const auto parsed = service::parse_control_request(line);
            const auto* r = std::get_if<service::ControlRequest>(&parsed);
            if (r && (r->cmd == service::ControlCommand::abort ||
                      r->cmd == service::ControlCommand::stop))
              return self->reply(self->handler(line), false);
            return self->reply(
                Json::object()
                    .set("ok", false)
                    .set("error", fmt::format("too many control sessions (at most {}): only abort "
                                              "and stop are taken now; "
                                              "close a session and retry",
                                              kMaxSessions)),
                false);
          }
          self->reply(self->handler(line), true);
        });
  }
  void reply(const Json& j, bool keep) {
    out = j.dump() + "\n";
    asio::async_write(
        socket, asio::buffer(out),
        [self = shared_from_this(), keep](const boost::system::error_code& ec, std::size_t) {
          if (!ec && keep) self->read();
        });
  }
  void arm_idle_timer() {
    // Weak: the timer must not keep a session alive that nothing else needs.
    idle_timer.expires_after(idle_timeout);
    idle_timer.async_wait([weak = weak_from_this()](const boost::system::error_code& ec) {
      if (ec) return;
      if (auto self = weak.lock()) {
        boost::system::error_code ignored;
        self->socket.close(ignored);  // the pending read ends with an error and the session goes
      }
    });
  }

  const Handler& handler;
  local::socket socket;
  asio::steady_timer idle_timer;
  asio::streambuf buffer;
  std::string out;
  std::shared_ptr<int> open_count;
  std::chrono::milliseconds idle_timeout;
  bool over_limit = false;  ///< opened past kMaxSessions: one abort or stop, then closed
};

ControlServer::ControlServer(asio::io_context& io, std::string path, Handler handler,
                             std::chrono::milliseconds idle_timeout)
    : acceptor_(io),
      retry_(io),
      path_(std::move(path)),
      handler_(std::move(handler)),
      idle_timeout_(idle_timeout) {}

bool ControlServer::listen() {
  ::unlink(path_.c_str());  // a socket left by a crash (the daemon's lock file says it is ours)
  boost::system::error_code ec;
  acceptor_.open(local(), ec);
  if (!ec) acceptor_.bind(local::endpoint(path_), ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    control_log->error("socket {}: {}", path_, ec.message());
    return false;
  }
  ::chmod(path_.c_str(), 0660);
  // Only when the group differs: under the unit it is already the daemon's own, and the unit's
  // system call filter refuses chown (EPERM) even for a no-op.
  struct stat st {};
  if (const group* g = ::getgrnam("parapick");
      g && ::stat(path_.c_str(), &st) == 0 && st.st_gid != g->gr_gid) {
    if (::chown(path_.c_str(), static_cast<uid_t>(-1), g->gr_gid) != 0)
      control_log->warn("socket: cannot chown to group parapick");
  }
  accept();
  return true;
}

void ControlServer::close() {
  closed_ = true;
  boost::system::error_code ignored;
  retry_.cancel();
  acceptor_.close(ignored);
  ::unlink(path_.c_str());
}

void ControlServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, local::socket s) {
    if (closed_ || ec == asio::error::operation_aborted) return;
    if (ec) {
      // Out of descriptors (EMFILE, ENFILE) or anything else: never stop accepting. A pause lets
      // sessions close and descriptors return instead of spinning on the same error; one warning
      // for the condition, and a count when it is over.
      const bool out_of_fds = ec.value() == EMFILE || ec.value() == ENFILE;
      if (accept_errors_++ == 0)
        control_log->warn("socket: accept: {}; retrying until it works", ec.message());
      retry_.expires_after(std::chrono::milliseconds(out_of_fds ? 100 : 10));
      retry_.async_wait([this](const boost::system::error_code& e) {
        if (!e && !closed_) accept();
      });
      return;
    }
    if (accept_errors_ > 0)
      control_log->warn("socket: accepting again after {} failed accepts", accept_errors_);
    accept_errors_ = 0;
    const bool over = *open_ >= kMaxSessions;
    auto session = std::make_shared<Session>(
        handler_, std::move(s), open_, over ? std::chrono::milliseconds(2000) : idle_timeout_);
    session->over_limit = over;
    session->read();
    accept();
  });
}

}  // namespace parapick::app
