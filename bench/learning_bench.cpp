// The learned first-move correction (issue 15, item 5), measured: cycles of the demo job in the
// simulated cell as the daemon runs them (a freshly stocked cell each cycle, one correction table
// kept across them), learning off and on; the parts restocked where the seed puts them (they vary
// from cycle to cycle) or always in the same places. Prints the robot moves of each of the six
// alignments per cycle, how many alignments from cycle 4 on took one move, and the largest true
// errors from cycle 4 on. Markdown.
//   build/bin/parapick_learning_bench [CYCLES [SEED [CELL]]]   (8, 500, config/cell.yaml)
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/control/learned_correction.hpp"
#include "tests/support/sim_run.hpp"

int main(int argc, char** argv) {
  using namespace parapick;
  const int cycles = argc > 1 ? std::max(1, std::atoi(argv[1])) : 8;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 500;
  const auto cell =
      config::load_cell_file(argc > 3 ? argv[3] : PARAPICK_SOURCE_DIR "/config/cell.yaml");
  const auto job = config::load_job_file(PARAPICK_SOURCE_DIR "/config/jobs/demo.yaml");
  fmt::print(
      "| parts restocked | learning | moves per alignment, cycles 1 to {} | one move from cycle 4 "
      "| "
      "moves, cycles 1-3 / 4+ | worst from cycle 4: lateral mm, depth mm, tilt deg, yaw deg |\n"
      "|---|---|---|---|---|---|\n",
      cycles);
  for (const bool same_places : {false, true})
    for (const bool learn : {false, true}) {
      config::CellConfig c = cell;
      c.alignment.strategy = control::Strategy::fast;
      c.learn.enabled = learn;
      control::CorrectionTable table(c.learn);
      std::string moves;
      int ones = 0, late = 0, moves_early = 0, moves_late = 0, early = 0;
      control::PoseResidual worst;
      for (int cycle = 0; cycle < cycles; ++cycle) {
        config::CellConfig cc = c;
        cc.sim.seed = seed + static_cast<std::uint64_t>(same_places ? 0 : cycle);
        cc.sim.effects.noise_seed = 900 + static_cast<std::uint64_t>(cycle);
        testing::SimRun run(cc, job);
        const auto report = run.run([&](cell::Sequencer& s) { s.set_corrections(&table); });
        moves += cycle ? " / " : "";
        for (const auto& op : report.operations)
          for (const cell::AlignmentReport* a :
               {static_cast<const cell::AlignmentReport*>(&op.pick),
                static_cast<const cell::AlignmentReport*>(&op.place)}) {
            const int m = a->moves_coarse + a->moves_fine;
            moves += std::to_string(m);
            if (cycle < 3) {
              moves_early += m, ++early;
              continue;
            }
            moves_late += m, ++late, ones += m == 1;
            if (a->truth) {
              worst.lateral_mm = std::max(worst.lateral_mm, a->truth->lateral_mm);
              worst.depth_mm = std::max(worst.depth_mm, std::abs(a->truth->depth_mm));
              worst.tilt_deg = std::max(worst.tilt_deg, a->truth->tilt_deg);
              worst.yaw_deg = std::max(worst.yaw_deg, std::abs(a->truth->yaw_deg));
            }
          }
      }
      fmt::print("| {} | {} | {} | {} of {} | {:.2f} / {:.2f} | {:.3f}, {:.3f}, {:.3f}, {:.3f} |\n",
                 same_places ? "in the same places" : "where each cycle's seed puts them",
                 learn ? "on" : "off", moves, ones, late,
                 early ? static_cast<double>(moves_early) / early : 0.0,
                 late ? static_cast<double>(moves_late) / late : 0.0, worst.lateral_mm,
                 worst.depth_mm, worst.tilt_deg, worst.yaw_deg);
    }
  return 0;
}
