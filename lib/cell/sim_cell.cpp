#include "lib/cell/sim_cell.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

namespace parapick::cell {

using config::CellConfig;
using config::JobConfig;
using config::MarkerEntry;
using config::PartEntry;

std::map<std::string, geometry::Pose> supply_poses(const CellConfig& cell, const JobConfig& job,
                                                   int cycle) {
  std::map<std::string, geometry::Pose> at;
  auto missing = [&](const std::string& name) {
    return std::find(job.sim_missing.begin(), job.sim_missing.end(), name) != job.sim_missing.end();
  };
  auto scatter_from = [&](std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    return [&cell, &job, &rng, unit](const geometry::Pose& nominal) mutable {
      if (job.sim_exact_positions) return nominal;
      const double r = cell.sim.scatter_mm * std::sqrt(0.5 * (unit(rng) + 1.0));
      const double a = std::numbers::pi * unit(rng);
      const double yaw = geometry::deg_to_rad(cell.sim.scatter_deg * unit(rng));
      // Slide on the table and turn about the vertical (the marker's z points down into the part).
      geometry::Pose out = nominal;
      out.translation() += Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
      out.linear() = geometry::rot_z(yaw) * nominal.linear();
      return out;
    };
  };
  // Cycle 0's draws, parts then targets, as the simulated cell has always been laid out; a later
  // cycle draws its parts again from a stream of its own.
  std::mt19937_64 first(cell.sim.seed ^ 0x5ca77e7ull);
  auto scattered = scatter_from(first);
  for (const auto& part : job.parts)
    if (!missing(part.name)) at[part.name] = scattered(part.base_T_marker);
  for (const auto& target : job.targets)
    if (!missing(target.name)) at[target.name] = scattered(target.base_T_marker);
  if (cycle > 0) {
    std::mt19937_64 again(cell.sim.seed ^ 0x7e5a99170ull ^
                          (static_cast<std::uint64_t>(cycle) * 0x9e3779b97f4a7c15ull));
    auto rescattered = scatter_from(again);
    for (const auto& part : job.parts)
      if (!missing(part.name)) at[part.name] = rescattered(part.base_T_marker);
  }
  return at;
}

namespace {

sim::SimObject part_object(const JobConfig& job, const PartEntry& part,
                           const geometry::Pose& base_T_marker) {
  sim::SimObject o;
  o.name = part.name;
  o.is_part = true;
  const MarkerEntry* m = job.find_marker(part.marker);
  o.spec = m->spec;
  o.colour_bgr = m->colour_bgr;
  o.height_mm = part.height_mm;
  o.base_T_marker = base_T_marker;
  return o;
}

// The job's rehearsed bad releases, for the next release of each part.
void arm_rehearsals(sim::SimWorld& world, const JobConfig& job) {
  for (const auto& slip : job.sim_slips)
    world.slip_at_next_release(slip.part, slip.x_mm, slip.y_mm, geometry::deg_to_rad(slip.yaw_deg));
  for (const auto& part : job.sim_lost_at_release) world.lose_at_next_release(part);
}

}  // namespace

int resupply(sim::SimWorld& world, const CellConfig& cell, const JobConfig& job, int cycle) {
  int moved = 0;
  const auto at = supply_poses(cell, job, cycle);
  for (const auto& part : job.parts) {
    const auto it = at.find(part.name);
    if (it == at.end()) continue;
    if (world.move_object(part.name, it->second)) {
      ++moved;
    } else if (!world.object(part.name)) {  // lost in an earlier cycle: a new one in the new tray
      world.add_object(part_object(job, part, it->second));
      ++moved;
    }
  }
  // As `serve`'s fresh cell each cycle would: the rehearsals again at each cycle's releases.
  arm_rehearsals(world, job);
  return moved;
}

std::shared_ptr<sim::SimWorld> make_sim_world(const CellConfig& cell, const JobConfig& job,
                                              const sim::SimWorld* same_cell_as) {
  sim::SimParams p;
  p.true_camera = cell.sim.true_camera.value_or(cell.camera);
  p.tool_T_cam_true = cell.tool_T_cam * cell.sim.hand_eye_error;
  p.kinematics = cell.sim.kinematics;
  p.motion = cell.sim.motion;
  p.effects = cell.sim.effects;
  p.table = cell.sim.table;
  p.seed = cell.sim.seed;
  if (same_cell_as) {
    p.renderer = same_cell_as->renderer();
    p.table.baked = same_cell_as->params().table.baked;
    p.table.baked_mm_per_texel = same_cell_as->params().table.baked_mm_per_texel;
  }
  auto world = std::make_shared<sim::SimWorld>(p, cell.robot.base_T_tool_home);
  const std::map<std::string, geometry::Pose> at = supply_poses(cell, job, 0);
  for (const auto& part : job.parts)
    if (at.count(part.name)) world->add_object(part_object(job, part, at.at(part.name)));
  for (const auto& target : job.targets) {
    if (!at.count(target.name)) continue;
    sim::SimObject o;
    o.name = target.name;
    const MarkerEntry* m = job.find_marker(target.marker);
    o.spec = m->spec;
    o.colour_bgr = m->colour_bgr;
    o.base_T_marker = at.at(target.name);
    world->add_object(o);
  }
  arm_rehearsals(*world, job);
  // The calibration check's reference marker, fixed on the table.
  if (cell.check && cell.sim.reference_marker_at) {
    sim::SimObject o;
    o.name = cell.check->marker.spec.name;
    o.spec = cell.check->marker.spec;
    o.colour_bgr = cell.check->marker.colour_bgr;
    o.base_T_marker = *cell.sim.reference_marker_at;
    world->add_object(o);
  }
  return world;
}

}  // namespace parapick::cell
