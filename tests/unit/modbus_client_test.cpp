// The Modbus TCP client against a real server on loopback (the fake HRSS controller): every
// function code, exceptions, partial answers, wrong ids, deadlines, reconnects and the backoff.
#include <gtest/gtest.h>

#include <thread>

#include "drivers/fake/hiwin_controller.hpp"
#include "drivers/hiwin/register_codec.hpp"
#include "drivers/modbus/client.hpp"

namespace parapick::modbus {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Peer {
  Peer() : fake(config::HiwinConfig{}, {}) { fake.start(); }
  ClientOptions options(std::chrono::milliseconds timeout = 300ms) const {
    ClientOptions o;
    o.port = fake.port();
    o.request_timeout = timeout;
    o.backoff_initial = 10ms;
    o.backoff_max = 40ms;
    return o;
  }
  drivers::FakeHiwinController fake;
};

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

TEST(ModbusClient, ReadsAndWritesWithEveryFunctionCode) {
  Peer peer;
  Client c(peer.options());
  c.write_register(1000, 0xBEEF);          // 0x06
  c.write_registers(1001, {1, 2, 65535});  // 0x10
  EXPECT_EQ(c.read_holding_registers(1000, 4),
            (std::vector<std::uint16_t>{0xBEEF, 1, 2, 65535}));  // 0x03
  c.write_coil(300, true);                                       // 0x05
  c.write_coil(302, true);
  EXPECT_TRUE(peer.fake.coil(300));
  EXPECT_EQ(c.read_coils(300, 3), (std::vector<bool>{true, false, true}));  // 0x01
  peer.fake.set_discrete_input(309, true);
  EXPECT_EQ(c.read_discrete_inputs(300, 10).at(9), true);              // 0x02
  const auto words = c.read_input_registers(400, config::kPoseWords);  // 0x04
  const auto pose = hiwin::pose_from_words(words, config::HiwinConfig{});
  EXPECT_DOUBLE_EQ(pose.x_mm, 450);
  EXPECT_DOUBLE_EQ(pose.a_deg, 180);
  EXPECT_EQ(c.connections(), 1);
  EXPECT_GT(c.last_round_trip().count(), 0);
}

TEST(ModbusClient, AnExceptionAnswerIsTypedAndKeepsTheLink) {
  Peer peer;
  drivers::FakeHiwinFaults f;
  f.exception = drivers::FakeHiwinFaults::Exception{0x04, 400, 2, 1};
  peer.fake.set_faults(f);
  Client c(peer.options());
  try {
    c.read_input_registers(400, config::kPoseWords);
    FAIL() << "no exception";
  } catch (const ExceptionResponse& e) {
    EXPECT_EQ(e.function(), Function::read_input_registers);
    EXPECT_EQ(e.address(), 400);
    EXPECT_EQ(e.code(), 2);
    EXPECT_NE(std::string(e.what()).find("illegal data address"), std::string::npos);
  }
  EXPECT_TRUE(c.connected());
  EXPECT_NO_THROW(c.read_input_registers(400, config::kPoseWords));
  EXPECT_EQ(c.connections(), 1);
}

TEST(ModbusClient, ReassemblesAnswersThatArriveByteByByte) {
  Peer peer;
  drivers::FakeHiwinFaults f;
  f.fragment = true;
  peer.fake.set_faults(f);
  Client c(peer.options());
  const auto words = c.read_input_registers(400, config::kPoseWords);
  EXPECT_DOUBLE_EQ(hiwin::pose_from_words(words, config::HiwinConfig{}).z_mm, 400);
}

TEST(ModbusClient, ASlowPeerTimesOutWithinTheDeadlineAndTheNextCallReconnects) {
  Peer peer;
  drivers::FakeHiwinFaults f;
  f.response_delay = 400ms;
  peer.fake.set_faults(f);
  Client c(peer.options(100ms));
  const auto t = Clock::now();
  try {
    c.read_input_registers(524, 1);
    FAIL() << "no timeout";
  } catch (const LinkError& e) {
    EXPECT_EQ(e.kind(), LinkError::Kind::timeout);
    EXPECT_NE(std::string(e.what()).find("no answer within 100 ms"), std::string::npos) << e.what();
  }
  EXPECT_GE(ms_since(t), 99);
  EXPECT_LT(ms_since(t), 100 + 400);  // generous: the sanitizer build on a loaded machine
  EXPECT_FALSE(c.connected());        // a late answer can never be taken for the next request's
  peer.fake.set_faults({});
  EXPECT_EQ(c.read_input_registers(524, 1).at(0), 1);
  EXPECT_EQ(c.connections(), 2);
}

TEST(ModbusClient, ASilentPeerTimesOut) {
  Peer peer;
  drivers::FakeHiwinFaults f;
  f.silent = true;
  peer.fake.set_faults(f);
  Client c(peer.options(80ms));
  EXPECT_THROW(c.read_coils(0, 1), LinkError);
}

TEST(ModbusClient, WrongTransactionOrUnitIdIsAProtocolErrorThatClosesTheLink) {
  for (int which = 0; which < 2; ++which) {
    Peer peer;
    drivers::FakeHiwinFaults f;
    f.wrong_transaction = which == 0;
    f.wrong_unit = which == 1;
    peer.fake.set_faults(f);
    Client c(peer.options());
    try {
      c.read_input_registers(524, 1);
      FAIL() << "accepted a wrong answer";
    } catch (const LinkError& e) {
      EXPECT_EQ(e.kind(), LinkError::Kind::protocol);
      EXPECT_NE(std::string(e.what()).find(which == 0 ? "transaction" : "unit"), std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(c.connected());
  }
}

TEST(ModbusClient, ADroppedConnectionIsReportedAndTheNextCallReconnects) {
  Peer peer;
  Client c(peer.options());
  c.read_input_registers(524, 1);
  peer.fake.drop_connections();
  std::this_thread::sleep_for(30ms);
  try {
    c.read_input_registers(524, 1);
    FAIL() << "the drop went unnoticed";
  } catch (const LinkError& e) {
    EXPECT_EQ(e.kind(), LinkError::Kind::closed) << e.what();
  }
  EXPECT_EQ(c.read_input_registers(524, 1).at(0), 1);
  EXPECT_EQ(c.connections(), 2);
}

TEST(ModbusClient, ReconnectAttemptsBackOffUpToTheCap) {
  std::uint16_t port = 0;
  {
    Peer gone;  // a port that was just free: nothing listens there once it is destroyed
    port = gone.fake.port();
  }
  ClientOptions o;
  o.port = port;
  o.backoff_initial = 10ms;
  o.backoff_max = 40ms;
  Client c(o);
  std::vector<std::string> waits;
  for (int i = 0; i < 5; ++i) {
    try {
      c.connect();
      FAIL() << "connected to nothing";
    } catch (const LinkError& e) {
      EXPECT_EQ(e.kind(), LinkError::Kind::connect_failed);
      const std::string w = e.what();
      waits.push_back(w.substr(w.rfind("next in ")));
    }
  }
  EXPECT_EQ(waits, (std::vector<std::string>{"next in 10 ms)", "next in 20 ms)", "next in 40 ms)",
                                             "next in 40 ms)", "next in 40 ms)"}));
  // A request whose deadline ends before the backoff does not wait for it.
  ClientOptions quick = o;
  quick.backoff_initial = 5000ms;
  quick.backoff_max = 5000ms;
  Client q(quick);
  EXPECT_THROW(q.connect(), LinkError);
  const auto t = Clock::now();
  EXPECT_THROW(q.read_coils(0, 1), LinkError);
  EXPECT_LT(ms_since(t), 1000);
}

TEST(ModbusClient, ConcurrentCallersGetTheirOwnAnswers) {
  Peer peer;
  Client c(peer.options());
  for (std::uint16_t i = 0; i < 4; ++i)
    c.write_register(static_cast<std::uint16_t>(2000 + i), static_cast<std::uint16_t>(7000 + i));
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0}, done{0};
  for (std::uint16_t i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      for (int k = 0; k < 100; ++k) {
        const auto v = c.read_holding_registers(static_cast<std::uint16_t>(2000 + i), 1).at(0);
        wrong += v != 7000 + i;
        ++done;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(done, 400);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(c.connections(), 1);
}

TEST(ModbusClient, TheConnectHookRunsBeforeAnyOtherRequestOnEveryConnection) {
  Peer peer;
  Client c(peer.options());
  std::vector<int> seen;
  c.on_connect([&](Client& raw, int n) {
    seen.push_back(n);
    raw.write_register(201, 6);
  });
  c.read_coils(0, 1);
  peer.fake.drop_connections();
  std::this_thread::sleep_for(30ms);
  EXPECT_THROW(c.read_coils(0, 1), LinkError);
  c.read_coils(0, 1);
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  const auto log = peer.fake.log();
  for (int conn = 1; conn <= 2; ++conn) {
    const auto first = std::find_if(log.begin(), log.end(), [&](const drivers::LoggedRequest& r) {
      return r.connection == conn;
    });
    ASSERT_NE(first, log.end());
    EXPECT_EQ(first->function, 0x06);
    EXPECT_EQ(first->address, 201);
  }
}

}  // namespace
}  // namespace parapick::modbus
