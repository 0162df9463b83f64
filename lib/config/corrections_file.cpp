#include "lib/config/corrections_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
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
#include "lib/config/yaml_access.hpp"

namespace parapick::config {

using common::Json;

namespace {

template <std::size_t N>
Json numbers(const std::array<double, N>& v) {
  Json a = Json::array();
  for (double x : v) a.push(x);
  return a;
}

// A digest as written (detail::hex_digest).
std::uint64_t hex_digest(const YAML::Node& n, const std::string& path, const std::string& key) {
  return detail::hex_digest(n.as<std::string>(), path, key);
}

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

void write_corrections(const std::string& path, const control::CorrectionTable& table) {
  Json all = Json::object();
  for (const auto& [key, c] : table.entries()) {
    Json samples = Json::array();
    for (const auto& m : c.samples)
      samples.push(Json::object()
                       .set("commanded", numbers(m.commanded))
                       .set("error", numbers(m.error))
                       .set("look_normal", numbers(m.look_normal)));
    Json e = Json::object();
    e.set("context", fmt::format("{:016x}", c.context))
        .set("calibration", fmt::format("{:016x}", c.calibration))
        .set("samples", samples);
    all.set(key, e);
  }
  Json j = Json::object();
  j.set("schema", kCorrectionsSchema).set("corrections", all);
  common::write_file_atomically(path, j.dump(2) + "\n",
                                {.new_file_mode = 0640, .owner_required = false});
}

bool read_corrections(const std::string& path, control::CorrectionTable& table) {
  const auto n = load_learned(path, kCorrectionsSchema, "corrections");
  if (!n) return false;
  try {
    for (const auto& kv : (*n)["corrections"]) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node e = kv.second;
      control::LearnedCorrection c;
      c.context = hex_digest(e["context"], path, "corrections." + key + ".context");
      c.calibration = hex_digest(e["calibration"], path, "corrections." + key + ".calibration");
      if (!e["samples"].IsSequence())
        throw ConfigError(path, 0, 0, "corrections." + key + ".samples",
                          "damaged: a list of samples ({commanded, error, look_normal})");
      for (const auto& s : e["samples"]) {
        control::MoveSample m;
        for (auto [name, v] :
             {std::pair{"commanded", &m.commanded}, std::pair{"error", &m.error}}) {
          const YAML::Node a = s[name];
          if (!a.IsSequence() || a.size() != 6)
            throw ConfigError(path, 0, 0, "corrections." + key + ".samples",
                              fmt::format("damaged: '{}' is 6 numbers (x, y, z mm, rotation "
                                          "vector degrees)",
                                          name));
          for (std::size_t i = 0; i < 6; ++i) (*v)[i] = a[i].as<double>();
        }
        // A first move is a few hundred mm and a turn; its error is a few mm and degrees at most
        // (the learner rejects more): anything larger is damage, not a move to learn from.
        const auto bad = [](const control::MoveVector& v, double mm, double deg) {
          const Eigen::Vector3d t(v[0], v[1], v[2]), r(v[3], v[4], v[5]);
          return !t.allFinite() || !r.allFinite() || t.norm() > mm || r.norm() > deg;
        };
        if (bad(m.commanded, 5000.0, 360.0) || bad(m.error, 100.0, 30.0))
          throw ConfigError(path, 0, 0, "corrections." + key + ".samples",
                            "damaged: a commanded move must be finite, under 5000 mm and 360 "
                            "degrees, its error under 100 mm and 30 degrees");
        const YAML::Node nn = s["look_normal"];
        if (!nn.IsSequence() || nn.size() != 3)
          throw ConfigError(path, 0, 0, "corrections." + key + ".samples",
                            "damaged: 'look_normal' is 3 numbers (a unit vector)");
        const Eigen::Vector3d normal(nn[0].as<double>(), nn[1].as<double>(), nn[2].as<double>());
        if (!normal.allFinite() || std::abs(normal.norm() - 1.0) > 1e-3)
          throw ConfigError(path, 0, 0, "corrections." + key + ".samples",
                            "damaged: 'look_normal' must be a unit vector");
        for (int i = 0; i < 3; ++i) m.look_normal[static_cast<std::size_t>(i)] = normal[i];
        c.samples.push_back(m);
      }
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
      p.context = hex_digest(kv.second["context"], path, "placements." + key + ".context");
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
