#include "lib/config/corrections_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "lib/common/file_io.hpp"
#include "lib/common/json.hpp"
#include "lib/config/config_error.hpp"

namespace parapick::config {

using common::Json;

void write_corrections(const std::string& path, const control::CorrectionTable& table) {
  Json all = Json::object();
  for (const auto& [key, c] : table.entries()) {
    const Eigen::AngleAxisd aa(c.cam_T_correction.linear());
    const Eigen::Vector3d r = geometry::rad_to_deg(aa.angle()) * aa.axis();
    const Eigen::Vector3d& t = c.cam_T_correction.translation();
    Json e = Json::object();
    e.set("context", fmt::format("{:016x}", c.context)).set("samples", c.samples);
    e.set("t_mm", Json::array({t.x(), t.y(), t.z()}))
        .set("r_deg", Json::array({r.x(), r.y(), r.z()}));
    all.set(key, e);
  }
  Json j = Json::object();
  j.set("schema", kCorrectionsSchema).set("corrections", all);
  common::write_file_atomically(path, j.dump(2) + "\n",
                                {.new_file_mode = 0640, .owner_required = false});
}

namespace {

// The file's YAML (JSON is YAML) once its schema is checked; nullopt when there is no file.
std::optional<YAML::Node> load_learned(const std::string& path, const char* schema,
                                       const char* what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !ec) return std::nullopt;
  std::ifstream in(path);
  if (!in)
    throw ConfigError(path, 0, 0, "",
                      fmt::format("cannot read the {} file: {}", what, std::strerror(errno)));
  std::stringstream text;
  text << in.rdbuf();
  try {
    YAML::Node n = YAML::Load(text.str());
    if (!n["schema"] || n["schema"].as<std::string>() != schema)
      throw ConfigError(path, 0, 0, "schema",
                        fmt::format("not {}: written by another version?", schema));
    return n;
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, 0, 0, "", fmt::format("damaged {} file: {}", what, e.what()));
  }
}

}  // namespace

bool read_corrections(const std::string& path, control::CorrectionTable& table) {
  const auto n = load_learned(path, kCorrectionsSchema, "corrections");
  if (!n) return false;
  try {
    for (const auto& kv : (*n)["corrections"]) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node e = kv.second;
      control::LearnedCorrection c;
      c.context = std::stoull(e["context"].as<std::string>(), nullptr, 16);
      c.samples = e["samples"].as<int>();
      const Eigen::Vector3d t(e["t_mm"][0].as<double>(), e["t_mm"][1].as<double>(),
                              e["t_mm"][2].as<double>());
      const Eigen::Vector3d r(e["r_deg"][0].as<double>(), e["r_deg"][1].as<double>(),
                              e["r_deg"][2].as<double>());
      // A correction is small (the learner rejects residuals over a few mm and degrees): anything
      // large is damage, not a correction to apply to a move.
      if (!t.allFinite() || !r.allFinite() || c.samples < 0 || t.norm() > 100.0 || r.norm() > 30.0)
        throw ConfigError(
            path, 0, 0, "corrections." + key,
            "damaged: t_mm must be finite and under 100 mm, r_deg under 30 degrees, samples >= 0");
      const double angle = geometry::deg_to_rad(r.norm());
      const Eigen::Matrix3d rot = angle > 0
                                      ? Eigen::AngleAxisd(angle, r.normalized()).toRotationMatrix()
                                      : Eigen::Matrix3d::Identity();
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

void write_placements(const std::string& path, const control::PlacementTable& table) {
  Json all = Json::object();
  for (const auto& [key, p] : table.entries()) {
    Json errors = Json::array();
    // [x mm, y mm, yaw deg] and, where the sample has them, [.., pick turn deg, place turn deg]:
    // a reader of the three-number form (before the turns were kept) still reads the first three.
    for (const auto& [e, at] : p.samples) {
      Json sample = Json::array({e.x_mm, e.y_mm, geometry::rad_to_deg(e.yaw_rad)});
      if (at)
        sample.push(geometry::rad_to_deg(at->pick_rad)).push(geometry::rad_to_deg(at->place_rad));
      errors.push(sample);
    }
    Json e = Json::object();
    e.set("context", fmt::format("{:016x}", p.context)).set("errors", errors);
    all.set(key, e);
  }
  Json j = Json::object();
  j.set("schema", kPlacementsSchema).set("placements", all);
  common::write_file_atomically(path, j.dump(2) + "\n",
                                {.new_file_mode = 0640, .owner_required = false});
}

bool read_placements(const std::string& path, control::PlacementTable& table) {
  const auto n = load_learned(path, kPlacementsSchema, "placements");
  if (!n) return false;
  try {
    for (const auto& kv : (*n)["placements"]) {
      const std::string key = kv.first.as<std::string>();
      control::LearnedPlacement p;
      p.context = std::stoull(kv.second["context"].as<std::string>(), nullptr, 16);
      for (const auto& e : kv.second["errors"]) {
        if (!e.IsSequence() || (e.size() != 3 && e.size() != 5))
          throw ConfigError(path, 0, 0, "placements." + key,
                            "damaged: each error is [x mm, y mm, yaw deg] or [x mm, y mm, yaw deg, "
                            "pick turn deg, place turn deg]");
        const control::PlanarOffset o{e[0].as<double>(), e[1].as<double>(),
                                      geometry::deg_to_rad(e[2].as<double>())};
        // The learner keeps samples of a few mm and degrees at most: anything large is damage.
        if (!std::isfinite(o.x_mm) || !std::isfinite(o.y_mm) || !std::isfinite(o.yaw_rad) ||
            o.mm() > 100.0 || o.deg() > 30.0)
          throw ConfigError(path, 0, 0, "placements." + key,
                            "damaged: errors must be finite, under 100 mm and 30 degrees");
        std::optional<control::ReleaseYaws> at;
        if (e.size() == 5) {
          at = control::ReleaseYaws{geometry::deg_to_rad(e[3].as<double>()),
                                    geometry::deg_to_rad(e[4].as<double>())};
          if (!(std::abs(at->pick_rad) <= 2 * std::numbers::pi) ||
              !(std::abs(at->place_rad) <= 2 * std::numbers::pi))
            throw ConfigError(path, 0, 0, "placements." + key,
                              "damaged: the turns must be finite, within 360 degrees");
        }
        p.samples.push_back({o, at});
      }
      table.set(key, std::move(p));
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, 0, 0, "", std::string("damaged placements file: ") + e.what());
  } catch (const std::logic_error& e) {
    throw ConfigError(path, 0, 0, "context", std::string("damaged placements file: ") + e.what());
  }
  return true;
}

}  // namespace parapick::config
