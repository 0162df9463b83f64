// The learned first-move corrections on disk (control/learned_correction.hpp), and the learned
// placement offsets (control/placement_offset.hpp): the daemon keeps them in its state directory,
// so that a restart starts at one move per alignment and places as well as before.
//
// JSON, schema "parapick.corrections/2":
//   {"schema", "corrections": {"pick/part_a": {"context": "<16 hex>", "calibration": "<16 hex>",
//    "samples": [{"commanded": [x, y, z mm, rx, ry, rz deg], "error": [...],
//                 "look_normal": [x, y, z]}, ...]}, ...}}
// (oldest sample first; rotations as rotation vectors). A file of schema /1 (one averaged pose per
// station, before the fit) is refused as written by another version: it holds no samples to fit.
// Written atomically (0640), like the state file. A missing file is an empty table; a damaged one
// is a ConfigError naming the file (the caller decides; the daemon logs it and starts empty, since
// a correction is an optimisation, never a precondition).
#pragma once

#include <string>

#include "lib/control/learned_correction.hpp"
#include "lib/control/placement_offset.hpp"

namespace parapick::config {

inline constexpr const char* kCorrectionsSchema = "parapick.corrections/2";

void write_corrections(const std::string& path, const control::CorrectionTable& table);
/// Adds the file's entries to `table`; false when there is no file.
bool read_corrections(const std::string& path, control::CorrectionTable& table);

/// The learned placement offsets (control/placement_offset.hpp), the same way: schema
/// "parapick.placements/1",
///   {"schema", "placements": {"place/slot_a/part_a": {"context": "<16 hex>",
///    "errors": [[x_mm, y_mm, yaw_deg], ...] (oldest first)}, ...}}
inline constexpr const char* kPlacementsSchema = "parapick.placements/1";
void write_placements(const std::string& path, const control::PlacementTable& table);
bool read_placements(const std::string& path, control::PlacementTable& table);

}  // namespace parapick::config
