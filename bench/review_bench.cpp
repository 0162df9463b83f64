// Reviewing a week of logs: generates seven daily event logs of 100,000 operations in all (the
// sequencer's own event format, lib/cell/events.hpp, about 13 lines per operation, 2 % failures
// with snapshots), then times `parapick review`'s work on them: reading, summarising, the JSON
// and the HTML report. Prints figures, asserts nothing.
// Usage: parapick_review_bench [OPERATIONS] [DIR]   (DIR is kept when given)
#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>

#include "lib/cell/events.hpp"
#include "lib/review/review.hpp"

namespace fs = std::filesystem;
using namespace parapick;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void generate(const fs::path& dir, int operations) {
  fs::create_directories(dir / "snapshots");
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto week_start = std::chrono::sys_days{std::chrono::year{2026} / 12 / 7};
  const int per_day = (operations + 6) / 7;
  int written = 0;
  for (int day = 0; day < 7 && written < operations; ++day) {
    const auto date = std::chrono::year_month_day{week_start + std::chrono::days{day}};
    std::ofstream out(
        dir / fmt::format("events-{:04d}-{:02d}-{:02d}.jsonl", static_cast<int>(date.year()),
                          static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day())));
    auto t = std::chrono::system_clock::time_point(week_start + std::chrono::days{day} +
                                                   std::chrono::hours{6});
    cell::Event job;
    job.kind = cell::EventKind::job_start;
    job.time = t;
    out << cell::to_json(job).dump() << "\n";
    for (int i = 0; i < per_day && written < operations; ++i, ++written) {
      cell::Event e;
      e.cycle = i / 3;
      e.operation = i % 3;
      e.part = "red_block";
      e.target = "slot_red";
      e.time = t;
      e.kind = cell::EventKind::operation_start;
      out << cell::to_json(e).dump() << "\n";
      const bool fails = rng() % 50 == 0;
      for (const cell::OperationPhase phase :
           {cell::OperationPhase::pick, cell::OperationPhase::place}) {
        e.phase = phase;
        for (int step = 0; step < 3; ++step) {
          e.kind = step == 0 ? cell::EventKind::look : cell::EventKind::step;
          e.state = step == 0 ? control::AlignState::coarse : control::AlignState::fine_pose;
          const double scale = step == 0 ? 20.0 : 0.5;
          e.errors = vision::ImageErrors{scale * n(rng),       scale * n(rng), 0.1 * scale * n(rng),
                                         0.1 * scale * n(rng), 0.01 * n(rng),  scale * n(rng)};
          e.move = geometry::Pose::Identity();
          e.move->translation() =
              Eigen::Vector3d(scale * n(rng), scale * n(rng), 2 * scale * n(rng));
          e.quality = vision::DetectionQuality{};
          vision::Corners corners;
          for (int k = 0; k < 4; ++k)
            corners[static_cast<std::size_t>(k)] =
                Eigen::Vector2d(300 + 100 * (k % 2), 500 + 100 * (k / 2));
          e.corners_px = corners;
          e.moves = step;
          e.compute_ms = 1.2;
          t += std::chrono::milliseconds(400);
          e.time = t;
          out << cell::to_json(e).dump() << "\n";
        }
        e.move.reset();
        e.kind = cell::EventKind::aligned;
        e.state = control::AlignState::aligned;
        e.moves = 2;
        out << cell::to_json(e).dump() << "\n";
        e.errors.reset();
        e.quality.reset();
        e.corners_px.reset();
        e.moves = -1;
        e.compute_ms = -1;
        e.state.reset();
        e.kind = cell::EventKind::gripping;
        out << cell::to_json(e).dump() << "\n";
        e.kind =
            phase == cell::OperationPhase::pick ? cell::EventKind::pick : cell::EventKind::place;
        out << cell::to_json(e).dump() << "\n";
      }
      e.phase.reset();
      e.kind = cell::EventKind::operation_end;
      e.duration_s = 9.0 + 0.5 * n(rng);
      e.outcome = fails ? "marker_not_found" : "ok";
      e.message = fails ? "marker 'square' not found at the look pose" : "";
      t += std::chrono::milliseconds(static_cast<int>(e.duration_s * 1000) - 2400);
      e.time = t;
      out << cell::to_json(e).dump() << "\n";
      e.duration_s = -1;
      e.outcome.clear();
      e.message.clear();
      if (fails && written % 5 == 0) {  // snapshots are capped: one failure in five keeps one
        const std::string base =
            fmt::format("snap-{}-c{}-o{}-marker_not_found", written, e.cycle, e.operation);
        e.kind = cell::EventKind::operation_end;
        e.outcome = "marker_not_found";
        std::ofstream(dir / "snapshots" / (base + ".jsonl")) << cell::to_json(e).dump() << "\n";
        std::ofstream(dir / "snapshots" / (base + ".jpg"))
            << std::string(60000, '\xff');  // the size of a real one
        e.outcome.clear();
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int operations = argc > 1 ? std::atoi(argv[1]) : 100000;
  const bool keep = argc > 2;
  const fs::path dir =
      keep ? fs::path(argv[2])
           : fs::temp_directory_path() / fmt::format("parapick-review-bench-{}", ::getpid());
  auto t0 = Clock::now();
  generate(dir, operations);
  std::uintmax_t bytes = 0;
  for (const auto& f : fs::recursive_directory_iterator(dir))
    if (f.is_regular_file()) bytes += f.file_size();
  fmt::print("generated {} operations in {:.1f} s: {:.0f} MB of logs and snapshots in {}\n",
             operations, seconds_since(t0), bytes / 1048576.0, dir.string());
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  t0 = Clock::now();
  const review::Review r = review::read_logs({dir.string()}, {});
  const double read_s = seconds_since(t0);
  const review::Summary s = review::summarize(r);
  const double summary_s = seconds_since(t0);
  const std::string json = review::to_json(r, s).dump();
  const std::string html = review::to_html(r, s);
  const double total_s = seconds_since(t0);
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  fmt::print("reviewed {} lines, {} operations ({} failed), {} alignments, {} snapshots\n", r.lines,
             s.operations, s.failed, r.alignments.size(), r.snapshots.size());
  fmt::print(
      "time: read {:.2f} s, + summary {:.2f} s, + JSON and HTML ({:.1f} MB) {:.2f} s in all\n",
      read_s, summary_s, html.size() / 1048576.0, total_s);
  fmt::print(
      "peak resident memory: {:.0f} MB (the generator's share before reviewing: {:.0f} MB)\n",
      after.ru_maxrss / 1024.0, before.ru_maxrss / 1024.0);
  if (!keep) fs::remove_all(dir);
  return 0;
}
