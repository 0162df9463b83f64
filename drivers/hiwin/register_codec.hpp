// The HIWIN register layout as pure functions: six-value vectors (pose, joints) to and from
// registers, and the mailbox blocks. Shared by the driver and the fake controller so that both
// read the same `hiwin:` map; tested byte for byte against shared/HIWIN.md. Thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "lib/config/hiwin_config.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::hiwin {

/// The int32 in registers (a, a+1) in the map's word order.
std::int32_t int32_at(std::span<const std::uint16_t> words, std::size_t at,
                      config::WordOrder order);
/// Appends `value * scale`, rounded to the nearest integer, as two registers in the map's order.
/// Throws std::out_of_range when it does not fit in int32.
void append_scaled(std::vector<std::uint16_t>& out, double value, double scale,
                   config::WordOrder order);

/// config::kPoseWords registers: X, Y, Z in counts of 1/scale_mm mm; A, B, C in counts of
/// 1/scale_deg degree.
geometry::XyzAbc pose_from_words(std::span<const std::uint16_t> words,
                                 const config::HiwinConfig& map);
std::vector<std::uint16_t> words_from_pose(const geometry::XyzAbc& pose,
                                           const config::HiwinConfig& map);
/// config::kJointWords registers: A1..A6 in counts of 1/scale_deg degree.
std::array<double, 6> joints_from_words(std::span<const std::uint16_t> words,
                                        const config::HiwinConfig& map);
std::vector<std::uint16_t> words_from_joints(const std::array<double, 6>& joints_deg,
                                             const config::HiwinConfig& map);

/// The PTP mailbox block written at the command register: command, target type, six int32
/// targets, velocity, acceleration, tool, base, then zeros up to commands.block_words.
std::vector<std::uint16_t> ptp_block(const geometry::XyzAbc& target,
                                     const config::HiwinConfig& map);

}  // namespace parapick::hiwin
