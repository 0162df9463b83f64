#include "lib/common/log.hpp"

#include <mutex>

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace parapick::log {
namespace {
constexpr const char* kPattern = "%Y-%m-%dT%H:%M:%S.%e %^%l%$ %n: %v";
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

void init(spdlog::level::level_enum level) {
  std::lock_guard lock(registry_mutex());
  if (!spdlog::get("parapick")) spdlog::set_default_logger(spdlog::stderr_color_mt("parapick"));
  spdlog::set_pattern(kPattern);  // every registered logger, and those initialize_logger makes
  spdlog::set_level(level);
}

void set_level(spdlog::level::level_enum level) {
  spdlog::set_level(level);
}

std::shared_ptr<spdlog::logger> get(std::string_view part) {
  const std::string name(part);
  std::lock_guard lock(registry_mutex());  // get-or-make is one step: two threads, one logger
  if (auto existing = spdlog::get(name)) return existing;
  const auto& sinks = spdlog::default_logger()->sinks();
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  spdlog::initialize_logger(logger);  // the registry's pattern and level, and registered by name
  return logger;
}

std::optional<std::string> RepeatLimiter::note(const std::string& key, const std::string& text,
                                               Clock::time_point now) {
  text_ = text;
  if (!printed_at_ || key != key_) {
    key_ = key;
    printed_at_ = now;
    suppressed_ = 0;
    return text;
  }
  if (now - *printed_at_ < every_) {
    ++suppressed_;
    return std::nullopt;
  }
  const auto seconds = std::chrono::duration<double>(now - *printed_at_).count();
  std::string line =
      fmt::format("{} ({} more times in the last {:.0f} s)", text, suppressed_ + 1, seconds);
  printed_at_ = now;
  suppressed_ = 0;
  return line;
}

std::optional<std::string> RepeatLimiter::clear() {
  if (!printed_at_) return std::nullopt;
  std::string line = suppressed_ > 0 ? fmt::format(
                                           "{}: no longer ({} more times since the last "
                                           "line)",
                                           text_, suppressed_)
                                     : fmt::format("{}: no longer", text_);
  printed_at_.reset();
  key_.clear();
  text_.clear();
  suppressed_ = 0;
  return line;
}

}  // namespace parapick::log
