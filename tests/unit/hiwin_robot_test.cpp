// HiwinRobot against the fake HRSS controller on loopback: the register layout, the hardened move
// sequence, the gripper, STOP on every fault, recovery after a lost link, what the map cannot do.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <mutex>
#include <thread>

#include "drivers/fake/hiwin_controller.hpp"
#include "drivers/hiwin/hiwin_robot.hpp"
#include "drivers/hiwin/register_codec.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::hiwin {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using drivers::FakeHiwinController;
using drivers::FakeHiwinFaults;
using drivers::LoggedRequest;
using geometry::pose_from_xyzabc;
using ports::RobotError;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

struct Cell {
  explicit Cell(double time_scale = 0.02) : fake(config::HiwinConfig{}, options(time_scale)) {
    fake.start();
    map.host = "127.0.0.1";
    map.port = fake.port();
    map.request_timeout = 200ms;
    map.backoff_initial = 10ms;
    map.backoff_max = 40ms;
    map.gripper_time = 0ms;
    map.poll_interval = 2ms;
  }
  static drivers::FakeHiwinOptions options(double time_scale) {
    drivers::FakeHiwinOptions o;
    o.time_scale = time_scale;
    return o;
  }
  static bool is_stop_command(const LoggedRequest& r) {
    return r.function == 0x06 && r.address == 201 && r.values == std::vector<std::uint16_t>{6};
  }
  int stop_commands() const {
    const auto log = fake.log();
    return static_cast<int>(std::count_if(log.begin(), log.end(), is_stop_command));
  }
  int trigger_writes() const {
    const auto log = fake.log();
    return static_cast<int>(std::count_if(log.begin(), log.end(), [](const LoggedRequest& r) {
      return (r.function == 0x06 && r.address == 200) ||
             (r.function == 0x10 && r.address <= 200 && r.address + r.quantity > 200);
    }));
  }
  FakeHiwinController fake;
  config::HiwinConfig map;
};

TEST(HiwinRegisters, Int32LowWordFirstAndRoundedScaling) {
  // Each int32 is two registers, low word at the lower address; 0.001 mm or degree units.
  using Words = std::vector<std::uint16_t>;
  constexpr auto low_first = config::WordOrder::low_first;
  const auto scaled = [&](double value, double scale) {
    Words out;
    append_scaled(out, value, scale, low_first);
    return out;
  };
  EXPECT_EQ(int32_at(Words{0x86A0, 0x0001}, 0, low_first), 100000);   // 100.000 mm
  EXPECT_EQ(int32_at(Words{0x7960, 0xFFFE}, 0, low_first), -100000);  // -100.000 mm
  EXPECT_EQ(int32_at(Words{0x0001, 0x86A0}, 0, config::WordOrder::high_first), 100000);
  EXPECT_EQ(scaled(100.0, 1000), (Words{0x86A0, 0x0001}));
  EXPECT_EQ(scaled(-100.0, 1000), (Words{0x7960, 0xFFFE}));
  // Rounded, not truncated (the community code truncates: 12.3456 mm would become 12.345).
  EXPECT_EQ(int32_at(scaled(12.3456, 1000), 0, low_first), 12346);
  EXPECT_EQ(int32_at(scaled(-0.0004, 1000), 0, low_first), 0);
  EXPECT_THROW(scaled(3e6, 1000), std::out_of_range);
}

TEST(HiwinRegisters, PoseWordsAreLowWordFirstAndRounded) {
  config::HiwinConfig map;
  const auto w = words_from_pose({-0.0006, 1.0, 2.5, -180, 0, 90}, map);
  ASSERT_EQ(w.size(), 12u);
  EXPECT_EQ(w[0], 0xFFFF);  // -0.6 um rounds to -1 count: low word 0xFFFF, high 0xFFFF
  EXPECT_EQ(w[1], 0xFFFF);
  EXPECT_EQ(w[2], 1000);
  EXPECT_EQ(w[3], 0);
  EXPECT_EQ(w[6], static_cast<std::uint16_t>((-180000) & 0xFFFF));
  EXPECT_EQ(w[7], 0xFFFD);  // -180000 = 0xFFFD40E0
  const auto back = pose_from_words(w, map);
  EXPECT_DOUBLE_EQ(back.x_mm, -0.001);
  EXPECT_DOUBLE_EQ(back.c_deg, 90);
  map.word_order = config::WordOrder::high_first;
  const auto h = words_from_pose({0, 1.0, 0, 0, 0, 0}, map);
  EXPECT_EQ(h[2], 0);
  EXPECT_EQ(h[3], 1000);
}

TEST(HiwinRegisters, ThePtpBlockHasTheCommunityLayout) {
  config::HiwinConfig map;
  map.ptp_velocity = 30;
  map.ptp_acceleration = 40;
  map.tool_number = 2;
  map.base_number = 3;
  const auto b = ptp_block({100, 200, 300, 180, 0, 90}, map);
  ASSERT_EQ(b.size(), 26u);          // HR201..226
  EXPECT_EQ(b[0], 0);                // HR201 PTP
  EXPECT_EQ(b[1], 1);                // HR202 Cartesian
  EXPECT_EQ(b[2], 100000 & 0xFFFF);  // HR203 X low
  EXPECT_EQ(b[3], 100000 >> 16);     // HR204 X high
  EXPECT_EQ(b[14], 30);              // HR215 velocity
  EXPECT_EQ(b[15], 40);              // HR216 acceleration
  EXPECT_EQ(b[16], 2);               // HR217 tool
  EXPECT_EQ(b[17], 3);               // HR218 base
  EXPECT_TRUE(std::all_of(b.begin() + 18, b.end(), [](std::uint16_t v) { return v == 0; }));
}

TEST(HiwinRobot, ConnectReadsThePoseAndRefusesABusyArm) {
  Cell c;
  {
    HiwinRobot robot(c.map);
    robot.connect();
    EXPECT_NEAR(robot.xyzabc().x_mm, 450, 1e-9);
    EXPECT_TRUE(robot.status().idle);
    EXPECT_EQ(robot.joints_deg()[3], 180);  // the fake's stand-in: J4 = A
  }
  c.fake.set_motion_state(2);
  HiwinRobot robot(c.map);
  try {
    robot.connect();
    FAIL() << "connected to a busy arm";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::fault);
    EXPECT_NE(std::string(e.what()).find("not idle at connect (motion state 2: running)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(c.fake.motions_started(), 0);
}

TEST(HiwinRobot, AMoveRunsTheHardenedMailboxSequence) {
  Cell c;
  HiwinRobot robot(c.map);
  robot.connect();
  c.fake.clear_log();
  const geometry::XyzAbc target{500, 50, 350, 180, 0, 120};
  robot.move_ptp(pose_from_xyzabc(target), 5s);
  const auto p = c.fake.pose();
  EXPECT_NEAR(p.x_mm, 500, 1e-9);
  EXPECT_NEAR(p.c_deg, 120, 1e-9);
  EXPECT_EQ(c.fake.motions_started(), 1);

  // The writes, in order: trigger 0, the block, trigger 1, ..., trigger 0; reads in between.
  std::vector<LoggedRequest> writes;
  for (const auto& r : c.fake.log())
    if (r.function == 0x06 || r.function == 0x10 || r.function == 0x05) writes.push_back(r);
  ASSERT_EQ(writes.size(), 4u);
  EXPECT_EQ(writes[0].address, 200);
  EXPECT_EQ(writes[0].values, std::vector<std::uint16_t>{0});
  EXPECT_EQ(writes[1].function, 0x10);
  EXPECT_EQ(writes[1].address, 201);
  EXPECT_EQ(writes[1].values, ptp_block(target, c.map));
  EXPECT_EQ(writes[2].address, 200);
  EXPECT_EQ(writes[2].values, std::vector<std::uint16_t>{1});
  EXPECT_EQ(writes[3].address, 200);
  EXPECT_EQ(writes[3].values, std::vector<std::uint16_t>{0});
  const auto log = c.fake.log();
  const auto polls = std::count_if(log.begin(), log.end(), [](const LoggedRequest& r) {
    return r.function == 0x04 && r.address == 524;
  });
  EXPECT_GE(polls, 3);  // saw it start, saw it run, saw it end
}

TEST(HiwinRobot, AMoveOverBeforeTheFirstPollIsConfirmedByThePose) {
  Cell c(0.0);  // instant motion
  HiwinRobot robot(c.map);
  robot.connect();
  EXPECT_NO_THROW(robot.move_ptp(pose_from_xyzabc({455, 0, 400, 180, 0, 0}), 2s));
  EXPECT_NEAR(c.fake.pose().x_mm, 455, 1e-9);
}

TEST(HiwinRobot, AnIgnoredTriggerIsAFaultAndSendsStop) {
  Cell c;
  FakeHiwinFaults f;
  f.ignore_trigger = true;
  c.fake.set_faults(f);
  HiwinRobot robot(c.map);
  robot.connect();
  const auto t = Clock::now();
  try {
    robot.move_ptp(pose_from_xyzabc({500, 0, 400, 180, 0, 0}), 5s);
    FAIL() << "no fault";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::fault);
    EXPECT_NE(std::string(e.what()).find("did not start within 300 ms"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(ms_since(t), 300 + 500);
  EXPECT_EQ(c.stop_commands(), 1);
}

TEST(HiwinRobot, AMotionThatNeverEndsTimesOutAtItsDeadlineAndIsStopped) {
  Cell c;
  FakeHiwinFaults f;
  f.never_finish = true;
  c.fake.set_faults(f);
  HiwinRobot robot(c.map);
  robot.connect();
  const auto t = Clock::now();
  try {
    robot.move_ptp(pose_from_xyzabc({500, 0, 400, 180, 0, 0}), 400ms);
    FAIL() << "no timeout";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::timeout);
    EXPECT_NE(std::string(e.what()).find("still moving after 400 ms"), std::string::npos)
        << e.what();
  }
  EXPECT_GE(ms_since(t), 399);
  EXPECT_LT(ms_since(t), 400 + 400);
  EXPECT_EQ(c.fake.stops_executed(), 1);
  EXPECT_EQ(c.fake.motion_state(), 1);
}

TEST(HiwinRobot, AnExceptionDuringAMoveIsAFaultAndSendsStop) {
  Cell c;
  HiwinRobot robot(c.map);
  robot.connect();
  FakeHiwinFaults f;
  f.exception = FakeHiwinFaults::Exception{0x10, 201, 4, 1};
  c.fake.set_faults(f);
  try {
    robot.move_ptp(pose_from_xyzabc({500, 0, 400, 180, 0, 0}), 5s);
    FAIL() << "no fault";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::fault);
    EXPECT_NE(std::string(e.what()).find("refused: write multiple registers (0x10) at address 201: "
                                         "exception 4 (server device failure)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(c.fake.motions_started(), 0);
  EXPECT_EQ(c.stop_commands(), 1);
}

TEST(HiwinRobot, ASlowControllerMidMoveIsALostLinkAndStopFollowsOnceItAnswersAgain) {
  Cell c(1.0);
  HiwinRobot robot(c.map);
  robot.connect();
  std::thread slow([&] {
    std::this_thread::sleep_for(100ms);
    FakeHiwinFaults f;
    f.response_delay = 1000ms;
    c.fake.set_faults(f);
  });
  const auto t = Clock::now();
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 200, 180, 0, 0}), 10s);
    FAIL() << "the slow controller went unnoticed";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::link_lost);
    EXPECT_NE(std::string(e.what()).find("no answer within 200 ms"), std::string::npos) << e.what();
  }
  slow.join();
  EXPECT_LT(ms_since(t), 100 + 200 + 300);
  EXPECT_EQ(c.fake.stops_executed(), 0);  // no STOP gets through while it is slow
  c.fake.set_faults({});
  for (int i = 0; i < 300 && robot.last_recovery().empty(); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_NE(robot.last_recovery().find("STOP sent first"), std::string::npos)
      << robot.last_recovery();
  EXPECT_GE(c.fake.stops_executed(), 1);
  EXPECT_EQ(c.fake.motion_state(), 1);
}

TEST(HiwinRobot, ALinkLostMidMoveIsReportedAtOnceThenStopIsTheFirstRequestAfterReconnecting) {
  Cell c(1.0);  // real time: a 200 mm move takes a second at 20 %
  HiwinRobot robot(c.map);
  robot.connect();
  FakeHiwinFaults f;
  f.drop_after_motion_start = 50ms;
  f.refuse_connections_for = 100ms;
  c.fake.set_faults(f);
  const auto t = Clock::now();
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 200, 180, 0, 0}), 10s);
    FAIL() << "the drop went unnoticed";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::link_lost);
    EXPECT_NE(std::string(e.what()).find("STOP will be the first request"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(ms_since(t),
            50 + 200 + 300);  // the drop + at most one request timeout, with slack for load
  // The background recovery: reconnect (refused for 100 ms), STOP first, state re-read.
  for (int i = 0; i < 300 && robot.last_recovery().empty(); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_FALSE(robot.last_recovery().empty());
  EXPECT_NE(robot.last_recovery().find("STOP sent first; motion state 1 (idle)"), std::string::npos)
      << robot.last_recovery();
  const auto log = c.fake.log();
  const int last_connection = c.fake.connections_accepted();
  EXPECT_GE(last_connection, 2);
  const auto first = std::find_if(log.begin(), log.end(), [&](const LoggedRequest& r) {
    return r.connection == last_connection;
  });
  ASSERT_NE(first, log.end());
  EXPECT_TRUE(Cell::is_stop_command(*first));
  EXPECT_EQ(c.fake.stops_executed(), 1);
  // Never resumed: the arm stopped short and stays there.
  const double z = c.fake.pose().z_mm;
  EXPECT_GT(z, 201);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(c.fake.pose().z_mm, z);
  EXPECT_EQ(c.fake.motions_started(), 1);
}

TEST(HiwinRobot, AStopRefusedAfterEveryReconnectStillBacksOff) {
  Cell c;
  c.map.backoff_initial = 50ms;
  c.map.backoff_max = 2000ms;
  HiwinRobot robot(c.map);
  robot.connect();
  // From now on the controller answers the STOP command with an exception (illegal data value).
  FakeHiwinFaults f;
  f.exception = FakeHiwinFaults::Exception{0x06, 201, 3, -1};
  c.fake.set_faults(f);
  c.fake.drop_connections();
  EXPECT_THROW((void)robot.motion_state(), RobotError);  // the drop seen: recovery starts
  const int before = c.fake.connections_accepted();
  std::this_thread::sleep_for(1500ms);
  // 50, 100, 200, 400, 800 ms apart: about 5 attempts in 1.5 s (before the fix: hundreds).
  const int attempts = c.fake.connections_accepted() - before;
  EXPECT_GE(attempts, 2);
  EXPECT_LE(attempts, 8);
}

TEST(ModbusClient, AnAddressNeedsNoResolverAndANameIsBoundedByTheConnectDeadline) {
  modbus::ClientOptions o;
  o.host = "parapick-unresolvable.invalid";  // may fail at once or hang; both within the deadline
  o.port = 1;
  o.connect_timeout = 300ms;
  modbus::Client c(o);
  const auto t = Clock::now();
  EXPECT_THROW(c.connect(), modbus::LinkError);
  EXPECT_LT(ms_since(t), 300 + 700);  // slack for a loaded machine; unbounded before
}

TEST(HiwinRobot, ASilentControllerIsALostLinkWithinTheRequestTimeout) {
  Cell c;
  HiwinRobot robot(c.map);
  robot.connect();
  FakeHiwinFaults f;
  f.silent = true;
  c.fake.set_faults(f);
  const auto t = Clock::now();
  try {
    robot.base_T_tool();
    FAIL() << "no error";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::link_lost);
    EXPECT_NE(std::string(e.what()).find("no answer within 200 ms"), std::string::npos) << e.what();
  }
  EXPECT_LT(ms_since(t), 200 + 300);
}

TEST(HiwinRobot, TheGripperWritesItsCoilAndNeverTheTrigger) {
  Cell c;
  c.map.gripper_do = 3;
  HiwinRobot robot(c.map);
  robot.connect();
  c.fake.clear_log();
  robot.set_gripper(true, 1s);
  EXPECT_TRUE(c.fake.coil(302));
  EXPECT_TRUE(robot.status().gripper_closed);
  robot.set_gripper(false, 1s);
  EXPECT_FALSE(c.fake.coil(302));
  EXPECT_EQ(c.trigger_writes(), 0);
  EXPECT_EQ(c.fake.motions_started(), 0);
}

TEST(HiwinRobot, APartStillSensedAfterOpeningIsAFault) {
  Cell c;
  c.map.part_present_di = 5;
  c.fake.set_discrete_input(304, true);
  HiwinRobot robot(c.map);
  robot.connect();
  EXPECT_NO_THROW(robot.set_gripper(true, 1s));
  EXPECT_THROW(robot.set_gripper(false, 1s), RobotError);
}

TEST(HiwinRobot, StopFromAnotherThreadHaltsAMove) {
  Cell c(1.0);
  HiwinRobot robot(c.map);
  robot.connect();
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    robot.stop();
  });
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 200, 180, 0, 0}), 10s);
    FAIL() << "the move was not stopped";
  } catch (const RobotError& e) {
    EXPECT_NE(std::string(e.what()).find("stopped on request"), std::string::npos) << e.what();
  }
  stopper.join();
  EXPECT_GE(c.fake.stops_executed(), 1);
  EXPECT_GT(c.fake.pose().z_mm, 300);
}

TEST(HiwinRobot, StopIsStickyUntilReleaseAndARefusedMoveWritesNothing) {
  Cell c;
  HiwinRobot robot(c.map);
  robot.connect();
  robot.stop();
  c.fake.clear_log();
  const int motions = c.fake.motions_started();
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 300, 180, 0, 0}), 5s);
    FAIL() << "a move after stop() went through";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::stopped) << e.what();
  }
  EXPECT_THROW(robot.set_gripper(true, 1s), RobotError);
  EXPECT_EQ(c.trigger_writes(), 0);
  EXPECT_FALSE(c.fake.coil(302));
  EXPECT_EQ(c.fake.motions_started(), motions);
  robot.release();
  robot.move_ptp(pose_from_xyzabc({450, 0, 300, 180, 0, 0}), 5s);
  EXPECT_EQ(c.fake.motions_started(), motions + 1);
}

TEST(HiwinRobot, ANonFiniteTargetWritesNothing) {
  Cell c;
  HiwinRobot robot(c.map);
  robot.connect();
  c.fake.clear_log();
  geometry::Pose bad = pose_from_xyzabc({450, 0, 300, 180, 0, 0});
  bad.translation().z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(robot.move_ptp(bad, 5s), RobotError);
  EXPECT_EQ(c.trigger_writes(), 0);
  EXPECT_EQ(c.fake.log().size(), 0u);
}

TEST(HiwinRobot, AnArmHaltedFromOutsideIsAStopNotAFault) {
  Cell c(1.0);
  HiwinRobot robot(c.map);
  robot.connect();
  HiwinRobot other(c.map);  // `parapick robot stop` from another process
  other.connect(false);
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    other.stop();
  });
  try {
    robot.move_ptp(pose_from_xyzabc({450, 0, 200, 180, 0, 0}), 10s);
    FAIL() << "the move was not halted";
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::stopped) << e.what();
  }
  stopper.join();
}

TEST(HiwinRobot, WhatTheMapCannotDoIsSaidSo) {
  Cell c;
  HiwinRobot robot(c.map);
  for (auto call :
       {+[](HiwinRobot& r) { r.set_servo(true); }, +[](HiwinRobot& r) { r.set_speed_override(50); },
        +[](HiwinRobot& r) { (void)r.alarms(); }}) {
    try {
      call(robot);
      FAIL();
    } catch (const RobotError& e) {
      EXPECT_EQ(e.kind(), RobotError::Kind::not_supported);
      EXPECT_NE(std::string(e.what()).find("not supported by this register map"),
                std::string::npos);
    }
  }
}

// What the driver tells the metrics port (parapick_robot_link_up, _reconnects_total,
// parapick_modbus_request_seconds): a recorder here, the Prometheus registry in the daemon.
class LinkFigures final : public ports::NoMetrics {
 public:
  void robot_reconnect() noexcept override { ++reconnects; }
  void robot_link(bool up) noexcept override {
    std::lock_guard lock(mutex);
    link.push_back(up);
  }
  void modbus_request(double seconds) noexcept override {
    std::lock_guard lock(mutex);
    requests.push_back(seconds);
  }

  std::vector<bool> link_changes() {
    std::lock_guard lock(mutex);
    return link;
  }
  std::vector<double> request_times() {
    std::lock_guard lock(mutex);
    return requests;
  }
  std::atomic<int> reconnects{0};

 private:
  std::mutex mutex;
  std::vector<bool> link;
  std::vector<double> requests;
};

TEST(HiwinRobot, TheLinkFiguresFollowTheWire) {
  Cell c(1.0);
  LinkFigures figures;
  HiwinRobot robot(c.map, figures);
  robot.connect();
  robot.move_ptp(pose_from_xyzabc({400, 0, 300, 180, 0, 0}), 10s);
  // One round trip timed per request the controller answered, each within the request timeout.
  const auto times = figures.request_times();
  EXPECT_EQ(times.size(), c.fake.log().size());
  EXPECT_TRUE(std::all_of(times.begin(), times.end(), [](double t) { return t > 0 && t < 0.2; }));
  EXPECT_EQ(figures.link_changes(), std::vector<bool>{true});
  EXPECT_EQ(figures.reconnects, 0);

  FakeHiwinFaults f;
  f.drop_after_motion_start = 50ms;
  f.refuse_connections_for = 100ms;
  c.fake.set_faults(f);
  EXPECT_THROW(robot.move_ptp(pose_from_xyzabc({450, 0, 200, 180, 0, 0}), 10s), RobotError);
  for (int i = 0; i < 300 && figures.reconnects == 0; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(figures.reconnects, 1);
  EXPECT_EQ(figures.link_changes(), (std::vector<bool>{true, false, true}));  // up, lost, back
}

TEST(HiwinRobot, NoControllerIsALostLinkNamingTheAddress) {
  config::HiwinConfig map;
  {
    Cell gone;
    map = gone.map;
  }
  HiwinRobot robot(map);
  try {
    robot.connect();
    FAIL();
  } catch (const RobotError& e) {
    EXPECT_EQ(e.kind(), RobotError::Kind::link_lost);
    EXPECT_NE(std::string(e.what()).find("cannot connect to the controller at 127.0.0.1:"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace parapick::hiwin
