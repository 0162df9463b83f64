// A recorded run: everything the sequencer exchanged with the robot and the camera, in order, and
// the events it emitted, so that `parapick replay` can run today's code on the same frames and
// poses and say where it decides differently.
//
// Directory layout (schema "parapick.recording/1"):
//   cell.yaml, job.yaml      the files the run used, as text
//   interactions.jsonl       one object per robot or camera call, in call order:
//       {"call":"pose","pose":P}                       base_T_tool() and what it returned
//       {"call":"move","target":P[,"error":E]}          move_ptp() and how it ended
//       {"call":"gripper","closed":B[,"error":E]}       set_gripper()
//       {"call":"frame","file":"frames/000001.png"[,"error":"..."]}
//     P = {"m":[12 numbers: rotation rows, then translation mm]} (exact); E =
//     {"kind":K,"message":M}
//   frames/NNNNNN.png        every frame the controller was given (lossless)
//   events.jsonl             the events, without their timing and the simulation's truth
//                            (lib/cell/events.hpp, canonical_event_line)
// Pure: text in, text out; the drivers/record adapters do the I/O.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"

namespace parapick::config {

inline constexpr const char* kRecordingSchema = "parapick.recording/1";

struct Interaction {
  enum class Call { pose, move, gripper, frame };
  Call call = Call::pose;
  geometry::Pose pose = geometry::Pose::Identity();  ///< pose: the result; move: the target
  bool closed = false;                               ///< gripper
  std::string file;                                  ///< frame, relative to the recording
  std::optional<int> error_kind;                     ///< RobotError::Kind as int; frames: 0
  std::string error_message;
};

std::string to_line(const Interaction& i);

struct Recording {
  std::string dir;
  std::string cell_text, job_text;
  std::vector<Interaction> interactions;
  std::vector<std::string> events;  ///< canonical lines
};

/// Reads a recording directory. Throws ConfigError naming the file and line of anything wrong.
Recording load_recording(const std::string& dir);

}  // namespace parapick::config
