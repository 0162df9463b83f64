#include "drivers/modbus/codec.hpp"

#include <fmt/format.h>

namespace parapick::modbus {

namespace {

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}

std::uint16_t get16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}

void check_quantity(const Request& r, int lo, int hi) {
  if (r.quantity < lo || r.quantity > hi)
    throw std::invalid_argument(fmt::format("{} of {} at address {}: quantity must be {} to {}",
                                            to_string(r.function), r.quantity, r.address, lo, hi));
}

}  // namespace

std::string to_string(Function f) {
  switch (f) {
    case Function::read_coils:
      return "read coils (0x01)";
    case Function::read_discrete_inputs:
      return "read discrete inputs (0x02)";
    case Function::read_holding_registers:
      return "read holding registers (0x03)";
    case Function::read_input_registers:
      return "read input registers (0x04)";
    case Function::write_single_coil:
      return "write single coil (0x05)";
    case Function::write_single_register:
      return "write single register (0x06)";
    case Function::write_multiple_registers:
      return "write multiple registers (0x10)";
  }
  return fmt::format("function 0x{:02x}", static_cast<int>(f));
}

std::string exception_name(std::uint8_t code) {
  switch (code) {
    case 1:
      return "illegal function";
    case 2:
      return "illegal data address";
    case 3:
      return "illegal data value";
    case 4:
      return "server device failure";
    case 5:
      return "acknowledge";
    case 6:
      return "server device busy";
    case 8:
      return "memory parity error";
    case 10:
      return "gateway path unavailable";
    case 11:
      return "gateway target device failed to respond";
    default:
      return "unknown exception";
  }
}

ExceptionResponse::ExceptionResponse(Function function, std::uint16_t address, std::uint8_t code)
    : std::runtime_error(fmt::format("{} at address {}: exception {} ({})", to_string(function),
                                     address, code, exception_name(code))),
      function_(function),
      address_(address),
      code_(code) {}

std::vector<std::uint8_t> encode_request(const Request& r) {
  std::vector<std::uint8_t> pdu;
  pdu.push_back(static_cast<std::uint8_t>(r.function));
  put16(pdu, r.address);
  switch (r.function) {
    case Function::read_coils:
    case Function::read_discrete_inputs:
      check_quantity(r, 1, 2000);
      put16(pdu, r.quantity);
      break;
    case Function::read_holding_registers:
    case Function::read_input_registers:
      check_quantity(r, 1, 125);
      put16(pdu, r.quantity);
      break;
    case Function::write_single_coil:
      put16(pdu, r.coil ? 0xFF00 : 0x0000);
      break;
    case Function::write_single_register:
      if (r.values.size() != 1)
        throw std::invalid_argument("write single register: exactly one value");
      put16(pdu, r.values[0]);
      break;
    case Function::write_multiple_registers: {
      Request q = r;
      q.quantity = static_cast<std::uint16_t>(r.values.size());
      check_quantity(q, 1, 123);
      put16(pdu, q.quantity);
      pdu.push_back(static_cast<std::uint8_t>(2 * q.quantity));
      for (auto v : r.values) put16(pdu, v);
      break;
    }
  }
  std::vector<std::uint8_t> frame;
  frame.reserve(kMbapSize + pdu.size());
  put16(frame, r.transaction);
  put16(frame, 0);
  put16(frame, static_cast<std::uint16_t>(pdu.size() + 1));
  frame.push_back(r.unit);
  frame.insert(frame.end(), pdu.begin(), pdu.end());
  return frame;
}

std::optional<MbapHeader> parse_mbap(std::span<const std::uint8_t> b) {
  if (b.size() < kMbapSize) return std::nullopt;
  return MbapHeader{get16(b, 0), get16(b, 2), get16(b, 4), b[6]};
}

Response decode_response(const Request& req, std::span<const std::uint8_t> frame) {
  const auto h = parse_mbap(frame);
  if (!h)
    throw ProtocolError(
        fmt::format("response of {} bytes is shorter than the 7-byte MBAP header", frame.size()));
  const std::string what = fmt::format("{} at address {}", to_string(req.function), req.address);
  if (h->protocol != 0)
    throw ProtocolError(
        fmt::format("{}: protocol id {} in the response, expected 0", what, h->protocol));
  if (h->length < 2 || h->frame_size() != frame.size())
    throw ProtocolError(fmt::format("{}: MBAP length {} does not match the {} bytes received", what,
                                    h->length, frame.size()));
  if (h->transaction != req.transaction)
    throw ProtocolError(fmt::format("{}: transaction id {} in the response, expected {}", what,
                                    h->transaction, req.transaction));
  if (h->unit != req.unit)
    throw ProtocolError(
        fmt::format("{}: unit id {} in the response, expected {}", what, h->unit, req.unit));
  const auto pdu = frame.subspan(kMbapSize);
  const std::uint8_t fc = pdu[0];
  const auto expected = static_cast<std::uint8_t>(req.function);
  if (fc == (expected | 0x80)) {
    if (pdu.size() != 2)
      throw ProtocolError(
          fmt::format("{}: exception response of {} bytes, expected 2", what, pdu.size()));
    throw ExceptionResponse(req.function, req.address, pdu[1]);
  }
  if (fc != expected)
    throw ProtocolError(fmt::format("{}: function code 0x{:02x} in the response", what, fc));
  Response out;
  switch (req.function) {
    case Function::read_coils:
    case Function::read_discrete_inputs: {
      const std::size_t bytes = (req.quantity + 7u) / 8u;
      if (pdu.size() != 2 + bytes || pdu[1] != bytes)
        throw ProtocolError(fmt::format("{}: {} data bytes for {} bits, expected {}", what,
                                        pdu.size() - 1, req.quantity, bytes));
      for (std::size_t i = 0; i < req.quantity; ++i)
        out.bits.push_back(((pdu[2 + i / 8] >> (i % 8)) & 1) != 0);
      break;
    }
    case Function::read_holding_registers:
    case Function::read_input_registers:
      if (pdu.size() != 2u + 2u * req.quantity || pdu[1] != 2 * req.quantity)
        throw ProtocolError(fmt::format("{}: {} data bytes for {} registers, expected {}", what,
                                        pdu.size() - 2, req.quantity, 2 * req.quantity));
      for (std::size_t i = 0; i < req.quantity; ++i) out.registers.push_back(get16(pdu, 2 + 2 * i));
      break;
    case Function::write_single_coil:
    case Function::write_single_register: {
      // The response echoes the request's PDU.
      const auto sent = encode_request(req);
      if (pdu.size() != 5 || !std::equal(pdu.begin(), pdu.end(), sent.begin() + kMbapSize))
        throw ProtocolError(fmt::format("{}: the response does not echo the request", what));
      break;
    }
    case Function::write_multiple_registers:
      if (pdu.size() != 5 || get16(pdu, 1) != req.address || get16(pdu, 3) != req.values.size())
        throw ProtocolError(
            fmt::format("{}: the response does not confirm address {} and {} registers", what,
                        req.address, req.values.size()));
      break;
  }
  return out;
}

}  // namespace parapick::modbus
