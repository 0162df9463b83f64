// The alignment's steps (alignment.hpp), as the event log writes them ("state" of look, step and
// aligned events, schema "parapick.events/1"). The enumerators are named as they are logged: the
// paper's Step 2.1 and 2.2 are fine_translate and fine_rotate; the fast strategy's full 6-DOF
// corrections are fine_pose. The strings are the log form the review reads back: never change one.
// Header-only, so that the review parses them without linking the controller.
#pragma once

#include <optional>
#include <string_view>

#include "lib/common/vocabulary.hpp"

namespace parapick::control {

enum class AlignState { coarse, fine_translate, fine_rotate, fine_pose, aligned, failed };

inline constexpr common::Vocabulary<AlignState, 6> kAlignStates{{{
    {AlignState::coarse, "coarse"},
    {AlignState::fine_translate, "fine_translate"},
    {AlignState::fine_rotate, "fine_rotate"},
    {AlignState::fine_pose, "fine_pose"},
    {AlignState::aligned, "aligned"},
    {AlignState::failed, "failed"},
}}};

constexpr std::string_view to_string(AlignState s) {
  return kAlignStates.name(s);
}
constexpr std::optional<AlignState> align_state_from_string(std::string_view s) {
  return kAlignStates.find(s);
}

}  // namespace parapick::control
