#include "lib/cell/event_log.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "lib/common/file_io.hpp"
#include "lib/common/time.hpp"

namespace parapick::cell {

namespace fs = std::filesystem;
using config::LogPolicy;

std::string event_log_name(const LogPolicy& policy, const std::tm& local) {
  std::tm day = local;
  if (!policy.per_shift || policy.shift_starts_min.empty())
    return fmt::format("events-{:04d}-{:02d}-{:02d}.jsonl", day.tm_year + 1900, day.tm_mon + 1,
                       day.tm_mday);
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
  return fmt::format("events-{:04d}-{:02d}-{:02d}-{:02d}{:02d}.jsonl", day.tm_year + 1900,
                     day.tm_mon + 1, day.tm_mday, start / 60, start % 60);
}

int enforce_cap(const std::string& dir, const std::string& prefix, std::uint64_t max_bytes,
                int max_files, const std::string& keep) {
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

namespace {

std::uint64_t total_size(const std::string& dir, const std::string& prefix,
                         const std::string& except) {
  std::error_code ec;
  std::uint64_t total = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name == except || !entry.is_regular_file(ec)) continue;
    const auto size = entry.file_size(ec);
    if (!ec) total += size;
  }
  return total;
}

}  // namespace

RotatingEventLog::RotatingEventLog(LogPolicy policy) : policy_(std::move(policy)) {
  std::error_code ec;
  fs::create_directories(policy_.dir, ec);
  if (ec || !fs::is_directory(policy_.dir))
    throw std::runtime_error(policy_.dir + ": cannot create the log directory: " + ec.message());
  std::lock_guard lock(mutex_);
  open_for(event_log_name(policy_, common::local_now()));
  if (fd_ < 0)
    throw std::runtime_error(
        (fs::path(policy_.dir) / name_).string() +
        ": cannot open the event log for appending: " + std::strerror(open_errno_));
}

RotatingEventLog::~RotatingEventLog() {
  if (fd_ >= 0) ::close(fd_);
}

std::string RotatingEventLog::path() const {
  std::lock_guard lock(mutex_);
  return (fs::path(policy_.dir) / name_).string();
}

std::uint64_t RotatingEventLog::lost() const {
  std::lock_guard lock(mutex_);
  return lost_;
}

void RotatingEventLog::open_for(const std::string& name) {
  if (fd_ >= 0) ::close(fd_);
  name_ = name;
  const std::string file = (fs::path(policy_.dir) / name_).string();
  // Read-write only to look at the last byte; O_APPEND puts every write at the end.
  fd_ = ::open(file.c_str(), O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC,
               0666);  // the umask decides (the unit's: 0640)
  open_errno_ = fd_ < 0 ? errno : 0;
  current_bytes_ = 0;
  if (fd_ >= 0) {
    struct stat st {};
    if (::fstat(fd_, &st) == 0) current_bytes_ = static_cast<std::uint64_t>(st.st_size);
    // A line cut short by a full disk would glue itself to the next one: start on a fresh line.
    char last = '\n';
    if (current_bytes_ > 0 && ::pread(fd_, &last, 1, static_cast<off_t>(current_bytes_ - 1)) == 1 &&
        last != '\n') {
      if (common::write_fully(fd_, "\n"))
        ++current_bytes_;
      else {
        ::close(fd_);
        fd_ = -1;
      }
    }
  }
  enforce_cap(policy_.dir, "events-", policy_.max_total_bytes, 0, name_);
  other_bytes_ = total_size(policy_.dir, "events-", name_);
}

bool RotatingEventLog::make_room(std::uint64_t more) {
  if (other_bytes_ + current_bytes_ + more <= policy_.max_total_bytes) return true;
  if (current_bytes_ + more > policy_.max_total_bytes) return false;
  // enforce_cap counts the current file (never deleted) in the total.
  enforce_cap(policy_.dir, "events-", policy_.max_total_bytes - more, 0, name_);
  other_bytes_ = total_size(policy_.dir, "events-", name_);
  return other_bytes_ + current_bytes_ + more <= policy_.max_total_bytes;
}

void RotatingEventLog::note_loss(const char* why) {
  ++lost_;
  if (lost_in_episode_++ == 0)
    std::fprintf(stderr, "parapick: %s/%s: %s; events are being lost\n", policy_.dir.c_str(),
                 name_.c_str(), why);
}

void RotatingEventLog::emit(const Event& e) noexcept {
  try {
    const std::string line = to_json(e).dump() + "\n";
    const std::string name = event_log_name(policy_, common::local_now());
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    if (name != name_ || (failing_ && now >= retry_at_)) {
      open_for(name);
      failing_ = fd_ < 0;
      if (failing_) retry_at_ = now + std::chrono::seconds(1);
    }
    if (failing_) {
      note_loss("the event log cannot be written");
      return;
    }
    if (!make_room(line.size())) {
      note_loss("the file being written alone has reached logging.max_total_mb");
      return;
    }
    if (!common::write_fully(fd_, line)) {
      failing_ = true;
      retry_at_ = now + std::chrono::seconds(1);
      note_loss("writing the event log failed");
      return;
    }
    current_bytes_ += line.size();
    if (lost_in_episode_ > 0) {
      std::fprintf(stderr, "parapick: %s/%s: writing the event log again; %llu events were lost\n",
                   policy_.dir.c_str(), name_.c_str(),
                   static_cast<unsigned long long>(lost_in_episode_));
      lost_in_episode_ = 0;
    }
  } catch (...) {
  }
}

}  // namespace parapick::cell
