// The Modbus TCP codec, byte for byte.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivers/modbus/codec.hpp"

namespace parapick::modbus {
namespace {

using Bytes = std::vector<std::uint8_t>;
using ::testing::HasSubstr;

TEST(ModbusCodec, ReadsTheHiwinPoseInOneRequest) {
  // Input registers 400..411: X, Y, Z, A, B, C as int32 (shared/HIWIN.md), unit id 0xFF.
  Request r;
  r.transaction = 1;
  r.unit = 0xFF;
  r.function = Function::read_input_registers;
  r.address = 400;
  r.quantity = 12;
  EXPECT_EQ(encode_request(r),
            (Bytes{0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0xFF, 0x04, 0x01, 0x90, 0x00, 0x0C}));
}

TEST(ModbusCodec, EncodesEveryFunction) {
  Request r;
  r.transaction = 0x1234;
  r.unit = 1;
  r.function = Function::read_coils;
  r.address = 299;
  r.quantity = 10;
  EXPECT_EQ(encode_request(r), (Bytes{0x12, 0x34, 0, 0, 0, 6, 1, 0x01, 0x01, 0x2B, 0x00, 0x0A}));
  r.function = Function::read_discrete_inputs;
  EXPECT_EQ(encode_request(r)[7], 0x02);
  r.function = Function::read_holding_registers;
  EXPECT_EQ(encode_request(r)[7], 0x03);
  r.function = Function::write_single_coil;  // DO1 on: coil 300
  r.address = 300;
  r.coil = true;
  EXPECT_EQ(encode_request(r), (Bytes{0x12, 0x34, 0, 0, 0, 6, 1, 0x05, 0x01, 0x2C, 0xFF, 0x00}));
  r.coil = false;
  EXPECT_EQ(encode_request(r), (Bytes{0x12, 0x34, 0, 0, 0, 6, 1, 0x05, 0x01, 0x2C, 0x00, 0x00}));
  r.function = Function::write_single_register;  // the trigger: HR200 := 1
  r.address = 200;
  r.values = {1};
  EXPECT_EQ(encode_request(r), (Bytes{0x12, 0x34, 0, 0, 0, 6, 1, 0x06, 0x00, 0xC8, 0x00, 0x01}));
  r.function = Function::write_multiple_registers;
  r.address = 201;
  r.values = {0x0000, 0x0001, 0xABCD};
  EXPECT_EQ(encode_request(r), (Bytes{0x12, 0x34, 0, 0, 0, 13, 1, 0x10, 0x00, 0xC9, 0x00, 0x03,
                                      0x06, 0x00, 0x00, 0x00, 0x01, 0xAB, 0xCD}));
}

TEST(ModbusCodec, RejectsQuantitiesTheProtocolForbids) {
  Request r;
  r.function = Function::read_input_registers;
  r.quantity = 126;
  EXPECT_THROW(encode_request(r), std::invalid_argument);
  r.quantity = 0;
  EXPECT_THROW(encode_request(r), std::invalid_argument);
  r.function = Function::read_coils;
  r.quantity = 2001;
  EXPECT_THROW(encode_request(r), std::invalid_argument);
  r.function = Function::write_multiple_registers;
  r.values.assign(124, 0);
  EXPECT_THROW(encode_request(r), std::invalid_argument);
}

TEST(ModbusCodec, ParsesTheHeaderOnceSevenBytesAreThere) {
  const Bytes b{0x00, 0x07, 0x00, 0x00, 0x00, 0x05, 0xFF, 0x04};
  EXPECT_FALSE(parse_mbap(std::span(b).first(6)).has_value());
  const auto h = parse_mbap(b);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->transaction, 7);
  EXPECT_EQ(h->length, 5);
  EXPECT_EQ(h->unit, 0xFF);
  EXPECT_EQ(h->frame_size(), 11u);
}

Request read_ir(std::uint16_t n) {
  Request r;
  r.transaction = 9;
  r.unit = 0xFF;
  r.function = Function::read_input_registers;
  r.address = 524;
  r.quantity = n;
  return r;
}

TEST(ModbusCodec, DecodesRegisters) {
  const Bytes resp{0x00, 0x09, 0, 0, 0x00, 0x07, 0xFF, 0x04, 0x04, 0x00, 0x01, 0xFF, 0xFE};
  const Response r = decode_response(read_ir(2), resp);
  EXPECT_EQ(r.registers, (std::vector<std::uint16_t>{0x0001, 0xFFFE}));
}

TEST(ModbusCodec, DecodesBitsLeastSignificantFirst) {
  Request q;
  q.transaction = 3;
  q.unit = 1;
  q.function = Function::read_discrete_inputs;
  q.address = 300;
  q.quantity = 10;
  const Bytes resp{0x00, 0x03, 0, 0, 0x00, 0x05, 0x01, 0x02, 0x02, 0b1010'0101, 0b0000'0010};
  const Response r = decode_response(q, resp);
  EXPECT_EQ(r.bits,
            (std::vector<bool>{true, false, true, false, false, true, false, true, false, true}));
}

TEST(ModbusCodec, ExceptionResponsesNameFunctionAddressAndCode) {
  const Bytes resp{0x00, 0x09, 0, 0, 0x00, 0x03, 0xFF, 0x84, 0x02};
  try {
    decode_response(read_ir(1), resp);
    FAIL() << "no exception";
  } catch (const ExceptionResponse& e) {
    EXPECT_EQ(e.code(), 2);
    EXPECT_EQ(e.address(), 524);
    EXPECT_THAT(
        e.what(),
        HasSubstr(
            "read input registers (0x04) at address 524: exception 2 (illegal data address)"));
  }
}

TEST(ModbusCodec, RejectsResponsesThatDoNotAnswerTheRequest) {
  const Bytes good{0x00, 0x09, 0, 0, 0x00, 0x05, 0xFF, 0x04, 0x02, 0x00, 0x01};
  EXPECT_NO_THROW(decode_response(read_ir(1), good));
  auto with = [&](std::size_t at, std::uint8_t v) {
    Bytes b = good;
    b[at] = v;
    return b;
  };
  EXPECT_THAT([&] { decode_response(read_ir(1), with(1, 0x0A)); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("transaction id 10")));
  EXPECT_THAT([&] { decode_response(read_ir(1), with(6, 0x01)); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("unit id 1")));
  EXPECT_THAT([&] { decode_response(read_ir(1), with(3, 0x01)); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("protocol id 1")));
  EXPECT_THAT([&] { decode_response(read_ir(1), with(7, 0x03)); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("function code 0x03")));
  EXPECT_THAT([&] { decode_response(read_ir(2), good); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("for 2 registers")));
  EXPECT_THAT([&] { decode_response(read_ir(1), std::span(good).first(10)); },
              ::testing::ThrowsMessage<ProtocolError>(HasSubstr("does not match the 10 bytes")));
}

TEST(ModbusCodec, WriteResponsesMustEcho) {
  Request w;
  w.transaction = 4;
  w.unit = 0xFF;
  w.function = Function::write_single_register;
  w.address = 200;
  w.values = {1};
  const Bytes echo{0x00, 0x04, 0, 0, 0x00, 0x06, 0xFF, 0x06, 0x00, 0xC8, 0x00, 0x01};
  EXPECT_NO_THROW(decode_response(w, echo));
  Bytes wrong = echo;
  wrong.back() = 0x00;
  EXPECT_THROW(decode_response(w, wrong), ProtocolError);
  w.function = Function::write_multiple_registers;
  w.address = 201;
  w.values = {1, 2, 3};
  const Bytes confirm{0x00, 0x04, 0, 0, 0x00, 0x06, 0xFF, 0x10, 0x00, 0xC9, 0x00, 0x03};
  EXPECT_NO_THROW(decode_response(w, confirm));
}

}  // namespace
}  // namespace parapick::modbus
