// The control socket of `parapick serve`: a Unix stream socket, one JSON request per line, one
// JSON reply per line (lib/cell/control_request.hpp). Sessions stay open for more requests; a line
// longer than the limit is answered with an error and the session closed. What a request does is
// the handler's (the daemon's); this only moves lines.
// Thread-safety: everything on the io_context's thread.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <functional>
#include <string>

#include "lib/common/json.hpp"

namespace parapick::app {

class ControlServer {
 public:
  using Handler = std::function<common::Json(const std::string& line)>;
  ControlServer(boost::asio::io_context& io, std::string path, Handler handler);

  /// Binds (mode 0660, group parapick when it exists) and starts accepting. False (logged) when
  /// the socket cannot be bound.
  bool listen();
  /// Stops accepting and removes the socket file.
  void close();

 private:
  struct Session;
  void accept();

  boost::asio::local::stream_protocol::acceptor acceptor_;
  std::string path_;
  Handler handler_;
};

}  // namespace parapick::app
