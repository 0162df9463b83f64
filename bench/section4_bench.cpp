// The paper's Section 4, reproduced with the paper's own pipeline (issue 15): both of its starts,
// the coarse move from the pose estimated on the first frame with the chosen detector, and a
// hand-eye rotation error of the size the paper's eRc = I assumption implies (1 degree about a
// random axis per seed). Rows: `paper` x {paper detector, subpixel} x {mm_per_px,
// depth_normalised}, then `fast`. Moves are split into the coarse move, Step 2.1 translations and
// Step 2.2 rotations; the final errors are true (the simulation's), in the frame the grasp is
// computed in. Prints Markdown.
//   build/bin/parapick_section4_bench [seeds]   (default 20)
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "lib/config/cell_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/closed_loop.hpp"
#include "tests/support/paper_starts.hpp"
#include "tests/support/views.hpp"

namespace parapick {
namespace {

using control::GainUnits;
using control::Strategy;
using vision::DetectionMethod;

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}
double max_of(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

struct Row {
  int runs = 0, aligned = 0;
  std::vector<double> translate, rotate, fine, lateral, depth, tilt, yaw;
  std::string first_failure;
};

void add(Row& row, const testing::LoopResult& r) {
  ++row.runs;
  if (!r.aligned) {
    if (row.first_failure.empty()) row.first_failure = r.failure;
    return;
  }
  ++row.aligned;
  row.translate.push_back(r.moves_translate);
  row.rotate.push_back(r.moves_rotate);
  row.fine.push_back(r.moves - r.moves_coarse);
  const auto& f = r.truth.back();
  row.lateral.push_back(f.lateral_mm);
  row.depth.push_back(std::abs(f.depth_mm));
  row.tilt.push_back(f.tilt_deg);
  row.yaw.push_back(std::abs(f.yaw_deg));
}

// The tilt (degrees, about the marker's x axis) at which max(|e3|, |e4|) reaches delta_px for a
// centred square of `side_mm` at `depth_mm`: what the paper's delta means as an angle.
double delta_as_degrees(const vision::CameraModel& cam, double side_mm, double depth_mm,
                        double delta_px) {
  const auto spec = testing::square_spec(side_mm);
  for (double deg = 0.01; deg < 30; deg += 0.01) {
    const auto pose =
        geometry::make_pose(geometry::rot_x(geometry::deg_to_rad(deg)), {0, 0, depth_mm});
    vision::Corners c;
    for (int i = 0; i < 4; ++i)
      c[i] = (cam.intrinsic_matrix() *
              (pose * Eigen::Vector3d(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0)))
                 .hnormalized();
    const auto e = vision::image_errors(c, spec, cam, {0.0, depth_mm});
    if (std::max(std::abs(e.e3), std::abs(e.e4)) >= delta_px) return deg;
  }
  return NAN;
}

}  // namespace
}  // namespace parapick

int main(int argc, char** argv) {
  using namespace parapick;
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const auto cell = config::load_cell_file(PARAPICK_SOURCE_DIR "/config/cell.yaml");
  testing::LoopSetup base = testing::setup_from_cell(cell);
  base.base_T_marker = geometry::pose_from_xyzabc({450, -150, 20, 180, 0, 0});
  const geometry::Pose configured_error = cell.sim.hand_eye_error;

  const auto starts = testing::paper_starts();
  struct Variant {
    Strategy strategy;
    DetectionMethod method;
    GainUnits units;
  };
  const Variant variants[] = {
      {Strategy::paper, DetectionMethod::paper, GainUnits::mm_per_px},
      {Strategy::paper, DetectionMethod::paper, GainUnits::depth_normalised},
      {Strategy::paper, DetectionMethod::subpixel, GainUnits::mm_per_px},
      {Strategy::paper, DetectionMethod::subpixel, GainUnits::depth_normalised},
      {Strategy::fast, DetectionMethod::subpixel, GainUnits::mm_per_px},
  };

  // One row: `seeds` alignments from start `st`, with a `mount_deg` hand-eye rotation error about
  // a random axis per seed (on top of the cell file's own hand-eye error).
  auto run_row = [&](const testing::PaperStart& st, const Variant& v, double mount_deg) {
    testing::LoopSetup s = base;
    s.config.strategy = v.strategy;
    s.config.gains.units = v.units;
    s.spec = testing::square_spec(st.side_mm);
    s.goal = {0.0, st.goal_mm};
    vision::DetectorOptions options = cell.detector;
    options.method = v.method;
    const vision::Detector detector(cell.camera, options);
    std::mt19937_64 rng(1806);
    std::normal_distribution<double> n(0.0, 1.0);
    Row row;
    for (int seed = 0; seed < seeds; ++seed) {
      const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const geometry::Pose mount = geometry::make_pose(
          Eigen::AngleAxisd(geometry::deg_to_rad(mount_deg), axis).matrix(), {0, 0, 0});
      s.sim.tool_T_cam_true = s.tool_T_cam * configured_error * mount;
      s.sim.seed = 100 + static_cast<std::uint64_t>(seed);
      s.sim.effects.noise_seed = 900 + static_cast<std::uint64_t>(seed);
      add(row, testing::run_alignment(s, st.cam_T_marker, detector));
    }
    return row;
  };

  fmt::print(
      "Sim: {}, plus a 1 deg hand-eye rotation error about a random axis per seed; {} seeds per "
      "row.\n",
      cell.source, seeds);
  for (const auto& st : starts)
    fmt::print("delta = {:.1f} px is {:.2f} deg of tilt for the {}.\n", base.config.delta_px,
               delta_as_degrees(base.camera, st.side_mm, st.goal_mm, base.config.delta_px),
               st.label);
  fmt::print(
      "\n| start | strategy | detector | gains | aligned | fine moves mean (max) | of which 2.1 / "
      "2.2 | lateral mm mean / max | "
      "depth mm | tilt deg | yaw deg |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& st : starts) {
    fmt::print(
        "| {} | the paper (Table 3, 4) | contour vertices | ? | 1/1 | {} | ? | <= 1.2 | | <= 1.0 | "
        "|\n",
        st.label, st.paper_fine_moves);
    for (const auto& v : variants) {
      const Row row = run_row(st, v, 1.0);
      fmt::print(
          "| {} | {} | {} | {} | {}/{}{} | {:.2f} ({:.0f}) | {:.2f} / {:.2f} | {:.3f} / {:.3f} | "
          "{:.3f} | {:.3f} | {:.3f} |\n",
          st.label, control::to_string(v.strategy),
          v.method == DetectionMethod::paper ? "paper (contour vertices)" : "subpixel",
          v.strategy == Strategy::paper ? std::string(control::to_string(v.units))
                                        : std::string("-"),
          row.aligned, row.runs, row.first_failure.empty() ? "" : " (" + row.first_failure + ")",
          mean(row.fine), max_of(row.fine), mean(row.translate), mean(row.rotate),
          mean(row.lateral), max_of(row.lateral), mean(row.depth), mean(row.tilt), mean(row.yaw));
    }
  }
  // How the count depends on the coarse error: the paper's pipeline and gains, mounting errors
  // from none to 2 degrees.
  fmt::print(
      "\nThe paper's pipeline (paper detector, mm_per_px), by the size of the hand-eye rotation "
      "error:\n\n"
      "| start | mounting error deg | aligned | fine moves mean (max) | of which 2.1 / 2.2 | "
      "lateral mm | depth mm | tilt deg |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const auto& st : starts)
    for (const double mount : {0.0, 0.5, 1.0, 2.0}) {
      const Row row = run_row(st, variants[0], mount);
      fmt::print(
          "| {} | {:.1f} | {}/{} | {:.2f} ({:.0f}) | {:.2f} / {:.2f} | {:.3f} | {:.3f} | {:.3f} "
          "|\n",
          st.label, mount, row.aligned, row.runs, mean(row.fine), max_of(row.fine),
          mean(row.translate), mean(row.rotate), mean(row.lateral), mean(row.depth),
          mean(row.tilt));
    }
  return 0;
}
