#include "drivers/modbus/client.hpp"

#include <fmt/format.h>

#include <array>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <future>
#include <memory>
#include <thread>
#include <vector>

namespace parapick::modbus {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

struct Client::Impl {
  asio::io_context io;
  tcp::socket socket{io};
  bool is_connected = false;
  std::uint16_t next_transaction = 0;
  std::chrono::milliseconds backoff{0};
  Clock::time_point next_attempt{};
  int failures = 0;
  int connections = 0;
  std::chrono::nanoseconds last_round_trip{0};
  ConnectHook hook;
  RequestHook request_hook;

  void close() noexcept {
    boost::system::error_code ignored;
    socket.shutdown(tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
    is_connected = false;
  }

  /// Runs the io_context until `done` or the deadline. On the deadline the socket is closed, the
  /// cancelled handlers are drained, and false is returned.
  bool run_until(Clock::time_point deadline, const bool& done) {
    io.restart();
    while (!done) {
      if (io.run_one_until(deadline) == 0) break;
    }
    if (done) return true;
    close();
    io.restart();
    io.run();
    return false;
  }
};

Client::Client(ClientOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}
Client::~Client() {
  impl_->close();
}

void Client::on_connect(ConnectHook hook) {
  std::lock_guard lock(mutex_);
  impl_->hook = std::move(hook);
}

void Client::on_request(RequestHook hook) {
  std::lock_guard lock(mutex_);
  impl_->request_hook = std::move(hook);
}

bool Client::connected() const {
  std::lock_guard lock(mutex_);
  return impl_->is_connected;
}

int Client::connections() const {
  std::lock_guard lock(mutex_);
  return impl_->connections;
}

std::chrono::nanoseconds Client::last_round_trip() const {
  std::lock_guard lock(mutex_);
  return impl_->last_round_trip;
}

void Client::disconnect() noexcept {
  std::lock_guard lock(mutex_);
  impl_->close();
}

void Client::connect() {
  Clock::time_point when;
  {
    std::lock_guard lock(mutex_);
    if (impl_->is_connected) return;
    when = impl_->next_attempt;
  }
  // Wait out the backoff without holding the lock, so that other callers are not blocked by it.
  if (Clock::now() < when) std::this_thread::sleep_until(when);
  std::lock_guard lock(mutex_);
  if (!impl_->is_connected) connect_locked();
}

std::chrono::milliseconds Client::reconnect_wait() const {
  std::lock_guard lock(mutex_);
  const auto left = impl_->next_attempt - Clock::now();
  return left.count() > 0 ? std::chrono::ceil<std::chrono::milliseconds>(left)
                          : std::chrono::milliseconds{0};
}

void Client::connect_locked() {
  Impl& s = *impl_;
  const std::string where = fmt::format("{}:{}", options_.host, options_.port);
  const auto deadline = Clock::now() + options_.connect_timeout;
  s.close();

  auto fail = [&](const std::string& why) {
    s.close();
    ++s.failures;
    s.backoff = s.backoff.count() == 0 ? options_.backoff_initial
                                       : std::min(s.backoff * 2, options_.backoff_max);
    s.next_attempt = Clock::now() + s.backoff;
    throw LinkError(
        LinkError::Kind::connect_failed,
        fmt::format("cannot connect to the controller at {}: {} (attempt {}; next in {} ms)", where,
                    why, s.failures, s.backoff.count()));
  };

  bool done = false;
  boost::system::error_code ec;
  std::vector<tcp::endpoint> endpoints;
  // An address (what a cell file should hold) needs no resolver: nothing can outlast the deadline.
  if (const auto address = asio::ip::make_address(options_.host, ec); !ec) {
    endpoints.emplace_back(address, options_.port);
  } else {
    // A name: getaddrinfo cannot be interrupted, so it runs on a thread of its own and this waits
    // for it no longer than the connect deadline; a late answer is dropped with its thread.
    auto result = std::make_shared<std::promise<std::vector<tcp::endpoint>>>();
    auto answer = result->get_future();
    std::thread resolving;
    try {
      resolving = std::thread([result, host = options_.host, port = options_.port] {
        try {
          asio::io_context io;
          tcp::resolver resolver(io);
          std::vector<tcp::endpoint> found;
          for (const auto& r : resolver.resolve(host, std::to_string(port)))
            found.push_back(r.endpoint());
          result->set_value(std::move(found));
        } catch (...) {
          result->set_exception(std::current_exception());
        }
      });
    } catch (const std::system_error& e) {  // no thread to be had: a failed attempt, not a crash
      fail(std::string("cannot start name resolution: ") + e.what());
    }
    resolving.detach();
    if (answer.wait_until(deadline) != std::future_status::ready)
      fail(fmt::format("name resolution of '{}' took longer than {} ms", options_.host,
                       options_.connect_timeout.count()));
    try {
      endpoints = answer.get();
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }

  done = false;
  asio::async_connect(s.socket, endpoints,
                      [&](const boost::system::error_code& e, const tcp::endpoint&) {
                        ec = e;
                        done = true;
                      });
  if (!s.run_until(deadline, done))
    fail(fmt::format("no answer within {} ms", options_.connect_timeout.count()));
  // EPERM on connect is no network error: a firewall or the unit's IPAddressDeny refused it here.
  if (ec == boost::system::errc::operation_not_permitted)
    fail(ec.message() +
         " (refused on this host: parapick.service allows loopback only until a drop-in adds "
         "IPAddressAllow= for the controller, README \"Running as a service\")");
  if (ec) fail(ec.message());

  s.socket.set_option(tcp::no_delay(true),
                      ec);  // a request is one small frame: never wait for Nagle
  s.is_connected = true;
  ++s.connections;
  if (s.hook) {
    // A peer that accepts and then drops us is not connected: the hook failing counts as a failed
    // attempt, with the backoff, so that such a peer is not hammered.
    // Any failure, an exception answer to the first STOP included, is a failed attempt.
    try {
      s.hook(*this, s.connections);
    } catch (const std::exception& e) {
      fail(std::string("the first requests failed: ") + e.what());
    }
  }
  s.failures = 0;
  s.backoff = std::chrono::milliseconds{0};
}

Response Client::transact(Request request, std::chrono::milliseconds timeout) {
  std::lock_guard lock(mutex_);
  return transact_locked(std::move(request),
                         timeout.count() > 0 ? timeout : options_.request_timeout);
}

Response Client::transact_locked(Request request, std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  const auto start = Clock::now();
  const auto deadline = start + timeout;
  const std::string what =
      fmt::format("{} at address {}", to_string(request.function), request.address);
  if (!s.is_connected) {
    if (start < s.next_attempt) {
      if (s.next_attempt >= deadline)
        throw LinkError(
            LinkError::Kind::connect_failed,
            fmt::format(
                "{}: not connected to {}:{}; the next reconnect attempt is in {} ms", what,
                options_.host, options_.port,
                std::chrono::duration_cast<std::chrono::milliseconds>(s.next_attempt - start)
                    .count()));
      std::this_thread::sleep_until(s.next_attempt);
    }
    connect_locked();
  }

  request.transaction = ++s.next_transaction;
  request.unit = options_.unit_id;
  const std::vector<std::uint8_t> frame = encode_request(request);

  auto lost = [&](LinkError::Kind kind, const std::string& why) {
    s.close();
    s.next_attempt = Clock::now();
    throw LinkError(kind, fmt::format("{}: {}", what, why));
  };

  bool done = false;
  boost::system::error_code ec;
  asio::async_write(s.socket, asio::buffer(frame),
                    [&](const boost::system::error_code& e, std::size_t) {
                      ec = e;
                      done = true;
                    });
  if (!s.run_until(deadline, done))
    lost(LinkError::Kind::timeout, fmt::format("no answer within {} ms", timeout.count()));
  if (ec) lost(LinkError::Kind::closed, "sending failed: " + ec.message());

  // The MBAP header says how long the rest is; read exactly that, however the bytes are split.
  std::vector<std::uint8_t> answer(kMbapSize);
  done = false;
  asio::async_read(s.socket, asio::buffer(answer),
                   [&](const boost::system::error_code& e, std::size_t) {
                     ec = e;
                     done = true;
                   });
  if (!s.run_until(deadline, done))
    lost(LinkError::Kind::timeout, fmt::format("no answer within {} ms", timeout.count()));
  if (ec == asio::error::eof) lost(LinkError::Kind::closed, "the controller closed the connection");
  if (ec) lost(LinkError::Kind::closed, "receiving failed: " + ec.message());
  const MbapHeader header = *parse_mbap(answer);
  if (header.length < 2 || header.length > 254)
    lost(LinkError::Kind::protocol,
         fmt::format("the answer's MBAP length is {} (allowed 2 to 254)", header.length));
  answer.resize(header.frame_size());
  done = false;
  asio::async_read(s.socket, asio::buffer(answer.data() + kMbapSize, answer.size() - kMbapSize),
                   [&](const boost::system::error_code& e, std::size_t) {
                     ec = e;
                     done = true;
                   });
  if (!s.run_until(deadline, done))
    lost(LinkError::Kind::timeout,
         fmt::format("the answer was incomplete after {} ms", timeout.count()));
  if (ec) lost(LinkError::Kind::closed, "receiving failed: " + ec.message());

  try {
    Response r = decode_response(request, answer);
    s.last_round_trip = Clock::now() - start;
    if (s.request_hook) s.request_hook(s.last_round_trip);
    return r;
  } catch (const ProtocolError& e) {
    lost(LinkError::Kind::protocol, e.what());
  }
  throw std::logic_error("unreachable");
}

namespace {
Request make(Function f, std::uint16_t address, std::uint16_t quantity) {
  Request r;
  r.function = f;
  r.address = address;
  r.quantity = quantity;
  return r;
}
}  // namespace

std::vector<bool> Client::read_coils(std::uint16_t address, std::uint16_t count) {
  return transact(make(Function::read_coils, address, count)).bits;
}
std::vector<bool> Client::read_discrete_inputs(std::uint16_t address, std::uint16_t count) {
  return transact(make(Function::read_discrete_inputs, address, count)).bits;
}
std::vector<std::uint16_t> Client::read_holding_registers(std::uint16_t address,
                                                          std::uint16_t count) {
  return transact(make(Function::read_holding_registers, address, count)).registers;
}
std::vector<std::uint16_t> Client::read_input_registers(std::uint16_t address,
                                                        std::uint16_t count) {
  return transact(make(Function::read_input_registers, address, count)).registers;
}
void Client::write_coil(std::uint16_t address, bool on) {
  Request r = make(Function::write_single_coil, address, 1);
  r.coil = on;
  transact(std::move(r));
}
void Client::write_register(std::uint16_t address, std::uint16_t value) {
  Request r = make(Function::write_single_register, address, 1);
  r.values = {value};
  transact(std::move(r));
}
void Client::write_registers(std::uint16_t address, const std::vector<std::uint16_t>& values) {
  Request r =
      make(Function::write_multiple_registers, address, static_cast<std::uint16_t>(values.size()));
  r.values = values;
  transact(std::move(r));
}

}  // namespace parapick::modbus
