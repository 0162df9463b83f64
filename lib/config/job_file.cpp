#include "lib/config/job_file.hpp"

#include <fmt/format.h>

#include "lib/config/yaml_sections.hpp"

namespace parapick::config {

namespace {

using detail::Node;

template <typename T>
const T* find_named(const std::vector<T>& v, const std::string& name) {
  for (const auto& x : v)
    if (x.name == name) return &x;
  return nullptr;
}

template <typename T>
std::string names_of(const std::vector<T>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x.name;
  return s.empty() ? "(none)" : s;
}

LookSpec read_look(const Node& n) {
  n.only_keys({"tool_pose", "height_mm", "cam_T_marker"});
  const int given = n.has("tool_pose") + n.has("height_mm") + n.has("cam_T_marker");
  if (given != 1)
    n.fail(
        "give exactly one of tool_pose {xyz_mm, abc_deg}, height_mm (straight above the marker) or "
        "cam_T_marker {R, t_mm}");
  LookSpec l;
  if (n.has("tool_pose")) {
    l.kind = LookSpec::Kind::tool_pose;
    l.base_T_tool = detail::read_pose(n.at("tool_pose"));
  } else if (n.has("height_mm")) {
    l.kind = LookSpec::Kind::height;
    l.height_mm = n.at("height_mm").number_in(20, 2000, "mm");
  } else {
    l.kind = LookSpec::Kind::cam_T_marker;
    l.cam_T_marker = detail::read_matrix_pose(n.at("cam_T_marker"));
    if (l.cam_T_marker.translation().z() <= 0)
      n.at("cam_T_marker").fail("t_mm z must be > 0: the marker must be in front of the camera");
  }
  return l;
}

void read_station(const Node& n, const JobConfig& job, Station& s) {
  s.name = n.at("name").as_string();
  if (s.name.empty()) n.at("name").fail("an empty name is not allowed");
  const auto m = n.at("marker");
  s.marker = m.as_string();
  const MarkerEntry* marker = job.find_marker(s.marker);
  if (!marker)
    m.fail(fmt::format("'{}' is not a marker of this job: known are {}", s.marker,
                       job.marker_names()));
  s.base_T_marker = detail::read_pose(n.at("at"));
  s.look = n.has("look") ? read_look(n.at("look")) : LookSpec{};
  s.goal = marker->goal;
  if (const auto g = n.find("goal")) {
    g->only_keys({"depth_mm", "angle_deg"});
    if (g->has("depth_mm")) s.goal.depth_mm = g->at("depth_mm").number_in(10, 5000, "mm");
    if (g->has("angle_deg"))
      s.goal.angle_rad = geometry::deg_to_rad(g->at("angle_deg").number_in(-180, 180, "degrees"));
  }
  if (n.has("approach_mm")) s.approach_mm = n.at("approach_mm").number_in(0, 500, "mm");
}

}  // namespace

const MarkerEntry* JobConfig::find_marker(const std::string& name) const {
  for (const auto& m : markers)
    if (m.spec.name == name) return &m;
  return nullptr;
}
const PartEntry* JobConfig::find_part(const std::string& name) const {
  return find_named(parts, name);
}
const TargetEntry* JobConfig::find_target(const std::string& name) const {
  return find_named(targets, name);
}

std::string JobConfig::marker_names() const {
  std::string s;
  for (const auto& m : markers) s += (s.empty() ? "" : ", ") + m.spec.name;
  return s;
}

namespace {
JobConfig read_job(const Node& root, const std::string& path) {
  root.only_keys({"markers", "parts", "targets", "sequence", "cycles", "simulation"});
  JobConfig job;
  job.source = path;
  const auto list = root.at("markers");
  list.require_sequence();
  if (list.size() == 0) list.fail("an empty list is not allowed: a job needs at least one marker");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto node = list.at(i);
    auto entry = detail::read_marker(node);
    if (job.find_marker(entry.spec.name))
      node.at("name").fail(fmt::format(
          "'{}' is not allowed: a marker of that name is already defined", entry.spec.name));
    job.markers.push_back(std::move(entry));
  }

  if (const auto parts = root.find("parts")) {
    parts->require_sequence();
    for (std::size_t i = 0; i < parts->size(); ++i) {
      const auto n = parts->at(i);
      n.only_keys({"name", "marker", "at", "look", "goal", "grasp", "approach_mm", "height_mm"});
      PartEntry p;
      read_station(n, job, p);
      if (job.find_part(p.name))
        n.at("name").fail(
            fmt::format("'{}' is not allowed: a part of that name is already defined", p.name));
      if (n.has("height_mm")) p.height_mm = n.at("height_mm").number_in(0, 500, "mm");
      // Default grasp: the tool on the marker's axis, 5 mm into the part, turned as the marker.
      p.marker_T_grasp = n.has("grasp")
                             ? detail::read_pose(n.at("grasp"))
                             : geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, 5});
      job.parts.push_back(std::move(p));
    }
  }
  if (const auto targets = root.find("targets")) {
    targets->require_sequence();
    for (std::size_t i = 0; i < targets->size(); ++i) {
      const auto n = targets->at(i);
      n.only_keys({"name", "marker", "at", "look", "goal", "place", "approach_mm"});
      TargetEntry t;
      read_station(n, job, t);
      if (job.find_target(t.name))
        n.at("name").fail(
            fmt::format("'{}' is not allowed: a target of that name is already defined", t.name));
      // Stations are named in events, the simulated cell and the learned corrections alike.
      if (job.find_part(t.name))
        n.at("name").fail(fmt::format(
            "'{}' is not allowed: a part of that name is defined; name the target differently",
            t.name));
      if (n.has("place")) t.marker_T_part_marker = detail::read_pose(n.at("place"));
      job.targets.push_back(std::move(t));
    }
  }
  if (const auto seq = root.find("sequence")) {
    seq->require_sequence();
    if (seq->size() == 0)
      seq->fail(
          "the list is empty: give the operations as {part: NAME, target: NAME}, one per line");
    for (std::size_t i = 0; i < seq->size(); ++i) {
      const auto n = seq->at(i);
      n.only_keys({"part", "target"});
      Operation op{n.at("part").as_string(), n.at("target").as_string()};
      if (!job.find_part(op.part))
        n.at("part").fail(fmt::format("'{}' is not a part of this job: known are {}", op.part,
                                      names_of(job.parts)));
      if (!job.find_target(op.target))
        n.at("target").fail(fmt::format("'{}' is not a target of this job: known are {}", op.target,
                                        names_of(job.targets)));
      job.sequence.push_back(op);
    }
  }
  if (root.has("cycles")) job.cycles = root.at("cycles").int_in(1, 1000000);
  if (const auto s = root.find("simulation")) {
    s->only_keys({"scatter", "missing", "robot_fault_at_moves", "robot_error_at_moves",
                  "state_write_fails_at", "slip_at_release", "lost_at_release"});
    if (s->has("scatter")) job.sim_exact_positions = !s->at("scatter").as_bool();
    if (const auto m = s->find("missing")) {
      m->require_sequence();
      for (std::size_t i = 0; i < m->size(); ++i) {
        const Node n = m->at(i);
        const std::string name = n.as_string();
        if (!job.find_part(name) && !job.find_target(name))
          n.fail("no part or target of this name");
        job.sim_missing.push_back(name);
      }
    }
    if (const auto f = s->find("robot_fault_at_moves")) {
      f->require_sequence();
      for (std::size_t i = 0; i < f->size(); ++i)
        job.sim_robot_fault_moves.push_back(f->at(i).int_in(1, 1000000));
    }
    if (const auto f = s->find("robot_error_at_moves")) {
      f->require_sequence();
      for (std::size_t i = 0; i < f->size(); ++i)
        job.sim_robot_error_moves.push_back(f->at(i).int_in(1, 1000000));
    }
    auto part_named = [&](const Node& n) {
      std::string name = n.as_string();
      if (!job.find_part(name))
        n.fail(
            fmt::format("'{}' is not a part of this job: known are {}", name, names_of(job.parts)));
      return name;
    };
    if (const auto sl = s->find("slip_at_release")) {
      sl->require_sequence();
      for (std::size_t i = 0; i < sl->size(); ++i) {
        const Node n = sl->at(i);
        n.only_keys({"part", "xy_mm", "yaw_deg"});
        JobConfig::SimSlip slip;
        slip.part = part_named(n.at("part"));
        if (const auto xy = n.find("xy_mm")) {
          xy->require_sequence();
          if (xy->size() != 2) xy->fail("give [x, y] in mm, in the part marker's plane");
          slip.x_mm = xy->at(0).number_in(-100, 100, "mm");
          slip.y_mm = xy->at(1).number_in(-100, 100, "mm");
        }
        if (n.has("yaw_deg")) slip.yaw_deg = n.at("yaw_deg").number_in(-180, 180, "degrees");
        job.sim_slips.push_back(slip);
      }
    }
    if (const auto l = s->find("lost_at_release")) {
      l->require_sequence();
      for (std::size_t i = 0; i < l->size(); ++i)
        job.sim_lost_at_release.push_back(part_named(l->at(i)));
    }
    if (const auto w = s->find("state_write_fails_at")) {
      job.sim_state_write_fails_at = w->as_string();
      if (job.sim_state_write_fails_at != "operation_start" &&
          job.sim_state_write_fails_at != "gripping")
        w->fail(
            fmt::format("'{}' is not allowed: operation_start or gripping (the steps the state "
                        "file must record first)",
                        job.sim_state_write_fails_at));
    }
  }
  return job;
}
}  // namespace

JobConfig load_job_file(const std::string& path) {
  return read_job(Node::load_file(path), path);
}

JobConfig load_job_text(const std::string& name, const std::string& text) {
  return read_job(Node::load_text(name, text), name);
}

}  // namespace parapick::config
