// Builds the simulated cell for a dry run from the cell file's `sim:` section and the job: the
// job's parts and targets placed where the job expects them (scattered by sim.scatter), the true
// camera and the true hand-eye offset, the arm starting at its home pose.
#pragma once

#include <memory>

#include "lib/cell/cell_file.hpp"
#include "lib/cell/job_file.hpp"
#include "lib/sim/world.hpp"

namespace parapick::cell {

/// `same_cell_as`, when given, is a world built earlier from this same cell: the new world shares
/// its renderer and baked table texture (tens of MB, and most of the set-up time) instead of
/// building its own. The caller guarantees the cell's camera, sim and table are unchanged.
std::shared_ptr<sim::SimWorld> make_sim_world(const CellConfig& cell, const JobConfig& job,
                                              const sim::SimWorld* same_cell_as = nullptr);

}  // namespace parapick::cell
