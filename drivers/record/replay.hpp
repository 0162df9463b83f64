// Replaying a recording (lib/config/recording_file.hpp) through today's sequencer, detector and
// control law: the robot and the camera are played back from the recording, every commanded move
// and every event is compared with what was recorded. Offline: nothing moves, no camera is opened.
//
// A decision that differs (another move, another state, other errors) is a difference and the
// replay goes on with the recorded frames and poses. A different order of calls (today's code asks
// for a frame where the recording moved the arm) ends the replay there: what follows cannot
// correspond. Thread-safety: one replay per call; the function holds no global state.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/recording_file.hpp"

namespace parapick::record {

struct Difference {
  std::size_t index = 0;  ///< interaction or event number, from 1
  std::string what;       ///< "move", "event"
  std::string recorded, today;
};

struct ReplayReport {
  std::size_t interactions = 0, replayed = 0;
  std::size_t moves = 0, frames = 0;
  std::size_t events_recorded = 0, events_today = 0, events_same = 0;
  std::vector<Difference> differences;  ///< the first 100
  std::size_t difference_count = 0;
  std::optional<std::string> diverged;  ///< why the replay stopped early
  bool identical() const {
    return difference_count == 0 && !diverged && events_recorded == events_today;
  }
};

/// Runs `job` with `cell` against the recording. Throws ImageFileError for a missing frame.
ReplayReport replay(const config::Recording& recording, config::CellConfig cell,
                    const config::JobConfig& job);

}  // namespace parapick::record
