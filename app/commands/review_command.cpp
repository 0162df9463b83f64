// parapick review LOGS...|DIR... [--since T] [--until T] [--shift HH:MM-HH:MM] [--by-cell] [--json]
// [--html REPORT.html] The shift review of lib/review: a terminal summary, JSON for other programs,
// or an HTML report.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands/command_guard.hpp"
#include "app/commands/commands.hpp"
#include "drivers/camera/image_file.hpp"
#include "lib/common/file_io.hpp"
#include "lib/review/review.hpp"

namespace parapick::app {

namespace {

struct ReviewOptions {
  std::vector<std::string> paths;
  std::string since, until, shift, html;
  bool json = false, by_cell = false;
};

template <typename Page>
int write_html(const ReviewOptions& opt, Page page) {
  return guard_command("parapick review", Blame::input, [&] {
    if (!opt.html.empty()) common::write_file_atomically(opt.html, page());
    return kExitOk;
  });
}

int by_cell(const ReviewOptions& opt, review::Review& r) {
  const std::vector<review::CellReview> cells = review::split_by_cell(r);
  const int written = write_html(opt, [&] { return review::to_html(r, cells); });
  if (written != kExitOk) return written;
  if (opt.json)
    std::cout << review::to_json(cells).dump(2) << "\n";
  else
    std::cout << review::to_text(r, cells)
              << (opt.html.empty() ? "" : "report: " + opt.html + "\n");
  return kExitOk;
}

int run_review_command(const ReviewOptions& opt) {
  review::Filter f;
  auto time_option = [](const std::string& name, const std::string& v,
                        std::optional<std::int64_t>& out) {
    if (v.empty()) return true;
    out = review::parse_time_ms(v);
    if (!out)
      std::cerr << fmt::format(
          "parapick review: {} '{}': a time is allowed: 2026-12-12 (local midnight), "
          "2026-12-12T06:00 (local) "
          "or 2026-12-12T06:00:00Z (UTC)\n",
          name, v);
    return out.has_value();
  };
  if (!time_option("--since", opt.since, f.since_ms) ||
      !time_option("--until", opt.until, f.until_ms))
    return kExitBadInput;
  if (!opt.shift.empty()) {
    f.shift_min = review::parse_shift(opt.shift);
    if (!f.shift_min) {
      std::cerr << fmt::format(
          "parapick review: --shift '{}': HH:MM-HH:MM local time is allowed, e.g. 22:00-06:00\n",
          opt.shift);
      return kExitBadInput;
    }
  }
  for (const auto& p : opt.paths)
    if (!std::filesystem::exists(p)) {
      std::cerr << fmt::format("parapick review: {}: no such file or directory\n", p);
      return kExitBadInput;
    }
  if (opt.by_cell)  // each directory is a cell (or several): one without a log is a mistake
    for (const auto& p : opt.paths)
      if (std::filesystem::is_directory(p) && review::log_files(p).empty()) {
        std::cerr << fmt::format(
            "parapick review: {}: no event log in it (events-*.jsonl); --by-cell needs a log in "
            "every directory given\n",
            p);
        return kExitBadInput;
      }
  review::Review r = review::read_logs(opt.paths, f);
  if (r.files.empty()) {
    std::cerr << "parapick review: no event log found (events-*.jsonl in the directories given, or "
                 "files)\n";
    return kExitBadInput;
  }
  if (opt.by_cell) return by_cell(opt, r);
  const review::Summary s = review::summarize(r);
  const int written = write_html(opt, [&] { return review::to_html(r, s); });
  if (written != kExitOk) return written;
  if (opt.json)
    std::cout << review::to_json(r, s).dump(2) << "\n";
  else
    std::cout << review::to_text(r, s) << (opt.html.empty() ? "" : "report: " + opt.html + "\n");
  return kExitOk;
}

}  // namespace

void add_review_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ReviewOptions>();
  CLI::App* cmd = app.add_subcommand(
      "review",
      "What happened on the cell: operations, success rate, failures by reason, cycle times, moves "
      "per alignment,\n"
      "final errors and the coarse correction's trend (a drift warning), from the event logs that "
      "run and serve\n"
      "write (--log-dir). Garbled lines, unknown schema versions and missing snapshots are "
      "counted, not fatal.\n"
      "Example: parapick review /var/log/parapick --since 2026-12-12T06:00 --html shift.html");
  cmd->add_option("logs", opt->paths,
                  "Log directories (events-*.jsonl and snapshots/) or event-log files")
      ->required();
  cmd->add_option("--since", opt->since,
                  "From this time: 2026-12-12, 2026-12-12T06:00 (local) or ...T06:00:00Z (UTC)");
  cmd->add_option("--until", opt->until, "Up to (not including) this time, same forms");
  cmd->add_option(
      "--shift", opt->shift,
      "Only this local time of day, HH:MM-HH:MM (22:00-06:00 spans midnight), on every day");
  cmd->add_flag(
      "--json", opt->json,
      "Print JSON (operations, succeeded, failed, failures_by_reason, cycle_time_s, ...)");
  cmd->add_option("--html", opt->html,
                  "Also write a self-contained HTML report with plots and failure snapshots");
  cmd->add_flag("--by-cell", opt->by_cell,
                "One row per cell (an event's cell_name, or its log directory's name for older "
                "logs); with --json {\"cells\": [...]}, with --html the cells side by side");
  cmd->callback([opt, &exit_code] { exit_code = run_review_command(*opt); });
}

}  // namespace parapick::app
