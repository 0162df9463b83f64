// A Modbus TCP client on Boost.Asio: blocking calls, each bounded by a deadline.
//
// Why blocking: the only caller is the HIWIN driver, whose every step waits for the answer before
// the next; one request in flight is what the HRSS controller tolerates (shared/HIWIN.md). Inside,
// each call runs asynchronous connect/write/read operations on a private io_context until they
// finish or the deadline passes, so a silent peer can never hang the caller.
//
// Failure model:
//   - LinkError: connect refused or timed out, connection dropped, a request timed out. After any
//     LinkError the connection is closed (a late answer can never be mistaken for the next one's);
//     the next call reconnects, no sooner than the capped exponential backoff allows.
//   - ExceptionResponse (codec.hpp): the peer answered with an exception; the link stays up.
//   - ProtocolError (codec.hpp): the peer answered something that is not an answer to this request
//     (transaction or unit id, function, lengths). The connection is closed as for a LinkError,
//     since the byte stream can no longer be trusted.
// Thread-safety: every public call may come from any thread; requests are serialised by a mutex, so
// at most one is on the wire at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/modbus/codec.hpp"
#include "lib/common/modbus_link.hpp"

namespace parapick::modbus {

class LinkError : public std::runtime_error {
 public:
  enum class Kind { connect_failed, timeout, closed, protocol };
  LinkError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// Where the server is, the unit id every request carries, the timeouts and the backoff.
using ClientOptions = common::ModbusLink;

class Client {
 public:
  explicit Client(ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Runs after every successful (re)connect, before any other request, with the lock held; its
  /// requests go through `raw`. The HIWIN driver sends STOP here. An exception from it closes the
  /// connection and propagates to the call that triggered the connect.
  using ConnectHook = std::function<void(Client& raw, int connection_number)>;
  void on_connect(ConnectHook hook);
  /// Runs after every successful request with its round trip (as last_round_trip()), with the
  /// lock held: it must be quick and must not throw (the HIWIN driver feeds a histogram with it).
  using RequestHook = std::function<void(std::chrono::nanoseconds round_trip)>;
  void on_request(RequestHook hook);

  /// Connects now if not connected (waiting out the backoff if needed). Throws LinkError.
  void connect();
  void disconnect() noexcept;
  /// How long until the backoff allows the next connect attempt (zero: now).
  std::chrono::milliseconds reconnect_wait() const;
  bool connected() const;

  std::vector<bool> read_coils(std::uint16_t address, std::uint16_t count);
  std::vector<bool> read_discrete_inputs(std::uint16_t address, std::uint16_t count);
  std::vector<std::uint16_t> read_holding_registers(std::uint16_t address, std::uint16_t count);
  std::vector<std::uint16_t> read_input_registers(std::uint16_t address, std::uint16_t count);
  void write_coil(std::uint16_t address, bool on);
  void write_register(std::uint16_t address, std::uint16_t value);
  void write_registers(std::uint16_t address, const std::vector<std::uint16_t>& values);

  /// Any request, with its own deadline (default: options.request_timeout).
  Response transact(Request request,
                    std::chrono::milliseconds timeout = std::chrono::milliseconds::zero());

  const ClientOptions& options() const { return options_; }
  /// Round-trip time of the last successful request.
  std::chrono::nanoseconds last_round_trip() const;
  /// How many connections were made (1 after the first connect).
  int connections() const;

 private:
  struct Impl;
  Response transact_locked(Request request, std::chrono::milliseconds timeout);
  void connect_locked();

  ClientOptions options_;
  std::unique_ptr<Impl> impl_;
  mutable std::recursive_mutex mutex_;  // recursive: the connect hook issues requests
};

}  // namespace parapick::modbus
