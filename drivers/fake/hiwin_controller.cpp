#include "drivers/fake/hiwin_controller.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <cstdio>
#include <deque>
#include <list>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "drivers/hiwin/register_codec.hpp"

namespace parapick::drivers {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kLogLimit = 20000;
constexpr std::uint16_t kResultRegister = 200;  // input register: last mailbox result

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}
std::uint16_t get16(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}

}  // namespace

struct FakeHiwinController::Impl : std::enable_shared_from_this<Impl> {
  struct Session;
  struct Motion {
    geometry::XyzAbc from, to;
    Clock::time_point t0;
    double duration_s = 0;
  };

  config::HiwinConfig map;
  FakeHiwinOptions options;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::uint16_t bound_port = 0;

  mutable std::mutex m;
  FakeHiwinFaults faults;
  std::vector<std::uint8_t> coils = std::vector<std::uint8_t>(65536, 0),
                            inputs = std::vector<std::uint8_t>(65536, 0);
  std::vector<std::uint16_t> holding = std::vector<std::uint16_t>(65536, 0),
                             input_regs = std::vector<std::uint16_t>(65536, 0);
  geometry::XyzAbc rest_pose;
  std::optional<Motion> motion;
  int forced_state = 1;
  int motions = 0, stops = 0, accepted = 0;
  Clock::time_point refuse_until{};
  std::deque<LoggedRequest> request_log;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> command_log{nullptr, &std::fclose};
  std::list<std::weak_ptr<Session>> sessions;
  std::vector<std::shared_ptr<asio::steady_timer>> timers;
  bool stopped = false;

  Impl(config::HiwinConfig mp, const FakeHiwinOptions& o)
      : map(std::move(mp)), options(o), rest_pose(o.start), forced_state(o.motion_state_at_start) {}

  // --- the simulated arm (m held)
  geometry::XyzAbc pose_at(Clock::time_point now) const {
    if (!motion) return rest_pose;
    const double f = motion->duration_s <= 0
                         ? 1.0
                         : std::clamp(std::chrono::duration<double>(now - motion->t0).count() /
                                          motion->duration_s,
                                      0.0, 1.0);
    const geometry::Pose a = geometry::pose_from_xyzabc(motion->from),
                         b = geometry::pose_from_xyzabc(motion->to);
    geometry::Pose p = geometry::Pose::Identity();
    p.translation() = a.translation() + f * (b.translation() - a.translation());
    p.linear() = Eigen::Quaterniond(a.rotation())
                     .slerp(f, Eigen::Quaterniond(b.rotation()))
                     .toRotationMatrix();
    if (f >= 1.0) return motion->to;  // exactly what was commanded, as a controller reports it
    return geometry::xyzabc_from_pose(p);
  }
  void advance(Clock::time_point now) {
    if (!motion || faults.never_finish) return;
    if (now - motion->t0 >= std::chrono::duration<double>(motion->duration_s)) {
      rest_pose = motion->to;
      motion.reset();
    }
  }
  int state() const { return motion ? 2 : forced_state; }
  void refresh_inputs(Clock::time_point now) {
    advance(now);
    const auto p = pose_at(now);
    const auto pw = hiwin::words_from_pose(p, map);
    std::copy(pw.begin(), pw.end(), input_regs.begin() + map.registers.pose);
    const double j1 = geometry::rad_to_deg(std::atan2(p.y_mm, p.x_mm));
    const auto jw =
        hiwin::words_from_joints({j1, p.z_mm / 10.0, 0.0, p.a_deg, p.b_deg, p.c_deg}, map);
    std::copy(jw.begin(), jw.end(), input_regs.begin() + map.registers.joints);
    input_regs[map.registers.motion_state] = static_cast<std::uint16_t>(state());
  }
  void execute(std::uint16_t command, Clock::time_point now) {
    advance(now);
    const std::uint16_t base = map.registers.command;
    if (command == map.commands.stop) {
      if (motion) {
        rest_pose = pose_at(now);
        motion.reset();
      }
      forced_state = map.motion_idle;
      ++stops;
      input_regs[kResultRegister] = 1;
      return;
    }
    if (command != map.commands.ptp || holding[base + 1] != map.commands.cartesian_target ||
        motion) {
      input_regs[kResultRegister] = 0;
      return;
    }
    const std::span<const std::uint16_t> words(holding.data() + base + 2, config::kPoseWords);
    Motion mv;
    mv.from = pose_at(now);
    mv.to = hiwin::pose_from_words(words, map);
    mv.t0 = now;
    const geometry::Pose a = geometry::pose_from_xyzabc(mv.from),
                         b = geometry::pose_from_xyzabc(mv.to);
    const double mm = (a.translation() - b.translation()).norm();
    const double deg =
        geometry::rad_to_deg(geometry::rotation_angle_between(a.rotation(), b.rotation()));
    const double velocity = std::clamp<double>(holding[base + 14], 1, 100) / 100.0;
    mv.duration_s = std::max(mm / options.speed_mm_s, deg / options.speed_deg_s) / velocity *
                    options.time_scale;
    motion = mv;
    ++motions;
    input_regs[kResultRegister] = 1;
    if (faults.drop_after_motion_start) {
      const auto after = *faults.drop_after_motion_start;
      faults.drop_after_motion_start.reset();
      auto timer = std::make_shared<asio::steady_timer>(io, after);
      timers.push_back(timer);
      timer->async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
        if (ec) return;
        std::lock_guard lock(self->m);
        self->refuse_until = Clock::now() + self->faults.refuse_connections_for;
        self->close_all();
      });
    }
  }
  void log_command(const std::string& json_fields) {
    if (options.command_log.empty()) return;
    if (!command_log) command_log.reset(std::fopen(options.command_log.c_str(), "a"));
    if (!command_log) return;
    // Wall-clock seconds, as a test in another process reads its own clock (Python time.time()).
    const double t =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    std::fprintf(command_log.get(), "{\"t\": %.6f, %s}\n", t, json_fields.c_str());
    std::fflush(command_log.get());
  }
  void write_holding(std::uint16_t address, std::uint16_t value, Clock::time_point now) {
    const std::uint16_t old = holding[address];
    holding[address] = value;
    if (address == map.registers.trigger && old == 0 && value == 1) {
      const std::uint16_t command = holding[map.registers.command];
      const char* name = command == map.commands.ptp    ? "ptp"
                         : command == map.commands.stop ? "stop"
                                                        : "other";
      log_command(fmt::format("\"event\": \"{}\", \"command\": {}, \"executed\": {}", name, command,
                              faults.ignore_trigger ? "false" : "true"));
      if (!faults.ignore_trigger) execute(command, now);
    }
  }

  // --- the protocol (m held). Returns the answer frame, or nothing for a silent fault.
  std::optional<std::vector<std::uint8_t>> answer(const std::vector<std::uint8_t>& frame,
                                                  int connection) {
    const auto now = Clock::now();
    const std::uint16_t tid = get16(frame, 0);
    const std::uint8_t unit = frame[6];
    const std::uint8_t fc = frame[7];
    const std::uint16_t address = frame.size() >= 10 ? get16(frame, 8) : 0;
    const std::uint16_t qty = frame.size() >= 12 ? get16(frame, 10) : 0;
    LoggedRequest logged{connection, fc, address, qty, {}};
    if (fc == 0x05 || fc == 0x06)
      logged.values = {static_cast<std::uint16_t>(fc == 0x05 ? qty == 0xFF00 : qty)};
    if (fc == 0x10)
      for (std::size_t i = 0; i < qty && 13 + 2 * i + 1 < frame.size(); ++i)
        logged.values.push_back(get16(frame, 13 + 2 * i));
    if (fc == 0x06) logged.quantity = 1;
    request_log.push_back(logged);
    if (request_log.size() > kLogLimit) request_log.pop_front();
    if (faults.silent) return std::nullopt;

    std::vector<std::uint8_t> pdu;
    auto exception = [&](std::uint8_t code) { pdu = {static_cast<std::uint8_t>(fc | 0x80), code}; };
    const auto& ex = faults.exception;
    if (ex && (ex->function == 0 || ex->function == fc) && ex->address == address &&
        ex->count != 0) {
      if (faults.exception->count > 0) --faults.exception->count;
      exception(ex->code);
    } else {
      switch (fc) {
        case 0x01:
        case 0x02: {
          if (qty < 1 || qty > 2000) {
            exception(3);
            break;
          }
          if (address + qty > 65536) {
            exception(2);
            break;
          }
          const auto& bank = fc == 0x01 ? coils : inputs;
          pdu = {fc, static_cast<std::uint8_t>((qty + 7) / 8)};
          for (int i = 0; i < (qty + 7) / 8; ++i) {
            std::uint8_t byte = 0;
            for (int b = 0; b < 8 && i * 8 + b < qty; ++b)
              byte |= static_cast<std::uint8_t>(bank[address + i * 8 + b] << b);
            pdu.push_back(byte);
          }
          break;
        }
        case 0x03:
        case 0x04: {
          if (qty < 1 || qty > 125) {
            exception(3);
            break;
          }
          if (address + qty > 65536) {
            exception(2);
            break;
          }
          if (fc == 0x04) refresh_inputs(now);
          const auto& bank = fc == 0x03 ? holding : input_regs;
          pdu = {fc, static_cast<std::uint8_t>(2 * qty)};
          for (int i = 0; i < qty; ++i) put16(pdu, bank[address + i]);
          break;
        }
        case 0x05:
          if (qty != 0xFF00 && qty != 0x0000) {
            exception(3);
            break;
          }
          coils[address] = qty == 0xFF00;
          log_command(fmt::format("\"event\": \"coil\", \"address\": {}, \"on\": {}", address,
                                  qty == 0xFF00 ? "true" : "false"));
          pdu.assign(frame.begin() + 7, frame.begin() + 12);
          break;
        case 0x06:
          write_holding(address, qty, now);
          pdu.assign(frame.begin() + 7, frame.begin() + 12);
          break;
        case 0x10: {
          if (qty < 1 || qty > 123 || frame.size() != 13u + 2u * qty || frame[12] != 2 * qty) {
            exception(3);
            break;
          }
          if (address + qty > 65536) {
            exception(2);
            break;
          }
          // The block first, then any trigger in it, as a controller applying one write would.
          for (int i = 0; i < qty; ++i)
            if (address + i != map.registers.trigger)
              holding[address + i] = get16(frame, 13 + 2 * i);
          for (int i = 0; i < qty; ++i)
            if (address + i == map.registers.trigger)
              write_holding(map.registers.trigger, get16(frame, 13 + 2 * i), now);
          pdu.assign(frame.begin() + 7, frame.begin() + 12);
          break;
        }
        default:
          exception(1);
      }
    }
    std::vector<std::uint8_t> out;
    put16(out, faults.wrong_transaction ? static_cast<std::uint16_t>(tid + 1) : tid);
    put16(out, 0);
    put16(out, static_cast<std::uint16_t>(pdu.size() + 1));
    out.push_back(faults.wrong_unit ? static_cast<std::uint8_t>(unit ^ 0x01) : unit);
    out.insert(out.end(), pdu.begin(), pdu.end());
    return out;
  }

  // --- connections
  struct Session : std::enable_shared_from_this<Session> {
    std::shared_ptr<Impl> owner;
    tcp::socket socket;
    int number;
    std::vector<std::uint8_t> in;
    std::vector<std::uint8_t> out;
    asio::steady_timer timer;
    std::size_t sent = 0;
    Session(std::shared_ptr<Impl> o, tcp::socket s, int n)
        : owner(std::move(o)), socket(std::move(s)), number(n), timer(socket.get_executor()) {}

    void read_header() {
      in.assign(7, 0);
      asio::async_read(
          socket, asio::buffer(in),
          [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
            if (ec) return;
            const std::size_t length = get16(self->in, 4);
            if (length < 2 || length > 254) return self->close();
            self->in.resize(6 + length);
            asio::async_read(self->socket, asio::buffer(self->in.data() + 7, self->in.size() - 7),
                             [self](const boost::system::error_code& e, std::size_t) {
                               if (!e) self->handle();
                             });
          });
    }
    void handle() {
      std::chrono::milliseconds delay;
      bool fragment;
      {
        std::lock_guard lock(owner->m);
        auto a = owner->answer(in, number);
        if (!a) return read_header();
        out = std::move(*a);
        delay = owner->faults.response_delay;
        fragment = owner->faults.fragment;
      }
      timer.expires_after(delay);
      timer.async_wait([self = shared_from_this(), fragment](const boost::system::error_code& ec) {
        if (ec) return;
        self->sent = 0;
        if (fragment)
          self->send_byte();
        else
          asio::async_write(self->socket, asio::buffer(self->out),
                            [self](const boost::system::error_code& e, std::size_t) {
                              if (!e) self->read_header();
                            });
      });
    }
    void send_byte() {
      asio::async_write(
          socket, asio::buffer(out.data() + sent, 1),
          [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
            if (ec) return;
            if (++self->sent == self->out.size()) return self->read_header();
            self->timer.expires_after(std::chrono::microseconds(300));
            self->timer.async_wait([self](const boost::system::error_code& e) {
              if (!e) self->send_byte();
            });
          });
    }
    void close() {
      boost::system::error_code ignored;
      socket.shutdown(tcp::socket::shutdown_both, ignored);
      socket.close(ignored);
      timer.cancel();
    }
  };

  void close_all() {  // m held; on the io thread
    for (auto& w : sessions)
      if (auto s = w.lock()) s->close();
    sessions.clear();
  }

  void accept() {
    acceptor.async_accept(
        [self = shared_from_this()](const boost::system::error_code& ec, tcp::socket socket) {
          if (ec) return;
          std::shared_ptr<Session> session;
          {
            std::lock_guard lock(self->m);
            if (Clock::now() < self->refuse_until) {
              boost::system::error_code ignored;
              socket.close(ignored);
            } else {
              socket.set_option(tcp::no_delay(true), ignored_error());
              session = std::make_shared<Session>(self, std::move(socket), ++self->accepted);
              self->sessions.remove_if([](const std::weak_ptr<Session>& w) { return w.expired(); });
              self->sessions.push_back(session);
            }
          }
          if (session) session->read_header();
          self->accept();
        });
  }
  static boost::system::error_code& ignored_error() {
    static thread_local boost::system::error_code ec;
    return ec;
  }

  void listen() {
    const tcp::endpoint endpoint(asio::ip::make_address("127.0.0.1"), options.port);
    boost::system::error_code ec;
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
    if (ec)
      throw std::runtime_error(fmt::format(
          "fake HIWIN controller: cannot listen on 127.0.0.1:{}: {}", options.port, ec.message()));
    bound_port = acceptor.local_endpoint().port();
    accept();
  }
};

FakeHiwinController::FakeHiwinController(config::HiwinConfig map, const FakeHiwinOptions& options)
    : impl_(std::make_shared<Impl>(std::move(map), options)) {}

FakeHiwinController::~FakeHiwinController() {
  try {
    shutdown();
  } catch (...) {  // a destructor must not throw; the io thread is joined or gone either way
  }
}

void FakeHiwinController::start() {
  impl_->listen();
  impl_->thread = std::thread([impl = impl_] { impl->io.run(); });
}

void FakeHiwinController::run() {
  impl_->listen();
  impl_->io.run();
}

void FakeHiwinController::shutdown() {
  Impl& s = *impl_;
  if (s.stopped) return;
  s.stopped = true;
  s.io.stop();
  if (s.thread.joinable()) s.thread.join();
  // No thread runs the io_context now: close everything, then let the aborted handlers run so
  // that none of them keeps the state alive.
  boost::system::error_code ignored;
  s.acceptor.close(ignored);
  {
    std::lock_guard lock(s.m);
    s.close_all();
    for (auto& t : s.timers) t->cancel();
    s.timers.clear();
  }
  s.io.restart();
  s.io.run();
}

void FakeHiwinController::request_shutdown() {
  asio::post(impl_->io, [impl = impl_] { impl->io.stop(); });
}

std::uint16_t FakeHiwinController::port() const {
  return impl_->bound_port;
}

void FakeHiwinController::set_faults(const FakeHiwinFaults& faults) {
  std::lock_guard lock(impl_->m);
  impl_->faults = faults;
}

void FakeHiwinController::drop_connections() {
  asio::post(impl_->io, [impl = impl_] {
    std::lock_guard lock(impl->m);
    impl->refuse_until = Clock::now() + impl->faults.refuse_connections_for;
    impl->close_all();
  });
}

geometry::XyzAbc FakeHiwinController::pose() const {
  std::lock_guard lock(impl_->m);
  impl_->advance(Clock::now());
  return impl_->pose_at(Clock::now());
}

int FakeHiwinController::motion_state() const {
  std::lock_guard lock(impl_->m);
  impl_->advance(Clock::now());
  return impl_->state();
}

bool FakeHiwinController::coil(std::uint16_t address) const {
  std::lock_guard lock(impl_->m);
  return impl_->coils[address] != 0;
}

void FakeHiwinController::set_discrete_input(std::uint16_t address, bool on) {
  std::lock_guard lock(impl_->m);
  impl_->inputs[address] = on;
}

void FakeHiwinController::set_motion_state(int state) {
  std::lock_guard lock(impl_->m);
  impl_->forced_state = state;
}

int FakeHiwinController::motions_started() const {
  std::lock_guard lock(impl_->m);
  return impl_->motions;
}

int FakeHiwinController::stops_executed() const {
  std::lock_guard lock(impl_->m);
  return impl_->stops;
}

int FakeHiwinController::connections_accepted() const {
  std::lock_guard lock(impl_->m);
  return impl_->accepted;
}

std::vector<LoggedRequest> FakeHiwinController::log() const {
  std::lock_guard lock(impl_->m);
  return {impl_->request_log.begin(), impl_->request_log.end()};
}

void FakeHiwinController::clear_log() {
  std::lock_guard lock(impl_->m);
  impl_->request_log.clear();
}

}  // namespace parapick::drivers
