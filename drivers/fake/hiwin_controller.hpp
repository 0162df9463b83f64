// A fake HIWIN HRSS controller: a real Modbus TCP server on a loopback port serving the register
// map of a `hiwin:` section, with simulated motion and injectable faults. It is what the HIWIN
// driver's tests, the benchmarks and `parapick-fake-hiwin` run against.
//
// Behaviour (the community map of shared/HIWIN.md):
//   - a 0 -> 1 write on the trigger register executes the mailbox command: PTP (Cartesian target)
//     starts a motion that takes max(distance / speed_mm_s, angle / speed_deg_s) * 100 / velocity%
//     * time_scale; STOP halts the arm where it is. The motion state reads 2 while moving, else 1.
//   - the pose registers follow the motion (linear in position, slerp in orientation); the joint
//     registers hold a stand-in (J1 = atan2(y, x), J2 = z / 10, J3 = 0, J4..J6 = A, B, C): the fake
//     has no kinematics.
//   - coils, discrete inputs and registers exist at every address; writes are stored.
//   - the last mailbox result is in the input register 200 (1 = accepted, 0 = refused).
// Faults (set at any time, thread-safe): slow answers, answers split into single bytes, exception
// answers for one function and address, wrong transaction or unit id, every connection dropped some
// milliseconds after a motion starts (motion continues), new connections refused for a while, a
// motion that never finishes, a trigger that is ignored.
// Every request is logged (bounded) with its connection number for tests to inspect.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/config/hiwin_config.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::drivers {

struct FakeHiwinFaults {
  std::chrono::milliseconds response_delay{0};
  bool fragment = false;  ///< send each answer one byte at a time
  struct Exception {
    std::uint8_t function = 0;  ///< 0: any
    std::uint16_t address = 0;
    std::uint8_t code = 2;
    int count = -1;  ///< how many answers get it; -1: all
  };
  std::optional<Exception> exception;
  bool wrong_transaction = false;
  bool wrong_unit = false;
  std::optional<std::chrono::milliseconds> drop_after_motion_start;  ///< once, at the next motion
  std::chrono::milliseconds refuse_connections_for{0};               ///< after a drop
  bool never_finish = false;
  bool ignore_trigger = false;
  bool silent = false;  ///< read requests, never answer
};

struct FakeHiwinOptions {
  std::uint16_t port = 0;  ///< 0: any free port (see port())
  double time_scale = 1.0;
  double speed_mm_s = 1000.0;  ///< at velocity 100 %
  double speed_deg_s = 300.0;
  geometry::XyzAbc start{450, 0, 400, 180, 0, 0};
  int motion_state_at_start = 1;
  /// When set: every command that reaches the arm — each trigger 0 -> 1 edge with the mailbox's
  /// command (ptp, stop, other) and each coil write (the gripper) — is appended to this file as a
  /// JSON line at once, so that a test in another process counts what reached the wire.
  std::string command_log;
};

struct LoggedRequest {
  int connection = 0;
  std::uint8_t function = 0;
  std::uint16_t address = 0;
  std::uint16_t quantity = 0;
  std::vector<std::uint16_t> values;  ///< writes (a coil: 1 or 0)
};

class FakeHiwinController {
 public:
  FakeHiwinController(config::HiwinConfig map, const FakeHiwinOptions& options);
  ~FakeHiwinController();
  FakeHiwinController(const FakeHiwinController&) = delete;
  FakeHiwinController& operator=(const FakeHiwinController&) = delete;

  /// Binds 127.0.0.1 and serves on a thread of its own. Throws std::runtime_error when the port
  /// is taken.
  void start();
  /// Runs the server on the calling thread until shutdown() (the standalone program).
  void run();
  /// Stops serving and closes every connection; idempotent. Not from the server's own thread.
  void shutdown();
  /// Makes run() return (safe from any thread, e.g. a signal watcher); then call shutdown().
  void request_shutdown();
  std::uint16_t port() const;

  void set_faults(const FakeHiwinFaults& faults);
  /// Closes every open connection now (a cable pulled).
  void drop_connections();

  geometry::XyzAbc pose() const;
  int motion_state() const;
  bool coil(std::uint16_t address) const;
  void set_discrete_input(std::uint16_t address, bool on);
  void set_motion_state(int state);  ///< e.g. a busy arm at connect
  int motions_started() const;
  int stops_executed() const;
  int connections_accepted() const;
  std::vector<LoggedRequest> log() const;
  void clear_log();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace parapick::drivers
