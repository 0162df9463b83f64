// How to reach a Modbus TCP server and how long to wait for it: the link settings that the cell
// file's hiwin: section reads (config::HiwinConfig is a ModbusLink plus the register map) and the
// Modbus client takes (modbus::ClientOptions is this struct), kept in one place so that a setting
// added to one cannot be forgotten in the copy to the other. Pure data.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace parapick::common {

struct ModbusLink {
  std::string host = "127.0.0.1";  ///< an IPv4 address or a host name
  std::uint16_t port = 502;
  std::uint8_t unit_id = 0xFF;
  /// A whole request: write it and read the answer; also how fast a lost link is reported.
  std::chrono::milliseconds request_timeout{500};
  std::chrono::milliseconds connect_timeout{1000};
  std::chrono::milliseconds backoff_initial{50};  ///< wait before the first reconnect attempt
  std::chrono::milliseconds backoff_max{2000};    ///< the backoff doubles up to this
};

}  // namespace parapick::common
