// The Modbus client and the HIWIN driver against an implementation we did not write: Debian's
// python3-pymodbus serving the HIWIN register map (tests/peers/pymodbus_hiwin.py).
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "drivers/hiwin/hiwin_robot.hpp"
#include "drivers/hiwin/register_codec.hpp"
#include "drivers/modbus/client.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/peer_process.hpp"

namespace parapick::testing {
namespace {

using namespace std::chrono_literals;

class PyModbus : public ::testing::Test {
 protected:
  // One server for the suite: python starts in about a second.
  static void SetUpTestSuite() {
    try {
      peer_ = std::make_unique<PeerProcess>(std::vector<std::string>{
          "/usr/bin/python3", "-u", PARAPICK_SOURCE_DIR "/tests/peers/pymodbus_hiwin.py"});
    } catch (const std::exception& e) {
      why_not_ = e.what();
    }
  }
  static void TearDownTestSuite() { peer_.reset(); }
  // The independent peer is the driver's strongest evidence: under CI it must run, never skip.
  void SetUp() override {
    if (peer_) return;
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true")
      FAIL() << "the pymodbus peer did not start (CI=true): " << why_not_;
    GTEST_SKIP() << "the pymodbus peer did not start (outside CI, skipped): " << why_not_;
  }
  static inline std::string why_not_;
  static modbus::ClientOptions options() {
    modbus::ClientOptions o;
    o.port = peer_->port();
    o.request_timeout = 2000ms;  // python under the sanitizer build's load
    return o;
  }
  static config::HiwinConfig map() {
    config::HiwinConfig m;
    m.host = "127.0.0.1";
    m.port = peer_->port();
    m.request_timeout = 2000ms;
    m.gripper_time = 0ms;
    m.start_timeout = 100ms;
    return m;
  }
  static std::unique_ptr<PeerProcess> peer_;
};
std::unique_ptr<PeerProcess> PyModbus::peer_;

TEST_F(PyModbus, EveryFunctionCodeRoundTrips) {
  modbus::Client c(options());
  c.write_register(1000, 0xBEEF);          // 0x06
  c.write_registers(1001, {1, 2, 65535});  // 0x10
  EXPECT_EQ(c.read_holding_registers(1000, 4),
            (std::vector<std::uint16_t>{0xBEEF, 1, 2, 65535}));  // 0x03
  c.write_coil(300, true);                                       // 0x05
  c.write_coil(302, true);
  EXPECT_EQ(c.read_coils(300, 3), (std::vector<bool>{true, false, true}));  // 0x01
  const auto di = c.read_discrete_inputs(300, 10);                          // 0x02
  EXPECT_EQ(
      di, (std::vector<bool>{false, false, false, false, false, false, false, false, false, true}));
  EXPECT_EQ(c.read_input_registers(524, 1), std::vector<std::uint16_t>{1});  // 0x04
  c.write_coil(300, false);
  c.write_coil(302, false);
}

TEST_F(PyModbus, ReadingPastTheMapIsAnIllegalAddressException) {
  modbus::Client c(options());
  try {
    c.read_input_registers(1995, 12);
    FAIL() << "no exception";
  } catch (const modbus::ExceptionResponse& e) {
    EXPECT_EQ(e.function(), modbus::Function::read_input_registers);
    EXPECT_EQ(e.address(), 1995);
    EXPECT_EQ(e.code(), 2);
  }
  EXPECT_EQ(c.read_input_registers(524, 1).at(0), 1);  // the link survives it
}

TEST_F(PyModbus, TheDriverReadsThePoseAndJointsAndMoves) {
  hiwin::HiwinRobot robot(map());
  robot.connect();
  const auto p = robot.xyzabc();
  EXPECT_DOUBLE_EQ(p.x_mm, 450);
  EXPECT_DOUBLE_EQ(p.a_deg, 180);
  const auto j = robot.joints_deg();
  EXPECT_DOUBLE_EQ(j[2], -20);  // a negative int32 across two registers
  const geometry::XyzAbc target{512.345, -67.891, 321.5, 179.5, -1.25, 91.125};
  robot.move_ptp(geometry::pose_from_xyzabc(target), 5s);
  const auto q = robot.xyzabc();
  EXPECT_NEAR(q.x_mm, target.x_mm, 1e-9);
  EXPECT_NEAR(q.y_mm, target.y_mm, 1e-9);
  EXPECT_NEAR(q.b_deg, target.b_deg, 1e-9);
  EXPECT_NEAR(q.c_deg, target.c_deg, 1e-9);
  robot.set_gripper(true, 1s);
  modbus::Client c(options());
  EXPECT_TRUE(c.read_coils(300, 1).at(0));
  robot.set_gripper(false, 1s);
  EXPECT_FALSE(c.read_coils(300, 1).at(0));
  EXPECT_EQ(c.read_holding_registers(200, 1).at(0), 0);  // the trigger is left reset
  robot.move_ptp(geometry::pose_from_xyzabc({450, 0, 400, 180, 0, 0}), 5s);
}

TEST_F(PyModbus, StopGoesThroughTheMailbox) {
  hiwin::HiwinRobot robot(map());
  robot.connect(false);
  robot.stop();
  EXPECT_EQ(robot.stops_sent(), 1);
  modbus::Client c(options());
  EXPECT_EQ(c.read_holding_registers(201, 1).at(0), 6);
  EXPECT_EQ(c.read_input_registers(200, 1).at(0), 1);  // the peer ran it
}

}  // namespace
}  // namespace parapick::testing
