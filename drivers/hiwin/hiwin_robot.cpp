#include "drivers/hiwin/hiwin_robot.hpp"

#include <fmt/format.h>

#include <cmath>

#include "drivers/hiwin/register_codec.hpp"
#include "lib/common/log.hpp"

namespace {
const parapick::log::Part hiwin_log("hiwin");  // lib/common/log.hpp
}  // namespace

namespace parapick::hiwin {

using ports::RobotError;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

std::string describe(const geometry::XyzAbc& p) {
  return fmt::format("[{:.3f}, {:.3f}, {:.3f} mm; {:.3f}, {:.3f}, {:.3f} deg]", p.x_mm, p.y_mm,
                     p.z_mm, p.a_deg, p.b_deg, p.c_deg);
}

/// Position (mm) and rotation angle (degrees) between two controller poses.
std::pair<double, double> pose_error(const geometry::XyzAbc& a, const geometry::XyzAbc& b) {
  const geometry::Pose pa = geometry::pose_from_xyzabc(a), pb = geometry::pose_from_xyzabc(b);
  const double mm = (pa.translation() - pb.translation()).norm();
  return {mm, geometry::rad_to_deg(geometry::rotation_angle_between(pa.rotation(), pb.rotation()))};
}

// The pose block, in one request.
geometry::XyzAbc read_pose(modbus::Client& c, const config::HiwinConfig& map) {
  return pose_from_words(c.read_input_registers(map.registers.pose, config::kPoseWords), map);
}

}  // namespace

std::string motion_state_name(int state, int idle_value) {
  if (state == idle_value) return "idle";
  switch (state) {
    case 2:
      return "running";
    case 3:
      return "hold";
    case 4:
      return "delay";
    default:
      return "busy";
  }
}

// The client takes the link part of the map as it is.
HiwinRobot::HiwinRobot(config::HiwinConfig map, ports::Metrics& metrics)
    : map_(std::move(map)),
      metrics_(metrics),
      client_(static_cast<const common::ModbusLink&>(map_)) {
  client_.on_request([this](std::chrono::nanoseconds rtt) {
    metrics_.modbus_request(std::chrono::duration<double>(rtt).count());
  });
  client_.on_connect([this](modbus::Client& raw, int connection) {
    if (connection == 1) {  // the first connection: connect() checks the state instead
      metrics_.robot_link(true);
      return;
    }
    // Whether a dropped connection stopped the arm is unknown (shared/HIWIN.md): STOP first.
    send_stop(raw);
    const int state = raw.read_input_registers(map_.registers.motion_state, 1).at(0);
    const auto pose = read_pose(raw, map_);
    const std::string report = fmt::format(
        "reconnected to {}:{} (connection {}): STOP sent first; motion state {} ({}); pose {}",
        map_.host, map_.port, connection, state, motion_state_name(state, map_.motion_idle),
        describe(pose));
    hiwin_log->warn("{}", report);
    // Up, and reconnected, only once the controller answered STOP and the reads: a connection that
    // is reset during them is another failed attempt, not a reconnect.
    metrics_.robot_reconnect();
    metrics_.robot_link(true);
    // Its own mutex: this runs under the client's lock, and nothing may take the client's lock
    // while holding this one.
    std::lock_guard lock(report_mutex_);
    last_recovery_ = report;
  });
}

HiwinRobot::~HiwinRobot() {
  {
    std::lock_guard lock(recovery_mutex_);
    quit_ = true;
  }
  recovery_cv_.notify_all();
  if (recovery_thread_.joinable()) recovery_thread_.join();
}

std::string HiwinRobot::last_recovery() const {
  std::lock_guard lock(report_mutex_);
  return last_recovery_;
}

template <typename F>
auto HiwinRobot::guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const modbus::LinkError& e) {
    link_fault(what, e);
  } catch (const modbus::ExceptionResponse& e) {
    throw RobotError(RobotError::Kind::fault,
                     fmt::format("{}: the controller refused: {}", what, e.what()));
  }
}

void HiwinRobot::link_fault(const std::string& what, const modbus::LinkError& e) {
  metrics_.robot_link(false);
  const bool had_link = client_.connections() > 0;
  if (had_link) {
    std::lock_guard lock(recovery_mutex_);
    if (!recovering_ && !quit_) {
      recovering_ = true;
      if (recovery_thread_.joinable()) recovery_thread_.join();
      recovery_thread_ = std::thread([this] { recovery_loop(); });
    }
  }
  throw RobotError(
      RobotError::Kind::link_lost,
      fmt::format("{}: link to the controller lost: {}{}", what, e.what(),
                  had_link ? "; reconnecting, and STOP will be the first request sent" : ""));
}

void HiwinRobot::recovery_loop() {
  // A controller that stays away is one condition, not one warning per attempt: the first, then a
  // count every 10 s.
  log::RepeatLimiter failures(std::chrono::seconds(10));
  for (;;) {
    const auto wait = client_.reconnect_wait();  // the client's lock, never under recovery_mutex_
    {
      std::unique_lock lock(recovery_mutex_);
      recovery_cv_.wait_for(lock, wait, [this] { return quit_; });
      if (quit_) break;
    }
    try {
      client_.connect();  // the connect hook sends STOP and re-reads the state
      if (failures.suppressed() > 0)
        hiwin_log->warn("reconnected after {} more failed attempts", failures.suppressed());
      break;
    } catch (const std::exception& e) {
      // One key for every failure: the error text (refused, timed out) may change attempt by
      // attempt.
      if (auto line = failures.note("reconnecting", fmt::format("reconnecting: {}", e.what()),
                                    Clock::now()))
        hiwin_log->warn("{}", *line);
    }
  }
  std::lock_guard lock(recovery_mutex_);
  recovering_ = false;
}

void HiwinRobot::send_stop(modbus::Client& c) {
  // The command first, so that whatever the trigger does next runs STOP and never the last move;
  // then a clean 0 -> 1 edge, then back to 0.
  c.write_register(map_.registers.command, map_.commands.stop);
  c.write_register(map_.registers.trigger, 0);
  c.write_register(map_.registers.trigger, 1);
  c.write_register(map_.registers.trigger, 0);
  ++stops_sent_;
}

void HiwinRobot::stop_quietly() noexcept {
  try {
    send_stop(client_);
  } catch (const std::exception& e) {
    hiwin_log->error("STOP could not be sent: {}", e.what());
  }
}

void HiwinRobot::connect(bool require_idle) {
  guarded("connect", [&] {
    client_.connect();
    const int state = client_.read_input_registers(map_.registers.motion_state, 1).at(0);
    const auto pose = read_pose(client_, map_);
    hiwin_log->info("connected to {}:{}; motion state {}; pose {}", map_.host, map_.port, state,
                    describe(pose));
    if (require_idle && state != map_.motion_idle)
      throw RobotError(RobotError::Kind::fault,
                       fmt::format("the arm is not idle at connect (motion state {}: {}); parapick "
                                   "starts only from idle: "
                                   "let it finish or send `parapick robot stop`",
                                   state, motion_state_name(state, map_.motion_idle)));
  });
}

int HiwinRobot::motion_state() {
  return guarded("read motion state", [&] {
    return int(client_.read_input_registers(map_.registers.motion_state, 1).at(0));
  });
}

geometry::XyzAbc HiwinRobot::xyzabc() {
  return guarded("read pose", [&] { return read_pose(client_, map_); });
}

geometry::Pose HiwinRobot::base_T_tool() {
  return geometry::pose_from_xyzabc(xyzabc());
}

std::array<double, 6> HiwinRobot::joints_deg() {
  return guarded("read joints", [&] {
    const auto words = client_.read_input_registers(map_.registers.joints, config::kJointWords);
    return joints_from_words(words, map_);
  });
}

bool HiwinRobot::digital_input(int n) {
  return guarded(fmt::format("read DI{}", n), [&] {
    return bool(
        client_.read_discrete_inputs(static_cast<std::uint16_t>(map_.registers.di_base + n - 1), 1)
            .at(0));
  });
}

void HiwinRobot::move_ptp(const geometry::Pose& base_T_tool, milliseconds deadline) {
  const geometry::XyzAbc target = geometry::xyzabc_from_pose(base_T_tool);
  const std::string what = "move to " + describe(target);
  if (!base_T_tool.matrix().allFinite() ||
      !std::isfinite(target.x_mm + target.y_mm + target.z_mm + target.a_deg + target.b_deg +
                     target.c_deg))
    throw RobotError(RobotError::Kind::fault,
                     what + ": refused: the target is not a finite pose; nothing sent");
  if (stop_requested_)
    throw RobotError(RobotError::Kind::stopped,
                     what + ": refused: STOP was requested and not released");
  bool writing = false;  // from the first mailbox write on, any failure sends STOP
  try {
    guarded(what, [&] {
      const auto t0 = Clock::now();
      const int state = client_.read_input_registers(map_.registers.motion_state, 1).at(0);
      if (state != map_.motion_idle)
        throw RobotError(RobotError::Kind::fault,
                         fmt::format("{}: refused: the arm is not idle (motion state {}: {})", what,
                                     state, motion_state_name(state, map_.motion_idle)));
      const auto from = read_pose(client_, map_);
      const auto [mm, deg] = pose_error(from, target);
      const double expected_s =
          std::max(mm / map_.expected_speed_mm_s, deg / map_.expected_speed_deg_s);
      const auto allowed = std::min(
          deadline, std::chrono::ceil<milliseconds>(std::chrono::duration<double>(expected_s)) +
                        map_.finish_margin);
      {
        // The check and the three mailbox writes as one step against stop(): its STOP can neither
        // be overwritten by our block nor have its trigger edge start our PTP.
        std::lock_guard command(command_mutex_);
        if (stop_requested_)
          throw RobotError(RobotError::Kind::stopped,
                           what + ": refused: STOP was requested and not released");
        writing = true;
        client_.write_register(map_.registers.trigger, 0);
        client_.write_registers(map_.registers.command, ptp_block(target, map_));
        client_.write_register(map_.registers.trigger, 1);
      }
      wait_move(target, t0 + allowed, allowed);
    });
  } catch (const RobotError& e) {
    // A link fault sends STOP on reconnecting; any other failure once the mailbox was touched
    // sends it now (harmless if the arm never started), a requested stop included: its own STOP
    // may have gone out before our trigger.
    if (writing && e.kind() != RobotError::Kind::link_lost) stop_quietly();
    throw;
  }
}

void HiwinRobot::wait_move(const geometry::XyzAbc& target, Clock::time_point finish_deadline,
                           milliseconds allowed) {
  const std::string what = "move to " + describe(target);
  const auto start_deadline = Clock::now() + map_.start_timeout;
  auto state = [&] {
    return int(client_.read_input_registers(map_.registers.motion_state, 1).at(0));
  };
  bool started = false;
  int s = map_.motion_idle;
  for (;;) {
    s = state();
    if (s != map_.motion_idle) {
      started = true;
      break;
    }
    if (stop_requested_ || Clock::now() >= start_deadline) break;
    // A short move may be over before the first poll: the pose at the target says so.
    const auto [mm, deg] = pose_error(read_pose(client_, map_), target);
    if (mm <= map_.arrive_tolerance_mm && deg <= map_.arrive_tolerance_deg) break;
    std::this_thread::sleep_for(map_.poll_interval);
  }
  while (started && s != map_.motion_idle && !stop_requested_) {
    if (Clock::now() >= finish_deadline)
      throw RobotError(
          RobotError::Kind::timeout,
          fmt::format("{}: still moving after {} ms (motion state {}: {}); STOP sent", what,
                      allowed.count(), s, motion_state_name(s, map_.motion_idle)));
    std::this_thread::sleep_for(map_.poll_interval);
    s = state();
  }
  client_.write_register(map_.registers.trigger, 0);
  if (stop_requested_) throw RobotError(RobotError::Kind::stopped, what + ": stopped on request");
  const auto actual = read_pose(client_, map_);
  const auto [mm, deg] = pose_error(actual, target);
  if (mm > map_.arrive_tolerance_mm || deg > map_.arrive_tolerance_deg) {
    if (!started)
      throw RobotError(RobotError::Kind::fault,
                       fmt::format("{}: the motion did not start within {} ms (trigger ignored?) "
                                   "and the tool is {:.3f} mm, "
                                   "{:.3f} deg from the target at {}; STOP sent",
                                   what, map_.start_timeout.count(), mm, deg, describe(actual)));
    // Halted short of the target without our STOP: the pendant, an emergency stop or another
    // program (parapick robot stop). Treated as a stop, never as something to retry.
    throw RobotError(RobotError::Kind::stopped,
                     fmt::format("{}: the arm stopped {:.3f} mm, {:.3f} deg from the target "
                                 "(tolerance {} mm, {} deg) at {}; "
                                 "STOP sent",
                                 what, mm, deg, map_.arrive_tolerance_mm, map_.arrive_tolerance_deg,
                                 describe(actual)));
  }
}

void HiwinRobot::set_gripper(bool closed, milliseconds deadline) {
  const int n = map_.gripper_do;
  const std::string what = fmt::format("{} the gripper (DO{})", closed ? "close" : "open", n);
  if (stop_requested_)
    throw RobotError(RobotError::Kind::stopped,
                     what + ": refused: STOP was requested and not released");
  // Only the coil: writing the trigger here would re-run the last mailbox command
  // (shared/HIWIN.md).
  guarded(what, [&] {
    std::lock_guard command(command_mutex_);  // never after a STOP that came first
    if (stop_requested_)
      throw RobotError(RobotError::Kind::stopped,
                       what + ": refused: STOP was requested and not released");
    client_.write_coil(static_cast<std::uint16_t>(map_.registers.do_base + n - 1),
                       closed == map_.gripper_closed_when_on);
  });
  gripper_closed_ = closed;
  if (map_.gripper_time > deadline) {
    std::this_thread::sleep_for(deadline);
    throw RobotError(RobotError::Kind::timeout,
                     fmt::format("{}: the gripper needs {} ms, more than the deadline of {} ms",
                                 what, map_.gripper_time.count(), deadline.count()));
  }
  std::this_thread::sleep_for(map_.gripper_time);
  if (map_.part_present_di) {
    const bool present = digital_input(*map_.part_present_di);
    if (!closed && present)
      throw RobotError(
          RobotError::Kind::fault,
          fmt::format("{}: DI{} still reports a part after opening", what, *map_.part_present_di));
  }
}

void HiwinRobot::stop() noexcept {
  stop_requested_ = true;  // first: a command not yet in its mailbox step refuses
  // Then STOP, after a mailbox step under way (at most three writes): it halts what that started.
  std::lock_guard command(command_mutex_);
  stop_quietly();
}

void HiwinRobot::release() noexcept {
  stop_requested_ = false;
}

ports::RobotStatus HiwinRobot::status() {
  ports::RobotStatus st;
  st.idle = motion_state() == map_.motion_idle;
  st.gripper_closed = gripper_closed_;
  return st;
}

namespace {
[[noreturn]] void unsupported(const std::string& what) {
  throw RobotError(RobotError::Kind::not_supported,
                   what +
                       ": not supported by this register map (no public HRSS address; "
                       "shared/HIWIN.md). Use the teach "
                       "pendant.");
}
}  // namespace

void HiwinRobot::set_servo(bool on) {
  unsupported(on ? "servo on" : "servo off");
}
void HiwinRobot::set_speed_override(int percent) {
  unsupported(fmt::format("speed override {} %", percent));
}
std::string HiwinRobot::alarms() {
  unsupported("reading alarms");
}

}  // namespace parapick::hiwin
