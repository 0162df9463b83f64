// The control socket of `parapick serve`: a Unix stream socket, one JSON request per line, one
// JSON reply per line (lib/service/control_request.hpp). Sessions stay open for more requests; a
// line longer than the limit is answered with an error and the session closed. What a request does
// is the handler's (the daemon's); this only moves lines.
//
// It must never go deaf, or `stop` and `abort` become unreachable: accept is re-armed after every
// error (after a short pause when descriptors run out), at most kMaxSessions are open at once (one
// more may still send one abort or stop within 2 s; anything else is refused and it is closed),
// and a session idle for the idle timeout is closed.
// Thread-safety: everything on the io_context's thread.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "lib/common/json.hpp"

namespace parapick::app {

class ControlServer {
 public:
  using Handler = std::function<common::Json(const std::string& line)>;
  static constexpr int kMaxSessions = 16;
  static constexpr std::chrono::seconds kIdleTimeout{60};

  ControlServer(boost::asio::io_context& io, std::string path, Handler handler,
                std::chrono::milliseconds idle_timeout = kIdleTimeout);

  /// Binds (mode 0660, group parapick when it exists) and starts accepting. False (logged) when
  /// the socket cannot be bound.
  bool listen();
  /// Stops accepting and removes the socket file.
  void close();
  int sessions() const { return *open_; }

 private:
  struct Session;
  void accept();

  boost::asio::local::stream_protocol::acceptor acceptor_;
  boost::asio::steady_timer retry_;
  std::string path_;
  Handler handler_;
  std::chrono::milliseconds idle_timeout_;
  std::shared_ptr<int> open_ = std::make_shared<int>(0);  // sessions open; shared with each session
  bool closed_ = false;
  int accept_errors_ = 0;  // in a row
};

}  // namespace parapick::app
