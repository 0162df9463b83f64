#include "lib/cell/job_file.hpp"

#include <fmt/format.h>

#include "lib/cell/yaml_sections.hpp"

namespace parapick::cell {

const MarkerEntry* JobConfig::find_marker(const std::string& name) const {
  for (const auto& m : markers)
    if (m.spec.name == name) return &m;
  return nullptr;
}

std::string JobConfig::marker_names() const {
  std::string s;
  for (const auto& m : markers) s += (s.empty() ? "" : ", ") + m.spec.name;
  return s;
}

JobConfig load_job_file(const std::string& path) {
  const auto root = detail::Node::load_file(path);
  root.only_keys({"markers"});
  JobConfig job;
  job.source = path;
  const auto list = root.at("markers");
  list.require_sequence();
  if (list.size() == 0) list.fail("an empty list is not allowed: a job needs at least one marker");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto node = list.at(i);
    auto entry = detail::read_marker(node);
    if (job.find_marker(entry.spec.name))
      node.at("name").fail(fmt::format("'{}' is not allowed: a marker of that name is already defined", entry.spec.name));
    job.markers.push_back(std::move(entry));
  }
  return job;
}

}  // namespace parapick::cell
