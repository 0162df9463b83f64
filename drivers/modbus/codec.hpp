// Modbus TCP framing as pure functions over bytes: MBAP header, requests for function codes 0x01,
// 0x02, 0x03, 0x04, 0x05, 0x06 and 0x10, and their responses, exception responses included.
// No I/O here; the Asio client (next) moves these bytes. All functions are pure and thread-safe.
//
// Wire format (Modbus Application Protocol v1.1b3, Modbus Messaging on TCP/IP v1.0b): every field
// is big-endian; a frame is the 7-byte MBAP header {transaction id, protocol id = 0, length = bytes
// that follow the length field, unit id} followed by the PDU {function code, data}. Addresses are
// 0-based PDU addresses.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace parapick::modbus {

enum class Function : std::uint8_t {
  read_coils = 0x01,
  read_discrete_inputs = 0x02,
  read_holding_registers = 0x03,
  read_input_registers = 0x04,
  write_single_coil = 0x05,
  write_single_register = 0x06,
  write_multiple_registers = 0x10,
};

std::string to_string(Function f);

struct Request {
  std::uint16_t transaction = 0;
  std::uint8_t unit = 0xFF;
  Function function = Function::read_input_registers;
  std::uint16_t address = 0;
  std::uint16_t quantity = 1;         ///< reads: how many; write_multiple: values.size()
  std::vector<std::uint16_t> values;  ///< write_single_register (one) and write_multiple_registers
  bool coil = false;                  ///< write_single_coil
};

/// The whole frame (MBAP header + PDU). Throws std::invalid_argument for a quantity outside what
/// the function allows (coils and discrete inputs 1..2000, registers 1..125, writes 1..123).
std::vector<std::uint8_t> encode_request(const Request& request);

inline constexpr std::size_t kMbapSize = 7;

struct MbapHeader {
  std::uint16_t transaction = 0;
  std::uint16_t protocol = 0;
  std::uint16_t length = 0;  ///< unit id + PDU bytes
  std::uint8_t unit = 0;
  std::size_t frame_size() const { return 6u + length; }
};

/// The header, once at least 7 bytes are there; std::nullopt before that.
std::optional<MbapHeader> parse_mbap(std::span<const std::uint8_t> bytes);

/// The peer broke the protocol: wrong transaction or unit id, wrong function, bad lengths.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The peer answered with an exception response.
class ExceptionResponse : public std::runtime_error {
 public:
  ExceptionResponse(Function function, std::uint16_t address, std::uint8_t code);
  Function function() const { return function_; }
  std::uint16_t address() const { return address_; }
  std::uint8_t code() const { return code_; }

 private:
  Function function_;
  std::uint16_t address_;
  std::uint8_t code_;
};

/// The standard name of an exception code ("illegal data address", ...).
std::string exception_name(std::uint8_t code);

struct Response {
  std::vector<std::uint16_t> registers;  ///< FC 0x03, 0x04
  std::vector<bool> bits;                ///< FC 0x01, 0x02
};

/// Decodes the complete response `frame` to `request`. Throws ExceptionResponse for an exception
/// response and ProtocolError for anything that does not answer this request.
Response decode_response(const Request& request, std::span<const std::uint8_t> frame);

}  // namespace parapick::modbus
