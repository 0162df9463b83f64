// HiwinRobot: the Robot port on a HIWIN HRSS controller over Modbus TCP, using the register map of
// the cell file's `hiwin:` section (lib/config/hiwin_config.hpp, defaults from shared/HIWIN.md).
//
// Safety contract:
//   - connect() reads the pose and the motion state and refuses (RobotError fault) unless idle.
//   - A move is the hardened mailbox sequence: trigger := 0, PTP block, trigger := 1, wait for the
//     motion to start (start_timeout), wait for it to end (length / expected speed + margin, capped
//     by the caller's deadline), trigger := 0, read the pose back and compare it with the target.
//     Any failure once the mailbox is written sends STOP before the error is thrown.
//   - The trigger register is written only by a move and by STOP; the gripper writes only its coil.
//   - stop() is sticky (the port's contract): a move or gripper command after it is refused before
//     any write until release(); a command's check and writes and stop()'s STOP never interleave. A
//     target that is not finite is refused before any register is written. An arm that halts short
//     of its target without our STOP (pendant, emergency stop, `parapick robot stop`) throws
//     RobotError(stopped).
//   - On any link fault the call throws RobotError(link_lost) as soon as the fault is seen (within
//     request_timeout). The driver then reconnects in the background with a capped backoff; on
//     every reconnection STOP is the first request sent, then the motion state is re-read and
//     reported (last_recovery()). A move is never resumed: the caller decides what to do next.
//   - What the map has no address for (servo, speed override, alarms) throws
//     RobotError(not_supported) with "not supported by this register map".
// Units: mm and radians in Pose; degrees only in XyzAbc and joints_deg (the controller's units).
// Thread-safety: one caller at a time, as the port says; stop() may come from any thread (the
// Modbus client serialises requests, so STOP goes out between two polls of a running move).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "drivers/modbus/client.hpp"
#include "lib/config/hiwin_config.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "lib/ports/metrics.hpp"
#include "lib/ports/robot.hpp"

namespace parapick::hiwin {

/// The motion state register's values (shared/HIWIN.md); anything but idle is busy.
std::string motion_state_name(int state, int idle_value = 1);

class HiwinRobot final : public ports::Robot {
 public:
  /// `metrics`: the link's figures (parapick_robot_link_up, reconnects, each Modbus request's
  /// round trip); must outlive the robot.
  explicit HiwinRobot(config::HiwinConfig map, ports::Metrics& metrics = ports::no_metrics());
  ~HiwinRobot() override;

  /// Connects and reads the pose and motion state; unless `require_idle` is false (status, stop),
  /// refuses a busy arm. Throws RobotError (link_lost; fault when busy).
  void connect(bool require_idle = true);

  geometry::Pose base_T_tool() override;
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;
  void stop() noexcept override;
  void release() noexcept override;
  ports::RobotStatus status() override;

  /// The pose as the controller spells it (mm, degrees).
  geometry::XyzAbc xyzabc();
  std::array<double, 6> joints_deg();
  int motion_state();
  /// DIn of the controller. Throws RobotError.
  bool digital_input(int n);

  // What this register map cannot do; each throws RobotError(not_supported).
  [[noreturn]] void set_servo(bool on);
  [[noreturn]] void set_speed_override(int percent);
  [[noreturn]] std::string alarms();

  /// Round trip of the last Modbus request.
  std::chrono::nanoseconds link_latency() const { return client_.last_round_trip(); }
  /// What happened at the last reconnection after a link fault (empty if none yet).
  std::string last_recovery() const;
  /// STOP commands sent so far (explicit, after failures, and after reconnecting).
  int stops_sent() const { return stops_sent_; }
  const config::HiwinConfig& map() const { return map_; }

 private:
  template <typename F>
  auto guarded(const std::string& what, F&& f) -> decltype(f());
  void send_stop(modbus::Client& c);
  void stop_quietly() noexcept;
  [[noreturn]] void link_fault(const std::string& what, const modbus::LinkError& e);
  void recovery_loop();
  void wait_move(const geometry::XyzAbc& target,
                 std::chrono::steady_clock::time_point finish_deadline,
                 std::chrono::milliseconds deadline);

  config::HiwinConfig map_;
  ports::Metrics& metrics_;
  modbus::Client client_;
  std::atomic<int> stops_sent_{0};
  std::atomic<bool> stop_requested_{false};
  // Held for a command's check-and-write (the PTP mailbox, the gripper coil) and by stop() for its
  // STOP. Lock order: command_mutex_ before the client's; the connect hook takes only the client's.
  std::mutex command_mutex_;
  std::atomic<bool> gripper_closed_{false};

  // Lock order: the client's mutex may be held when report_mutex_ is taken (the connect hook);
  // recovery_mutex_ is never held while the client's is taken.
  mutable std::mutex recovery_mutex_;  // recovering_, quit_, recovery_thread_
  std::condition_variable recovery_cv_;
  bool recovering_ = false;
  bool quit_ = false;
  mutable std::mutex report_mutex_;
  std::string last_recovery_;
  std::thread recovery_thread_;
};

}  // namespace parapick::hiwin
