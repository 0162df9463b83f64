// The `hiwin:` section of the cell file: how to reach an HRSS controller over Modbus TCP and its
// register map. Every default is the community map of shared/HIWIN.md; since no official table is
// public, every address, command number and scale is configuration, never a constant in the
// driver. Pure data; read by lib/config (hiwin_section.cpp), used by drivers/hiwin and the fake
// controller.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "lib/common/modbus_link.hpp"

namespace parapick::config {

enum class WordOrder {
  low_first,   ///< int32 = (register[a+1] << 16) | register[a]   (HIWIN community code)
  high_first,  ///< int32 = (register[a] << 16) | register[a+1]
};

/// The registers of the pose block (X, Y, Z, A, B, C) and of the joints block (A1..A6): six int32
/// of two registers each, read in one request so that the six values are of one instant.
inline constexpr std::uint16_t kPoseWords = 12;
inline constexpr std::uint16_t kJointWords = 12;

struct HiwinRegisters {
  // Input registers (FC 0x04), 0-based PDU addresses.
  std::uint16_t joints = 300;        ///< A1..A6, kJointWords registers, scale_deg per degree
  std::uint16_t pose = 400;          ///< X, Y, Z (scale_mm per mm), A, B, C (scale_deg per degree)
  std::uint16_t motion_state = 524;  ///< motion_idle when idle; anything else is busy
  // Holding registers (FC 0x06 / 0x10).
  std::uint16_t trigger = 200;  ///< write 1 to execute the mailbox; reset to 0 after
  std::uint16_t command = 201;  ///< the mailbox: command number, then its parameters
  // Digital I/O: DOn is coil do_base + n - 1; DIn is discrete input di_base + n - 1.
  std::uint16_t do_base = 300;
  std::uint16_t di_base = 300;
};

struct HiwinCommands {
  std::uint16_t ptp = 0;
  std::uint16_t stop = 6;
  std::uint16_t cartesian_target = 1;  ///< PTP target type: 0 joints, 1 Cartesian X Y Z A B C
  std::uint16_t block_words = 26;      ///< the PTP block written from the command register
};

/// The link (host, port, unit id, timeouts, backoff: common::ModbusLink, which the Modbus client
/// takes as it is) and the register map.
struct HiwinConfig : common::ModbusLink {
  HiwinConfig() { host = "192.168.0.1"; }  // the community default address of the controller

  HiwinRegisters registers;
  HiwinCommands commands;
  int motion_idle = 1;
  double scale_mm = 1000.0;   ///< register counts per mm
  double scale_deg = 1000.0;  ///< register counts per degree
  WordOrder word_order = WordOrder::low_first;
  /// Orientation convention of A, B, C: only "rz_ry_rx" (R = Rz(C) Ry(B) Rx(A), fixed X-Y-Z) is
  /// implemented; the key exists so that a cell can state what it checked (README).
  std::string abc_convention = "rz_ry_rx";

  // PTP parameters (units unverified: probably percent).
  std::uint16_t ptp_velocity = 20;
  std::uint16_t ptp_acceleration = 20;
  std::uint16_t tool_number = 0;
  std::uint16_t base_number = 0;

  // Gripper on a digital output; no sensing unless part_present_di is set.
  int gripper_do = 1;
  bool gripper_closed_when_on = true;
  std::chrono::milliseconds gripper_time{300};  ///< the gripper's own actuation time
  std::optional<int> part_present_di;           ///< DIn that reads 1 while a part is held

  // The hardened move sequence (shared/HIWIN.md).
  std::chrono::milliseconds start_timeout{300};  ///< motion state must leave idle this soon
  std::chrono::milliseconds poll_interval{5};
  double expected_speed_mm_s = 100.0;  ///< the finish deadline is length / speed + margin,
  double expected_speed_deg_s = 30.0;  ///< capped by the caller's deadline
  std::chrono::milliseconds finish_margin{2000};
  double arrive_tolerance_mm = 0.05;  ///< pose read back vs target
  double arrive_tolerance_deg = 0.05;
};

}  // namespace parapick::config
