#include "lib/cell/event_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace parapick::cell {

namespace fs = std::filesystem;

std::string event_log_name(const LogPolicy& policy, const std::tm& local) {
  std::tm day = local;
  if (!policy.per_shift || policy.shift_starts_min.empty())
    return fmt::format("events-{:04d}-{:02d}-{:02d}.jsonl", day.tm_year + 1900, day.tm_mon + 1, day.tm_mday);
  const int now = local.tm_hour * 60 + local.tm_min;
  int start = policy.shift_starts_min.back();
  bool yesterday = true;
  for (const int s : policy.shift_starts_min)
    if (s <= now) {
      start = s;
      yesterday = false;
    }
  if (yesterday) {  // before the first shift of the day: the night shift that began yesterday
    day.tm_mday -= 1;
    day.tm_hour = 12;  // away from any daylight-saving edge
    const std::time_t t = std::mktime(&day);
    localtime_r(&t, &day);
  }
  return fmt::format("events-{:04d}-{:02d}-{:02d}-{:02d}{:02d}.jsonl", day.tm_year + 1900, day.tm_mon + 1, day.tm_mday, start / 60,
                     start % 60);
}

int enforce_cap(const std::string& dir, const std::string& prefix, std::uint64_t max_bytes, int max_files, const std::string& keep) {
  std::error_code ec;
  std::vector<std::pair<std::string, std::uint64_t>> files;
  std::uint64_t total = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_regular_file(ec)) continue;
    const auto size = entry.file_size(ec);
    if (ec) continue;
    files.emplace_back(name, size);
    total += size;
  }
  std::sort(files.begin(), files.end());
  int deleted = 0;
  auto count = static_cast<int>(files.size());
  for (const auto& [name, size] : files) {
    if (total <= max_bytes && (max_files <= 0 || count <= max_files)) break;
    if (name == keep) continue;
    if (fs::remove(fs::path(dir) / name, ec)) {
      total -= size;
      --count;
      ++deleted;
    }
  }
  return deleted;
}

RotatingEventLog::RotatingEventLog(LogPolicy policy) : policy_(std::move(policy)) {
  std::error_code ec;
  fs::create_directories(policy_.dir, ec);
  if (ec || !fs::is_directory(policy_.dir)) throw std::runtime_error(policy_.dir + ": cannot create the log directory: " + ec.message());
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  open_for(event_log_name(policy_, tm));
  if (!out_) throw std::runtime_error(path() + ": cannot open the event log for appending");
}

std::string RotatingEventLog::path() const {
  std::lock_guard lock(mutex_);
  return (fs::path(policy_.dir) / name_).string();
}

void RotatingEventLog::open_for(const std::string& name) {
  out_.close();
  out_.clear();
  name_ = name;
  out_.open(fs::path(policy_.dir) / name_, std::ios::app);
  enforce_cap(policy_.dir, "events-", policy_.max_total_bytes, 0, name_);
  writes_since_cap_ = 0;
}

void RotatingEventLog::emit(const Event& e) noexcept {
  try {
    const std::string line = to_json(e).dump() + "\n";
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    localtime_r(&t, &tm);
    const std::string name = event_log_name(policy_, tm);
    std::lock_guard lock(mutex_);
    if (name != name_) open_for(name);
    out_ << line;
    out_.flush();
    // The cap is checked every so often, not at every line: a directory listing per event would
    // cost more than the event.
    if (++writes_since_cap_ >= 1000) {
      writes_since_cap_ = 0;
      enforce_cap(policy_.dir, "events-", policy_.max_total_bytes, 0, name_);
    }
    if (!out_ && !reported_failure_) {
      reported_failure_ = true;
      std::fprintf(stderr, "parapick: %s/%s: writing the event log failed; events are being lost\n", policy_.dir.c_str(), name_.c_str());
    }
  } catch (...) {
  }
}

}  // namespace parapick::cell
