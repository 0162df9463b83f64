// What the learned tables (learned_correction.hpp, placement_offset.hpp) share: an entry counts
// only under the context (calibration and station fingerprint) it was learned under.
#pragma once

#include <cstdint>
#include <string>

namespace parapick::control {

/// The entry at `key` learned under `context`, or nullptr; an entry of another context is erased
/// (it says nothing about this calibration or station).
template <class Map>
typename Map::mapped_type* entry_in_context(Map& entries, const std::string& key,
                                            std::uint64_t context) {
  const auto it = entries.find(key);
  if (it == entries.end()) return nullptr;
  if (it->second.context != context) {
    entries.erase(it);
    return nullptr;
  }
  return &it->second;
}

}  // namespace parapick::control
