// The control socket's requests: one JSON object per line, e.g.
//   {"cmd": "status"}  {"cmd": "load", "job": "/etc/parapick/jobs/a.yaml"}  {"cmd": "start",
//   "cycles": 3}
//   {"cmd": "pause"}  {"cmd": "resume"}  {"cmd": "stop"}  {"cmd": "abort"}  {"cmd": "reset"}
//   {"cmd": "ack", "decision": "retry"}
// Replies are one JSON object per line with "ok" and either the result or "error". Pure.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "lib/common/vocabulary.hpp"

namespace parapick::service {

inline constexpr std::size_t kMaxControlRequestBytes = 4096;

/// Every command, in the order they are explained to people. The strings are the wire form
/// ("cmd"), which clients and scripts send: never change one.
enum class ControlCommand { status, load, start, pause, resume, stop, abort, reset, ack };
inline constexpr common::Vocabulary<ControlCommand, 9> kControlCommands{{{
    {ControlCommand::status, "status"},
    {ControlCommand::load, "load"},
    {ControlCommand::start, "start"},
    {ControlCommand::pause, "pause"},
    {ControlCommand::resume, "resume"},
    {ControlCommand::stop, "stop"},
    {ControlCommand::abort, "abort"},
    {ControlCommand::reset, "reset"},
    {ControlCommand::ack, "ack"},
}}};
constexpr std::string_view to_string(ControlCommand c) {
  return kControlCommands.name(c);
}
/// std::nullopt for a word that is no command (parse_control_request says which ones are).
constexpr std::optional<ControlCommand> control_command_from_string(std::string_view s) {
  return kControlCommands.find(s);
}
/// "status, load, ..., ack", for messages.
std::string control_command_list();

struct ControlRequest {
  ControlCommand cmd = ControlCommand::status;
  std::string job;       ///< load
  int cycles = 0;        ///< start: 0 = the job's own count
  std::string decision;  ///< ack: retry or skip
};

/// The request, or a sentence saying what is wrong with the line.
std::variant<ControlRequest, std::string> parse_control_request(const std::string& line);

}  // namespace parapick::service
