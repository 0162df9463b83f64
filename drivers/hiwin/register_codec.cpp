#include "drivers/hiwin/register_codec.hpp"

#include "drivers/modbus/codec.hpp"

namespace parapick::hiwin {

std::int32_t int32_at(std::span<const std::uint16_t> words, std::size_t at, cell::WordOrder order) {
  return order == cell::WordOrder::low_first ? modbus::int32_from_words(words[at], words[at + 1])
                                             : modbus::int32_from_words(words[at + 1], words[at]);
}

void append_scaled(std::vector<std::uint16_t>& out, double value, double scale, cell::WordOrder order) {
  const auto [low, high] = modbus::words_from_scaled(value, scale);
  if (order == cell::WordOrder::low_first) {
    out.push_back(low);
    out.push_back(high);
  } else {
    out.push_back(high);
    out.push_back(low);
  }
}

geometry::XyzAbc pose_from_words(std::span<const std::uint16_t> w, const cell::HiwinConfig& map) {
  const auto v = [&](std::size_t i, double scale) { return int32_at(w, 2 * i, map.word_order) / scale; };
  return {v(0, map.scale_mm), v(1, map.scale_mm), v(2, map.scale_mm), v(3, map.scale_deg), v(4, map.scale_deg), v(5, map.scale_deg)};
}

std::vector<std::uint16_t> words_from_pose(const geometry::XyzAbc& p, const cell::HiwinConfig& map) {
  std::vector<std::uint16_t> out;
  out.reserve(12);
  for (double mm : {p.x_mm, p.y_mm, p.z_mm}) append_scaled(out, mm, map.scale_mm, map.word_order);
  for (double deg : {p.a_deg, p.b_deg, p.c_deg}) append_scaled(out, deg, map.scale_deg, map.word_order);
  return out;
}

std::array<double, 6> joints_from_words(std::span<const std::uint16_t> w, const cell::HiwinConfig& map) {
  std::array<double, 6> j{};
  for (std::size_t i = 0; i < 6; ++i) j[i] = int32_at(w, 2 * i, map.word_order) / map.scale_deg;
  return j;
}

std::vector<std::uint16_t> words_from_joints(const std::array<double, 6>& joints_deg, const cell::HiwinConfig& map) {
  std::vector<std::uint16_t> out;
  for (double deg : joints_deg) append_scaled(out, deg, map.scale_deg, map.word_order);
  return out;
}

std::vector<std::uint16_t> ptp_block(const geometry::XyzAbc& target, const cell::HiwinConfig& map) {
  std::vector<std::uint16_t> block{map.commands.ptp, map.commands.cartesian_target};
  const auto targets = words_from_pose(target, map);
  block.insert(block.end(), targets.begin(), targets.end());
  block.insert(block.end(), {map.ptp_velocity, map.ptp_acceleration, map.tool_number, map.base_number});
  block.resize(map.commands.block_words, 0);
  return block;
}

}  // namespace parapick::hiwin
