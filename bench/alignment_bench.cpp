// Alignment figures for both strategies: robot moves to reach 1 mm / 1 degree and 0.1 mm / 0.1
// degree (from the simulation's truth after every move), final true errors, and software time per
// step (detection, pose, control; simulated motion and rendering excluded), frames per alignment.
// Starts: the paper's two (Section 4, ten noise seeds each) and random ones. Prints Markdown.
//   build/bin/parapick_alignment_bench [random_starts [frames_near_tolerance [band
//   [coarse_turn_deg [cell_file]]]]]
// The next three override config/cell.yaml's strategy.frames_near_tolerance (0: off), the
// alignment's near_tolerance_band and its coarse_turn_deg (0: eq. 7 as is), to measure them; "-"
// keeps the cell's. cell_file replaces config/cell.yaml (e.g. its sim section changed).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <string_view>

#include "lib/config/cell_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/closed_loop.hpp"
#include "tests/support/paper_starts.hpp"
#include "tests/support/views.hpp"

namespace parapick {
namespace {

using control::PoseResidual;
using control::Strategy;

bool within(const PoseResidual& r, double mm, double deg) {
  return r.lateral_mm <= mm && std::abs(r.depth_mm) <= mm && r.tilt_deg <= deg &&
         std::abs(r.yaw_deg) <= deg;
}

struct Row {
  int runs = 0, aligned = 0;
  std::vector<double> to_1mm, to_01mm, moves, frames, lateral, depth, tilt, yaw, step_ms;
  int reached_1mm = 0, reached_01mm = 0;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}
double pct(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void add(Row& row, const testing::LoopResult& r) {
  ++row.runs;
  for (double ms : r.step_ms) row.step_ms.push_back(ms);
  if (!r.aligned) return;
  ++row.aligned;
  row.moves.push_back(r.moves);
  row.frames.push_back(r.frames);
  for (std::size_t i = 0; i < r.truth.size(); ++i)
    if (within(r.truth[i], 1.0, 1.0)) {
      row.to_1mm.push_back(static_cast<double>(i));
      ++row.reached_1mm;
      break;
    }
  for (std::size_t i = 0; i < r.truth.size(); ++i)
    if (within(r.truth[i], 0.1, 0.1)) {
      row.to_01mm.push_back(static_cast<double>(i));
      ++row.reached_01mm;
      break;
    }
  const auto& f = r.truth.back();
  row.lateral.push_back(f.lateral_mm);
  row.depth.push_back(std::abs(f.depth_mm));
  row.tilt.push_back(f.tilt_deg);
  row.yaw.push_back(std::abs(f.yaw_deg));
}

void print(const std::string& label, const Row& r) {
  auto reach = [](const std::vector<double>& v, int n, int of) {
    return n == of ? fmt::format("{:.2f} (max {:.0f})", mean(v), pct(v, 1.0))
                   : fmt::format("{:.2f} ({} of {} never)", mean(v), of - n, of);
  };
  fmt::print(
      "| {} | {}/{} | {} | {} | {:.2f} (max {:.0f}) | {:.1f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | "
      "{:.3f} / {:.3f} | "
      "{:.3f} / {:.3f} | {:.2f} / {:.2f} |\n",
      label, r.aligned, r.runs, reach(r.to_1mm, r.reached_1mm, r.aligned),
      reach(r.to_01mm, r.reached_01mm, r.aligned), mean(r.moves), pct(r.moves, 1.0), mean(r.frames),
      mean(r.lateral), pct(r.lateral, 0.95), mean(r.depth), pct(r.depth, 0.95), mean(r.tilt),
      pct(r.tilt, 0.95), mean(r.yaw), pct(r.yaw, 0.95), pct(r.step_ms, 0.5), pct(r.step_ms, 0.95));
}

}  // namespace
}  // namespace parapick

int main(int argc, char** argv) {
  using namespace parapick;
  const int random_starts = argc > 1 ? std::max(1, std::atoi(argv[1])) : 50;
  const auto given = [&](int i) { return argc > i && std::string_view(argv[i]) != "-"; };
  const auto cell =
      config::load_cell_file(given(5) ? argv[5] : PARAPICK_SOURCE_DIR "/config/cell.yaml");
  testing::LoopSetup base = testing::setup_from_cell(cell);
  if (given(2)) base.config.frames_near_tolerance = std::max(0, std::atoi(argv[2]));
  if (given(3)) base.config.near_tolerance_band = std::atof(argv[3]);
  if (given(4)) base.config.coarse_turn_deg = std::atof(argv[4]);
  base.base_T_marker = geometry::pose_from_xyzabc({450, -150, 20, 180, 0, 0});
  const vision::Detector detector(cell.camera, cell.detector);

  const auto starts = testing::paper_starts();

  fmt::print(
      "Sim: {}, hand-eye error 1 mm / 0.5 deg, kinematic error {:.1f} %, noise sigma {:.0f}, blur "
      "{:.1f} px.\n",
      cell.source, cell.sim.kinematics.scale * 100, cell.sim.effects.noise_sigma,
      cell.sim.effects.blur_sigma_px);
  fmt::print(
      "Frames a stop: {}; near the tolerances (fast, within {:.1f} times them): {} in all; fast's "
      "coarse move turned by {:.2f} deg.\n\n",
      base.frames_per_look, base.config.near_tolerance_band, base.config.frames_near_tolerance,
      base.config.coarse_turn_deg);
  fmt::print(
      "| start | strategy | aligned | moves to 1 mm / 1 deg | moves to 0.1 mm / 0.1 deg | moves in "
      "all | frames | "
      "lateral mm mean / p95 | "
      "depth mm | tilt deg | yaw deg | step ms p50 / p95 |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Strategy strategy : {Strategy::paper, Strategy::fast}) {
    for (const auto& st : starts) {
      testing::LoopSetup s = base;
      s.config.strategy = strategy;
      s.spec = testing::square_spec(st.side_mm);
      s.goal = {0.0, st.goal_mm};
      Row row;
      for (int seed = 0; seed < 10; ++seed) {
        s.sim.seed = 100 + static_cast<std::uint64_t>(seed);
        s.sim.effects.noise_seed = 900 + static_cast<std::uint64_t>(seed);
        add(row, testing::run_alignment(s, st.cam_T_marker, detector));
      }
      print(fmt::format("{} | {}", st.label, control::to_string(strategy)), row);
    }
    testing::LoopSetup s = base;
    s.config.strategy = strategy;
    s.spec = testing::square_spec(60);
    s.goal = {0.0, 250.0};
    std::mt19937_64 rng(4242);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Row row;
    for (int i = 0; i < random_starts; ++i) {
      const double dist = 200 + 250 * u(rng), tilt = geometry::deg_to_rad(35 * u(rng)),
                   axis = 2 * std::numbers::pi * u(rng);
      const double yaw = 2 * std::numbers::pi * u(rng) - std::numbers::pi,
                   du = (u(rng) - 0.5) * 240, dv = (u(rng) - 0.5) * 400;
      const auto start = geometry::make_pose(
          geometry::rot_z(yaw) *
              Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)).matrix(),
          {du / s.camera.ku * dist, dv / s.camera.kv * dist, dist});
      s.sim.seed = 3000 + static_cast<std::uint64_t>(i);
      s.sim.effects.noise_seed = 7000 + static_cast<std::uint64_t>(i);
      add(row, testing::run_alignment(s, start, detector));
    }
    print(fmt::format("{} random starts (200-450 mm, tilt <= 35 deg, any yaw, h_g 250 mm) | {}",
                      random_starts, control::to_string(strategy)),
          row);
  }
  return 0;
}
