// The event log's vocabularies (schema "parapick.events/1", lib/cell/events.hpp): an event's
// "kind", and the "phase" of the operation it belongs to. The strings are the wire and log form:
// `parapick review` reads every log a version-1 writer left, so an enumerator may be renamed but
// its string never changes (tests/unit/review_test.cpp pins the table). Header-only, so that the
// review (lib/review, which does not link the cell) parses them with the same table.
#pragma once

#include <optional>
#include <string_view>

#include "lib/common/vocabulary.hpp"

namespace parapick::cell {

enum class EventKind {
  job_start,
  operation_start,
  look,  ///< the first detection of an alignment
  step,  ///< a later one, or a retry announced (outcome, message)
  aligned,
  gripping,  ///< recorded before the gripper moves (a part may be held from here on)
  pick,
  place,
  placed,  ///< the look after release
  operation_end,
  job_end,
  paused,
  resumed,
};

inline constexpr common::Vocabulary<EventKind, 13> kEventKinds{{{
    {EventKind::job_start, "job_start"},
    {EventKind::operation_start, "operation_start"},
    {EventKind::look, "look"},
    {EventKind::step, "step"},
    {EventKind::aligned, "aligned"},
    {EventKind::gripping, "gripping"},
    {EventKind::pick, "pick"},
    {EventKind::place, "place"},
    {EventKind::placed, "placed"},
    {EventKind::operation_end, "operation_end"},
    {EventKind::job_end, "job_end"},
    {EventKind::paused, "paused"},
    {EventKind::resumed, "resumed"},
}}};

constexpr std::string_view to_string(EventKind k) {
  return kEventKinds.name(k);
}
/// std::nullopt for a kind this version does not know (a later writer's, within version 1).
constexpr std::optional<EventKind> event_kind_from_string(std::string_view s) {
  return kEventKinds.find(s);
}

/// Which half of an operation an event belongs to; also the first part of a learned correction's
/// key ("pick/<station>", "place/<station>/<part>": the corrections files).
enum class OperationPhase { pick, place };

inline constexpr common::Vocabulary<OperationPhase, 2> kOperationPhases{{{
    {OperationPhase::pick, "pick"},
    {OperationPhase::place, "place"},
}}};

constexpr std::string_view to_string(OperationPhase p) {
  return kOperationPhases.name(p);
}
constexpr std::optional<OperationPhase> operation_phase_from_string(std::string_view s) {
  return kOperationPhases.find(s);
}

}  // namespace parapick::cell
