// The run summary (`parapick run --summary-json`), whose keys scripts rely on:
//   {"operations": [{cycle, part, target, outcome ("ok" or the failure's name), detail, duration_s,
//                    pick: {moves_coarse, moves_fine, moves_translate, moves_rotate, attempts,
//                    lateral_mm, depth_mm, tilt_deg, yaw_deg}, place: {... the same,
//                    placed_error_mm, placed_yaw_deg, placed_offset_xy_mm [x, y],
//                            measured_offset_mm, measured_offset_deg, measured_offset_xy_mm [x, y],
//                            placement_correction {t_mm [x, y], deg, samples}, releases}}],
//    "totals": {operations, succeeded, failed, failures_by_reason {name: n},
//    moves_per_alignment_mean,
//               duration_s, stopped, stop_reason, strategy, seed}}
// The true errors (lateral_mm ... placed_yaw_deg, placed_offset_xy_mm) are present only in a
// simulated run. measured_offset_*: the look after release (placement.verify), in the target
// marker's frame: mm in its plane, deg about its normal (signed). placement_correction: the learned
// offset the last release was commanded with; releases: present when a placed_off retry placed the
// part again.
#pragma once

#include <cstdint>
#include <string>

#include "lib/cell/sequencer.hpp"
#include "lib/common/json.hpp"

namespace parapick::cell {

common::Json to_json(const JobReport& report, const std::string& strategy, std::uint64_t seed);

}  // namespace parapick::cell
