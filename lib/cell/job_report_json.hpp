// The run summary (`parapick run --summary-json`), whose keys scripts rely on:
//   {"operations": [{cycle, part, target, outcome ("ok" or the failure's name), detail, duration_s,
//                    pick: {moves_coarse, moves_fine, moves_translate, moves_rotate, attempts, lateral_mm, depth_mm, tilt_deg, yaw_deg},
//                    place: {... the same, placed_error_mm, placed_yaw_deg}}],
//    "totals": {operations, succeeded, failed, failures_by_reason {name: n}, moves_per_alignment_mean,
//               duration_s, stopped, stop_reason, strategy, seed}}
// The true errors (lateral_mm ... placed_yaw_deg) are present only in a simulated run.
#pragma once

#include <cstdint>
#include <string>

#include "lib/cell/sequencer.hpp"
#include "lib/common/json.hpp"

namespace parapick::cell {

common::Json to_json(const JobReport& report, const std::string& strategy, std::uint64_t seed);

}  // namespace parapick::cell
