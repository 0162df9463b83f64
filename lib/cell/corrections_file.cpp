#include "lib/cell/corrections_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lib/cell/config_error.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"

namespace parapick::cell {

using common::Json;

void write_corrections(const std::string& path, const control::CorrectionTable& table) {
  Json all = Json::object();
  for (const auto& [key, c] : table.entries()) {
    const Eigen::AngleAxisd aa(c.cam_T_correction.linear());
    const Eigen::Vector3d r = geometry::rad_to_deg(aa.angle()) * aa.axis();
    const Eigen::Vector3d& t = c.cam_T_correction.translation();
    Json e = Json::object();
    e.set("context", fmt::format("{:016x}", c.context)).set("samples", c.samples);
    e.set("t_mm", Json::array({t.x(), t.y(), t.z()})).set("r_deg", Json::array({r.x(), r.y(), r.z()}));
    all.set(key, e);
  }
  Json j = Json::object();
  j.set("schema", kCorrectionsSchema).set("corrections", all);
  common::write_file_atomically(path, j.dump(2) + "\n", {.new_file_mode = 0640, .owner_required = false});
}

bool read_corrections(const std::string& path, control::CorrectionTable& table) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !ec) return false;
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, 0, "", std::string("cannot read the corrections file: ") + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  try {
    const YAML::Node n = YAML::Load(text.str());
    if (!n["schema"] || n["schema"].as<std::string>() != kCorrectionsSchema)
      throw ConfigError(path, 0, 0, "schema", fmt::format("not {}: written by another version?", kCorrectionsSchema));
    for (const auto& kv : n["corrections"]) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node e = kv.second;
      control::LearnedCorrection c;
      c.context = std::stoull(e["context"].as<std::string>(), nullptr, 16);
      c.samples = e["samples"].as<int>();
      const Eigen::Vector3d t(e["t_mm"][0].as<double>(), e["t_mm"][1].as<double>(), e["t_mm"][2].as<double>());
      const Eigen::Vector3d r(e["r_deg"][0].as<double>(), e["r_deg"][1].as<double>(), e["r_deg"][2].as<double>());
      // A correction is small (the learner rejects residuals over a few mm and degrees): anything
      // large is damage, not a correction to apply to a move.
      if (!t.allFinite() || !r.allFinite() || c.samples < 0 || t.norm() > 100.0 || r.norm() > 30.0)
        throw ConfigError(path, 0, 0, "corrections." + key,
                          "damaged: t_mm must be finite and under 100 mm, r_deg under 30 degrees, samples >= 0");
      const double angle = geometry::deg_to_rad(r.norm());
      const Eigen::Matrix3d rot =
          angle > 0 ? Eigen::AngleAxisd(angle, r.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
      c.cam_T_correction = geometry::make_pose(rot, t);
      table.set(key, c);
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, 0, 0, "", std::string("damaged corrections file: ") + e.what());
  } catch (const std::logic_error& e) {
    throw ConfigError(path, 0, 0, "context", std::string("damaged corrections file: ") + e.what());
  }
  return true;
}

}  // namespace parapick::cell
