// The learned first-move correction (issue 15, item 5), measured: six cycles of the demo job in
// the simulated cell as the daemon runs them (a freshly stocked cell each cycle, one correction
// table kept across them), learning off and on; the parts restocked where the seed puts them
// (they vary from cycle to cycle) or always in the same places. Prints the robot moves of each
// of the six alignments per cycle, and the largest true lateral error and tilt. Markdown.
//   build/bin/parapick_learning_bench
#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "lib/config/cell_file.hpp"
#include "lib/config/job_file.hpp"
#include "lib/control/learned_correction.hpp"
#include "tests/support/sim_run.hpp"

int main() {
  using namespace parapick;
  const auto cell = config::load_cell_file(PARAPICK_SOURCE_DIR "/config/cell.yaml");
  const auto job = config::load_job_file(PARAPICK_SOURCE_DIR "/config/jobs/demo.yaml");
  fmt::print(
      "| parts restocked | learning | moves per alignment, cycles 1 to 6 | worst lateral mm | "
      "worst tilt deg |\n|---|---|---|---|---|\n");
  for (const bool same_places : {false, true})
    for (const bool learn : {false, true}) {
      config::CellConfig c = cell;
      c.alignment.strategy = control::Strategy::fast;
      c.learn.enabled = learn;
      control::CorrectionTable table(c.learn);
      std::string moves;
      double lateral = 0, tilt = 0;
      for (int cycle = 0; cycle < 6; ++cycle) {
        config::CellConfig cc = c;
        cc.sim.seed = 500 + static_cast<std::uint64_t>(same_places ? 0 : cycle);
        cc.sim.effects.noise_seed = 900 + static_cast<std::uint64_t>(cycle);
        testing::SimRun run(cc, job);
        const auto report = run.run([&](cell::Sequencer& s) { s.set_corrections(&table); });
        moves += cycle ? " / " : "";
        for (const auto& op : report.operations)
          for (const cell::AlignmentReport* a :
               {static_cast<const cell::AlignmentReport*>(&op.pick),
                static_cast<const cell::AlignmentReport*>(&op.place)}) {
            moves += std::to_string(a->moves_coarse + a->moves_fine);
            if (a->truth)
              lateral = std::max(lateral, a->truth->lateral_mm),
              tilt = std::max(tilt, a->truth->tilt_deg);
          }
      }
      fmt::print("| {} | {} | {} | {:.3f} | {:.3f} |\n",
                 same_places ? "in the same places" : "where each cycle's seed puts them",
                 learn ? "on" : "off", moves, lateral, tilt);
    }
  return 0;
}
