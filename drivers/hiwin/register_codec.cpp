#include "drivers/hiwin/register_codec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace parapick::hiwin {

std::int32_t int32_at(std::span<const std::uint16_t> words, std::size_t at,
                      config::WordOrder order) {
  const bool low_first = order == config::WordOrder::low_first;
  const std::uint32_t low = words[low_first ? at : at + 1], high = words[low_first ? at + 1 : at];
  return static_cast<std::int32_t>((high << 16) | low);
}

void append_scaled(std::vector<std::uint16_t>& out, double value, double scale,
                   config::WordOrder order) {
  const double scaled = std::round(value * scale);
  using limits = std::numeric_limits<std::int32_t>;
  if (!(scaled >= limits::min() && scaled <= limits::max()))
    throw std::out_of_range(
        fmt::format("{} x {} does not fit a 32-bit register pair", value, scale));
  const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(scaled));
  const auto low = static_cast<std::uint16_t>(u & 0xFFFF);
  const auto high = static_cast<std::uint16_t>(u >> 16);
  if (order == config::WordOrder::low_first) {
    out.push_back(low);
    out.push_back(high);
  } else {
    out.push_back(high);
    out.push_back(low);
  }
}

geometry::XyzAbc pose_from_words(std::span<const std::uint16_t> w, const config::HiwinConfig& map) {
  const auto v = [&](std::size_t i, double scale) {
    return int32_at(w, 2 * i, map.word_order) / scale;
  };
  return {v(0, map.scale_mm),  v(1, map.scale_mm),  v(2, map.scale_mm),
          v(3, map.scale_deg), v(4, map.scale_deg), v(5, map.scale_deg)};
}

std::vector<std::uint16_t> words_from_pose(const geometry::XyzAbc& p,
                                           const config::HiwinConfig& map) {
  std::vector<std::uint16_t> out;
  out.reserve(config::kPoseWords);
  for (double mm : {p.x_mm, p.y_mm, p.z_mm}) append_scaled(out, mm, map.scale_mm, map.word_order);
  for (double deg : {p.a_deg, p.b_deg, p.c_deg})
    append_scaled(out, deg, map.scale_deg, map.word_order);
  return out;
}

std::array<double, 6> joints_from_words(std::span<const std::uint16_t> w,
                                        const config::HiwinConfig& map) {
  std::array<double, 6> j{};
  for (std::size_t i = 0; i < 6; ++i) j[i] = int32_at(w, 2 * i, map.word_order) / map.scale_deg;
  return j;
}

std::vector<std::uint16_t> words_from_joints(const std::array<double, 6>& joints_deg,
                                             const config::HiwinConfig& map) {
  std::vector<std::uint16_t> out;
  for (double deg : joints_deg) append_scaled(out, deg, map.scale_deg, map.word_order);
  return out;
}

std::vector<std::uint16_t> ptp_block(const geometry::XyzAbc& target,
                                     const config::HiwinConfig& map) {
  std::vector<std::uint16_t> block{map.commands.ptp, map.commands.cartesian_target};
  const auto targets = words_from_pose(target, map);
  block.insert(block.end(), targets.begin(), targets.end());
  block.insert(block.end(),
               {map.ptp_velocity, map.ptp_acceleration, map.tool_number, map.base_number});
  block.resize(map.commands.block_words, 0);
  return block;
}

}  // namespace parapick::hiwin
