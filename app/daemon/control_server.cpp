#include "app/daemon/control_server.hpp"

#include <fmt/format.h>
#include <grp.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <memory>

#include "lib/cell/control_request.hpp"

namespace parapick::app {

namespace asio = boost::asio;
using local = asio::local::stream_protocol;
using common::Json;

struct ControlServer::Session : std::enable_shared_from_this<Session> {
  Session(const Handler& h, local::socket s)
      : handler(h), socket(std::move(s)), buffer(cell::kMaxControlRequestBytes + 1) {}
  void read() {
    asio::async_read_until(
        socket, buffer, '\n',
        [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
          if (ec == asio::error::not_found) {  // more than the limit without a newline
            self->reply(Json::object()
                            .set("ok", false)
                            .set("error", fmt::format("request too long (limit {} bytes)",
                                                      cell::kMaxControlRequestBytes)),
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
          self->reply(self->handler(line), true);
        });
  }
  void reply(Json j, bool keep) {
    out = j.dump() + "\n";
    asio::async_write(
        socket, asio::buffer(out),
        [self = shared_from_this(), keep](const boost::system::error_code& ec, std::size_t) {
          if (!ec && keep) self->read();
        });
  }
  const Handler& handler;
  local::socket socket;
  asio::streambuf buffer;
  std::string out;
};

ControlServer::ControlServer(asio::io_context& io, std::string path, Handler handler)
    : acceptor_(io), path_(std::move(path)), handler_(std::move(handler)) {}

bool ControlServer::listen() {
  ::unlink(path_.c_str());  // a socket left by a crash
  boost::system::error_code ec;
  acceptor_.open(local(), ec);
  if (!ec) acceptor_.bind(local::endpoint(path_), ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    spdlog::error("control socket {}: {}", path_, ec.message());
    return false;
  }
  ::chmod(path_.c_str(), 0660);
  if (const group* g = ::getgrnam("parapick")) {
    if (::chown(path_.c_str(), static_cast<uid_t>(-1), g->gr_gid) != 0)
      spdlog::warn("control socket: cannot chown to group parapick");
  }
  accept();
  return true;
}

void ControlServer::close() {
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  ::unlink(path_.c_str());
}

void ControlServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, local::socket s) {
    if (ec) return;
    std::make_shared<Session>(handler_, std::move(s))->read();
    accept();
  });
}

}  // namespace parapick::app
