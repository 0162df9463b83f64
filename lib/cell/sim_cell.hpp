// Builds the simulated cell for a dry run from the cell file's `sim:` section and the job: the
// job's parts and targets placed where the job expects them (scattered by sim.scatter), the true
// camera and the true hand-eye offset, the arm starting at its home pose; and restocks it between
// cycles.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/sim/world.hpp"

namespace parapick::cell {

/// `same_cell_as`, when given, is a world built earlier from this same cell: the new world shares
/// its renderer and baked table texture (tens of MB, and most of the set-up time) instead of
/// building its own. The caller guarantees the cell's camera, sim and table are unchanged.
/// Where the job's parts and targets lie in the simulated cell at the start of `cycle`: the job's
/// positions scattered by sim.scatter (not with the job's sim_exact_positions), by a stream drawn
/// from sim.seed; the parts drawn afresh for each cycle (a new tray), the targets (fixtures) the
/// same in every cycle. The parts and targets of the job's sim_missing are left out.
std::map<std::string, geometry::Pose> supply_poses(const config::CellConfig& cell,
                                                   const config::JobConfig& job, int cycle);

/// Between two cycles of a dry run: the parts back in their supply, at supply_poses(cycle), as a
/// real cell's parts are resupplied and the placed ones taken away; a part lost in an earlier
/// cycle comes back (a new one in the new tray), and the job's rehearsed bad releases apply again,
/// as in `serve`'s fresh cell per cycle. A part in the gripper stays there. Returns how many parts
/// were put back.
int resupply(sim::SimWorld& world, const config::CellConfig& cell, const config::JobConfig& job,
             int cycle);

std::shared_ptr<sim::SimWorld> make_sim_world(const config::CellConfig& cell,
                                              const config::JobConfig& job,
                                              const sim::SimWorld* same_cell_as = nullptr);

}  // namespace parapick::cell
