// Named loggers per part of the daemon, and a limiter for warnings that repeat.
//
// Every line names the part it comes from (`hiwin`, `camera`, `daemon`, `control`, ...) through
// spdlog's logger name, so the pattern's `%n` says where a line came from and `journalctl | grep`
// can pick one part, instead of each message carrying its own "hiwin: " prefix. All named loggers
// share the process logger's sinks, pattern and level (`log::init`), so `--verbose` applies to all.
//
// This is the one file in lib/ that knows spdlog (target `parapick_log`); drivers/ and app/ log,
// the core (vision, control, cell) does not: it returns results and emits events.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <spdlog/logger.h>

namespace parapick::log {

/// Sets up the process logger: stderr, the pattern "TIME LEVEL PART: message", `level` for every
/// logger made before or after. Call once, early in main(); without it the loggers still work
/// (spdlog's default sink) so unit tests need nothing.
void init(spdlog::level::level_enum level);
/// Changes the level of every logger (CLI11's parse callback knows `--verbose` only after init).
void set_level(spdlog::level::level_enum level);

/// The logger of one part, made on first use with the process logger's sinks and kept for the
/// process. Thread-safe. `part` is short and lower case; it is what `%n` prints.
std::shared_ptr<spdlog::logger> get(std::string_view part);

/// A file's logger as a namespace-scope constant, `const log::Part hiwin_log("hiwin");`, used as
/// `hiwin_log->warn(...)` (named after its file: unity builds put several files in one unit). Made
/// on first use, not at static initialisation (spdlog's registry may not exist yet then);
/// thread-safe.
class Part {
 public:
  constexpr explicit Part(std::string_view name) : name_(name) {}
  spdlog::logger* operator->() const {
    std::call_once(made_, [this] { logger_ = get(name_); });
    return logger_.get();
  }

 private:
  std::string_view name_;
  mutable std::once_flag made_;
  mutable std::shared_ptr<spdlog::logger> logger_;
};

/// One condition that may be reported on every attempt (a watchdog ping, a reconnect, an accept)
/// is one warning, then at most one line per `every` with the newest text and how many times it
/// repeated; a new condition (another key) is printed at once, and `clear()` says when the
/// condition ended. The key tells conditions apart where the text carries changing figures ("quiet
/// for 31 s"). Time is passed in, so a test needs no clock. Not thread-safe: one owner (a loop, a
/// timer's handler) uses it.
class RepeatLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RepeatLimiter(Clock::duration every) : every_(every) {}

  /// What to print for the condition `key` seen at `now` and described by `text`, or nothing while
  /// it repeats within `every`: the text itself the first time (or when the key changed), then
  /// "TEXT (N more times in the last S s)".
  std::optional<std::string> note(const std::string& key, const std::string& text,
                                  Clock::time_point now);
  /// The text is the key.
  std::optional<std::string> note(const std::string& text, Clock::time_point now) {
    return note(text, text, now);
  }
  /// The condition ended: "TEXT: no longer (N more times since the last line)" when it had been
  /// reported, else nothing. The next note() prints at once.
  std::optional<std::string> clear();
  /// Times the current text was seen and not printed since its last line.
  int suppressed() const { return suppressed_; }

 private:
  Clock::duration every_;
  std::string key_, text_;
  std::optional<Clock::time_point> printed_at_;
  int suppressed_ = 0;
};

}  // namespace parapick::log
