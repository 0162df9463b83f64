#include "lib/config/samples_file.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "lib/config/yaml_sections.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::config {

std::vector<PoseSample> load_samples_file(const std::string& path) {
  const auto root = detail::Node::load_file(path);
  root.only_keys({"samples"});
  const auto list = root.at("samples");
  list.require_sequence();
  if (list.size() == 0) list.fail("no samples: list {image, base_T_tool} entries");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<PoseSample> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto s = list.at(i);
    s.only_keys({"image", "base_T_tool"});
    PoseSample p;
    p.image = (dir / s.at("image").as_string()).lexically_normal().string();
    p.base_T_tool = detail::read_pose(s.at("base_T_tool"));
    out.push_back(p);
  }
  return out;
}

std::string samples_file_text(const std::vector<PoseSample>& samples) {
  std::string out =
      "# parapick hand-eye samples: the robot's pose (as the controller reported it) and the "
      "image\n"
      "# taken there of a board that stayed put. Images are relative to this file.\nsamples:\n";
  for (const auto& s : samples) {
    const auto p = geometry::xyzabc_from_pose(s.base_T_tool);
    out += fmt::format(
        "  - {{image: {}, base_T_tool: {{xyz_mm: [{:.4f}, {:.4f}, {:.4f}], abc_deg: [{:.5f}, "
        "{:.5f}, {:.5f}]}}}}\n",
        s.image, p.x_mm, p.y_mm, p.z_mm, p.a_deg, p.b_deg, p.c_deg);
  }
  return out;
}

std::vector<geometry::Pose> load_poses_file(const std::string& path) {
  const auto root = detail::Node::load_file(path);
  root.only_keys({"poses"});
  const auto list = root.at("poses");
  list.require_sequence();
  if (list.size() < 3)
    list.fail(fmt::format("{} poses: at least 3 are needed, 10 or more recommended", list.size()));
  std::vector<geometry::Pose> out;
  for (std::size_t i = 0; i < list.size(); ++i) out.push_back(detail::read_pose(list.at(i)));
  return out;
}

}  // namespace parapick::config
