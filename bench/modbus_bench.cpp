// Modbus TCP on loopback: round trip, pose read and the move sequence's overhead, against the fake
// HRSS controller (in process, served on its own thread) and, for comparison, Debian's pymodbus.
// Prints figures; asserts nothing. Usage: parapick_modbus_bench [REQUESTS]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

#include "drivers/fake/hiwin_controller.hpp"
#include "drivers/hiwin/hiwin_robot.hpp"
#include "drivers/modbus/client.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/peer_process.hpp"

namespace {

using namespace parapick;
using Clock = std::chrono::steady_clock;

struct Stats {
  double median_ms, p99_ms, max_ms;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

template <typename F>
Stats time_each(int n, F&& f) {
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n / 10; ++i) f();  // warm-up
  for (int i = 0; i < n; ++i) {
    const auto t = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
  }
  return stats(std::move(ms));
}

void print(const char* what, const Stats& s) {
  fmt::print("  {:<50} median {:7.3f} ms   p99 {:7.3f} ms   max {:7.3f} ms\n", what, s.median_ms,
             s.p99_ms, s.max_ms);
}

void requests(const char* peer, std::uint16_t port, int n) {
  modbus::ClientOptions o;
  o.port = port;
  o.request_timeout = std::chrono::milliseconds(2000);
  modbus::Client c(o);
  fmt::print("{} (127.0.0.1:{}), {} requests each:\n", peer, port, n);
  print("round trip: FC 0x04, 1 register (motion state)",
        time_each(n, [&] { c.read_input_registers(524, 1); }));
  print("pose read: FC 0x04, 12 registers", time_each(n, [&] { c.read_input_registers(400, 12); }));
  print("write: FC 0x06, 1 register", time_each(n, [&] { c.write_register(1500, 7); }));
  print("write: FC 0x10, 26 registers (PTP block)",
        time_each(n, [&] { c.write_registers(1500, std::vector<std::uint16_t>(26, 1)); }));
}

void move_overhead(std::chrono::milliseconds poll) {
  drivers::FakeHiwinOptions o;
  o.time_scale = 1.0;
  o.speed_mm_s = 1000;  // at velocity 20 %: 200 mm/s, so 20 mm take 100 ms
  drivers::FakeHiwinController fake(config::HiwinConfig{}, o);
  fake.start();
  config::HiwinConfig map;
  map.host = "127.0.0.1";
  map.port = fake.port();
  map.poll_interval = poll;
  hiwin::HiwinRobot robot(map);
  robot.connect();
  const double motion_ms = 20.0 / (o.speed_mm_s * map.ptp_velocity / 100.0) * 1000.0;
  std::vector<double> overhead;
  for (int i = 0; i < 30; ++i) {
    const double z = i % 2 ? 400 : 380;
    const auto t = Clock::now();
    robot.move_ptp(geometry::pose_from_xyzabc({450, 0, z, 180, 0, 0}), std::chrono::seconds(5));
    overhead.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count() -
                       motion_ms);
  }
  print(fmt::format("move overhead beyond {:.0f} ms of motion, poll {} ms", motion_ms, poll.count())
            .c_str(),
        stats(overhead));
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  {
    drivers::FakeHiwinController fake(config::HiwinConfig{}, {});
    fake.start();
    requests("fake HRSS controller (C++, Asio)", fake.port(), n);
  }
  try {
    testing::PeerProcess py(
        {"/usr/bin/python3", "-u", PARAPICK_SOURCE_DIR "/tests/peers/pymodbus_hiwin.py"});
    requests("pymodbus 3.0 (python3-pymodbus)", py.port(), std::max(1000, n / 10));
  } catch (const std::exception& e) {
    fmt::print("pymodbus: not measured: {}\n", e.what());
  }
  fmt::print(
      "the full PTP sequence (trigger 0, block, trigger 1, polls, trigger 0, pose read back), 30 "
      "moves:\n");
  for (auto poll : {std::chrono::milliseconds(5), std::chrono::milliseconds(1)})
    move_overhead(poll);
}
