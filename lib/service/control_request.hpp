// The control socket's requests: one JSON object per line, e.g.
//   {"cmd": "status"}  {"cmd": "load", "job": "/etc/parapick/jobs/a.yaml"}  {"cmd": "start", "cycles": 3}
//   {"cmd": "pause"}  {"cmd": "resume"}  {"cmd": "stop"}  {"cmd": "abort"}  {"cmd": "reset"}
//   {"cmd": "ack", "decision": "retry"}
// Replies are one JSON object per line with "ok" and either the result or "error". Pure.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace parapick::service {

inline constexpr std::size_t kMaxControlRequestBytes = 4096;

/// Every command, in the order they are explained to people.
inline constexpr std::array<std::string_view, 9> kControlCommands = {"status", "load",  "start", "pause", "resume",
                                                                    "stop",   "abort", "reset", "ack"};
/// "status, load, ..., ack", for messages.
std::string control_command_list();

struct ControlRequest {
  std::string cmd;       ///< status, load, start, pause, resume, stop, abort, reset, ack
  std::string job;       ///< load
  int cycles = 0;        ///< start: 0 = the job's own count
  std::string decision;  ///< ack: retry or skip
};

/// The request, or a sentence saying what is wrong with the line.
std::variant<ControlRequest, std::string> parse_control_request(const std::string& line);

}  // namespace parapick::service
