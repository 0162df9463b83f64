#include "app/commands/console_progress.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>

namespace parapick::app {

ConsoleProgress::ConsoleProgress(std::size_t operations_per_cycle, int cycles, bool terminal)
    : per_cycle_(operations_per_cycle), cycles_(cycles), terminal_(terminal) {
  log_ = spdlog::get("run");
  if (!log_) log_ = spdlog::stdout_color_mt("run");
  log_->set_level(spdlog::level::info);
}

void ConsoleProgress::emit(const cell::Event& e) noexcept {
  using K = cell::EventKind;
  try {
    const std::size_t n = per_cycle_ * static_cast<std::size_t>(cycles_);
    const std::size_t i = static_cast<std::size_t>(e.cycle) * per_cycle_ +
                          static_cast<std::size_t>(std::max(e.operation, 0)) + 1;
    const std::string head = fmt::format("[{}/{}] {} -> {}", i, n, e.part, e.target);
    if (terminal_) {
      std::string line;
      if (e.kind == K::operation_end || e.kind == K::job_end) {
        if (e.kind == K::operation_end)
          std::printf("\r\033[K%s: %s%s\n", head.c_str(), e.outcome.c_str(),
                      e.message.empty() ? "" : (" (" + e.message + ")").c_str());
        std::fflush(stdout);
        return;
      }
      if (e.operation < 0) return;
      line = fmt::format("{}: {} {}{}", head, e.phase ? to_string(*e.phase) : to_string(e.kind),
                         e.state ? control::to_string(*e.state) : "",
                         e.moves >= 0 ? fmt::format(", {} moves", e.moves) : "");
      std::printf("\r\033[K%s", line.c_str());
      std::fflush(stdout);
      return;
    }
    if (e.kind == K::job_start)
      log_->info("job: {}", e.message);
    else if (e.kind == K::operation_start)
      log_->info("{}: start", head);
    else if (e.kind == K::aligned)
      log_->info("{}: {} aligned after {} moves{}", head, e.phase ? to_string(*e.phase) : "",
                 e.moves,
                 e.truth ? fmt::format(" (true error {:.3f} mm lateral, {:.3f} mm depth, {:.3f} "
                                       "deg tilt, {:.3f} deg yaw)",
                                       e.truth->lateral_mm, e.truth->depth_mm, e.truth->tilt_deg,
                                       e.truth->yaw_deg)
                         : "");
    else if (e.kind == K::pick || e.kind == K::place)
      log_->info("{}: {}", head, e.kind == K::pick ? "picked" : "placed");
    else if (e.kind == K::placed && e.placed)
      log_->log(e.outcome == "ok" ? spdlog::level::info : spdlog::level::warn,
                "{}: seen placed {:.3f} mm / {:.3f} deg off{}{}", head, e.placed->mm(),
                e.placed->deg(),
                e.placed_truth ? fmt::format(" (true {:.3f} mm / {:.3f} deg)", e.placed_truth->mm(),
                                             e.placed_truth->deg())
                               : "",
                e.placement_correction
                    ? fmt::format(", released with a learned {:.3f} mm / {:.3f} deg",
                                  e.placement_correction->mm(), e.placement_correction->deg())
                    : "");
    else if (e.kind == K::placed || (e.kind == K::step && !e.outcome.empty()))
      log_->warn("{}: {}: {}", head, e.outcome, e.message);
    else if (e.kind == K::operation_end) {
      if (e.outcome == "ok")
        log_->info("{}: ok", head);
      else
        log_->warn("{}: {}: {}", head, e.outcome, e.message);
    } else if (e.kind == K::job_end)
      log_->info("job {}{}", e.outcome, e.message.empty() ? "" : ": " + e.message);
  } catch (...) {
  }
}

}  // namespace parapick::app
