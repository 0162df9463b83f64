#include "lib/review/review.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <iterator>
#include <thread>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "lib/common/json_read.hpp"

namespace parapick::review {

namespace fs = std::filesystem;
using common::JsonReader;
using Type = JsonReader::Type;

namespace {

constexpr std::string_view kSchema = "parapick.events/1";
constexpr std::size_t kExamples = 8;
// No line the sequencer writes comes near this; a longer one is damage, skipped and reported.
constexpr std::size_t kMaxLine = std::size_t{1} << 20;

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// A date and time that exist: month 1-12, a day the month has (29 February in leap years only),
// 00:00:00 to 23:59:60 (a leap second).
bool valid_time(int y, int mo, int d, int h, int mi, int s) {
  static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (y < 1970 || y > 9999 || mo < 1 || mo > 12 || d < 1) return false;
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (d > days[mo - 1] + (mo == 2 && leap ? 1 : 0)) return false;
  return h >= 0 && h <= 23 && mi >= 0 && mi <= 59 && s >= 0 && s <= 60;
}

// The fixed layout the sequencer writes; anything else goes through parse_time_ms.
std::optional<std::int64_t> fast_utc_ms(std::string_view t) {
  auto digits = [&](std::size_t at, std::size_t n) -> int {
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) {
      if (i >= t.size() || t[i] < '0' || t[i] > '9') return -1;
      v = v * 10 + (t[i] - '0');
    }
    return v;
  };
  if (t.size() != 24 || t[4] != '-' || t[10] != 'T' || t[19] != '.' || t[23] != 'Z') return std::nullopt;
  const int y = digits(0, 4), mo = digits(5, 2), d = digits(8, 2), h = digits(11, 2), mi = digits(14, 2), s = digits(17, 2),
            ms = digits(20, 3);
  if (ms < 0 || !valid_time(y, mo, d, h, mi, s)) return std::nullopt;
  return ((days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 24 + h) * 60 + mi) * 60000LL + s * 1000LL + ms;
}

int local_minute_of_day(std::int64_t utc_ms) {
  // The local offset changes twice a year at most: cached per hour.
  static thread_local std::int64_t cached_hour = INT64_MIN;
  static thread_local std::int64_t offset_ms = 0;
  const std::int64_t hour = utc_ms / 3600000;
  if (hour != cached_hour) {
    const std::time_t t = static_cast<std::time_t>(hour * 3600);
    std::tm tm{};
    localtime_r(&t, &tm);
    offset_ms = static_cast<std::int64_t>(tm.tm_gmtoff) * 1000;
    cached_hour = hour;
  }
  const std::int64_t local = utc_ms + offset_ms;
  return static_cast<int>(((local / 60000) % 1440 + 1440) % 1440);
}

bool in_filter(const Filter& f, std::int64_t ms) {
  if (f.since_ms && ms < *f.since_ms) return false;
  if (f.until_ms && ms >= *f.until_ms) return false;
  if (f.shift_min) {
    const int m = local_minute_of_day(ms);
    const auto [a, b] = *f.shift_min;
    if (a <= b ? (m < a || m >= b) : (m < a && m >= b)) return false;
  }
  return true;
}

// ms since the epoch through strftime, in local time or UTC.
std::string format_ms(std::int64_t ms, const char* format, bool local) {
  const std::time_t t = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  if (local) localtime_r(&t, &tm);
  else gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

std::string short_local(std::int64_t ms) { return format_ms(ms, "%Y-%m-%d %H:%M", true); }

// Keeps the `kept` alignments that took the most moves; among equals the latest.
void keep_trace(std::vector<Trace>& traces, std::size_t kept, Trace t) {
  if (t.steps.empty() || kept == 0) return;
  if (traces.size() == kept) {
    auto least = std::min_element(traces.begin(), traces.end(), [](const Trace& a, const Trace& b) { return a.moves < b.moves; });
    if (least->moves > t.moves) return;
    traces.erase(least);
  }
  traces.push_back(std::move(t));
}

struct OpenAlignment {
  std::optional<double> coarse_mm;
  std::vector<std::array<double, 6>> steps;
};

class Reader {
 public:
  Reader(const Filter& f, std::size_t traces_kept) : filter_(f), traces_kept_(traces_kept) {}

  void file(const std::string& path, Review& r) {
    std::FILE* in = std::fopen(path.c_str(), "rb");
    if (!in || fs::is_directory(path)) {
      if (in) std::fclose(in);
      ++r.problems.unreadable_files;
      example(r, fmt::format("{}: cannot be read", path));
      return;
    }
    r.files.push_back(path);
    open_ = {};
    // Big reads, lines as views into the buffer: a week of logs is half a gigabyte. Each byte is
    // searched for a newline once, and a line longer than kMaxLine is dropped as it streams past,
    // so memory stays within kMaxLine + kChunk whatever the file holds.
    constexpr std::size_t kChunk = 1 << 20;
    std::string buf;
    std::size_t have = 0;     // bytes in buf
    std::size_t scanned = 0;  // bytes of buf already searched for a newline
    bool skipping = false;    // inside an over-long line, already counted: dropped up to its end
    long number = 0;
    auto take = [&](std::string_view l) {
      ++number;
      ++r.lines;
      if (l.size() > kMaxLine) return too_long(r, path, number);
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      if (!l.empty()) line(l, path, number, r);
    };
    while (true) {
      buf.resize(have + kChunk);
      const std::size_t got = std::fread(buf.data() + have, 1, kChunk, in);
      const bool eof = got == 0;
      have += got;
      std::size_t start = 0;
      for (std::size_t nl; (nl = std::string_view(buf.data(), have).find('\n', scanned)) != std::string_view::npos;) {
        if (skipping) skipping = false;
        else take(std::string_view(buf.data() + start, nl - start));
        start = scanned = nl + 1;
      }
      scanned = have;
      if (eof) {
        if (!skipping && start < have) take(std::string_view(buf.data() + start, have - start));
        break;
      }
      if (!skipping && have - start > kMaxLine) {
        ++number;
        ++r.lines;
        too_long(r, path, number);
        skipping = true;
      }
      if (skipping) start = have;
      buf.erase(0, start);  // the partial line left goes to the front
      have -= start;
      scanned -= start;
    }
    std::fclose(in);
  }

 private:
  void too_long(Review& r, const std::string& path, long number) {
    ++r.problems.long_lines;
    example(r, fmt::format("{}:{}: longer than {} MiB, skipped", path, number, kMaxLine >> 20));
  }
  void example(Review& r, std::string what) {
    if (r.problems.examples.size() < kExamples) r.problems.examples.push_back(std::move(what));
  }
  static std::string_view str(const JsonReader& j, const JsonReader::Value& o, std::string_view key) {
    const auto* v = j.find(o, key);
    return v && v->type == Type::string ? v->text : std::string_view();
  }
  static std::optional<double> num(const JsonReader& j, const JsonReader::Value& o, std::string_view key) {
    const auto* v = j.find(o, key);
    return v && v->type == Type::number ? std::optional(JsonReader::number(*v)) : std::nullopt;
  }
  std::optional<std::array<double, 6>> errors(const JsonReader::Value& o) const {
    const auto* e = j_.find(o, "errors");
    if (!e || e->type != Type::object) return std::nullopt;
    std::array<double, 6> out{};
    static constexpr std::string_view keys[] = {"e1", "e2", "e3", "e4", "e5", "e6"};
    for (int k = 0; k < 6; ++k) {
      const auto v = num(j_, *e, keys[k]);
      if (!v) return std::nullopt;
      out[k] = *v;
    }
    return out;
  }

  void line(std::string_view text, const std::string& path, long number, Review& r) {
    if (!j_.parse(text) || j_.root().type != Type::object) {
      ++r.problems.bad_lines;
      example(r, fmt::format("{}:{}: not a JSON object ({})", path, number, j_.error().empty() ? "another value" : j_.error()));
      return;
    }
    const auto& o = j_.root();
    const std::string_view schema = str(j_, o, "schema");
    if (schema != kSchema) {
      ++r.problems.unknown_schema;
      example(r, fmt::format("{}:{}: schema '{}' is not {}", path, number, schema, kSchema));
      return;
    }
    const std::string_view kind = str(j_, o, "kind");
    if (kind.empty()) {
      ++r.problems.bad_lines;
      example(r, fmt::format("{}:{}: no kind", path, number));
      return;
    }
    std::int64_t ms = 0;
    if (const std::string_view t = str(j_, o, "time"); !t.empty()) {
      auto parsed = fast_utc_ms(t);
      if (!parsed) parsed = parse_time_ms(std::string(t));
      if (parsed) ms = *parsed;
    }
    if (ms != 0 && !in_filter(filter_, ms)) return;
    if (ms == 0 && (filter_.since_ms || filter_.until_ms || filter_.shift_min)) return;  // cannot place it in time
    if (ms != 0) {
      if (r.first_ms == 0 || ms < r.first_ms) r.first_ms = ms;
      r.last_ms = std::max(r.last_ms, ms);
    }
    const int cycle = static_cast<int>(num(j_, o, "cycle").value_or(0));
    const int op = static_cast<int>(num(j_, o, "operation").value_or(-1));
    const std::string_view phase = str(j_, o, "phase");
    if (kind == "job_start") {
      ++r.jobs;
      open_ = {};
    } else if (kind == "look" || kind == "step") {
      auto& a = slot(phase);
      if (const auto e = errors(o)) a.steps.push_back(*e);
      if (!a.coarse_mm && str(j_, o, "state") == "coarse") {
        if (const auto* m = j_.find(o, "move")) {
          const auto* t = j_.find(*m, "t_mm");
          if (t && t->type == Type::array && t->count == 3) {
            double s2 = 0;
            for (std::uint32_t k = 0; k < 3; ++k)
              if (const auto* x = j_.at(*t, k); x && x->type == Type::number) s2 += JsonReader::number(*x) * JsonReader::number(*x);
            a.coarse_mm = std::sqrt(s2);
          }
        }
      }
    } else if (kind == "aligned") {
      OpenAlignment a = std::move(slot(phase));
      slot(phase) = OpenAlignment{};
      Alignment done;
      done.end_ms = ms;
      done.moves = static_cast<int>(num(j_, o, "moves").value_or(0));
      if (const auto e = errors(o)) {
        done.final_errors = *e;
        a.steps.push_back(*e);
      }
      done.coarse_mm = a.coarse_mm;
      r.alignments.push_back(done);
      if (const auto* c = j_.find(o, "correction"); c && c->type == Type::object) {
        auto norm3 = [&](const char* key) {
          double s2 = 0;
          if (const auto* v = j_.find(*c, key); v && v->type == Type::array && v->count == 3)
            for (std::uint32_t k = 0; k < 3; ++k)
              if (const auto* x = j_.at(*v, k); x && x->type == Type::number) s2 += JsonReader::number(*x) * JsonReader::number(*x);
          return std::sqrt(s2);
        };
        const std::string station(str(j_, o, phase == "place" ? "target" : "part"));
        const std::string key = std::string(phase) + "/" + station;
        if (auto it = r.learned.find(key); it == r.learned.end() || ms >= it->second.time_ms)
          r.learned[key] = LearnedSeen{norm3("t_mm"), norm3("r_deg"), static_cast<int>(num(j_, *c, "samples").value_or(0)), ms};
      }
      if (wanted(r, done.moves) && !a.steps.empty())
        keep_trace(r, fmt::format("{} {}, cycle {} op {}{}", str(j_, o, "part"), phase, cycle, op, ms ? ", " + short_local(ms) : ""),
                   done.moves, std::move(a.steps));
    } else if (kind == "operation_start") {
      open_ = {};
    } else if (kind == "operation_end") {
      Operation x;
      x.end_ms = ms;
      x.cycle = cycle;
      x.operation = op;
      x.part = str(j_, o, "part");
      x.target = str(j_, o, "target");
      x.outcome = str(j_, o, "outcome");
      x.message = str(j_, o, "message");
      x.duration_s = num(j_, o, "duration_s").value_or(0.0);
      if (x.outcome.empty()) {
        ++r.problems.bad_lines;
        example(r, fmt::format("{}:{}: operation_end without outcome", path, number));
        return;
      }
      r.operations.push_back(std::move(x));
      open_ = {};
    }
    // Other kinds (gripping, pick, place, paused, job_end, and kinds added later within version 1)
    // carry nothing the review counts.
  }

  // Two alignments can be open at once only across phases: one slot each, no map.
  OpenAlignment& slot(std::string_view phase) { return phase == "place" ? open_[1] : open_[0]; }
  bool wanted(const Review& r, int moves) const {
    if (traces_kept_ == 0) return false;
    if (r.traces.size() < traces_kept_) return true;
    for (const auto& t : r.traces)
      if (t.moves <= moves) return true;
    return false;
  }

  void keep_trace(Review& r, std::string label, int moves, std::vector<std::array<double, 6>> steps) {
    review::keep_trace(r.traces, traces_kept_, Trace{std::move(label), moves, std::move(steps)});
  }

  const Filter& filter_;
  std::size_t traces_kept_;
  JsonReader j_;
  std::array<OpenAlignment, 2> open_;  // by phase: pick, place
};

void read_snapshots(const fs::path& dir, const Filter& filter, Review& r) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".jsonl" && e.path().filename().string().rfind("snap-", 0) == 0) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  JsonReader j;
  for (const auto& f : files) {
    // Fifty events make a few kilobytes: anything near the line cap is damage, not a snapshot.
    if (fs::file_size(f, ec) > kMaxLine || ec) {
      ++r.problems.long_lines;
      if (r.problems.examples.size() < kExamples) r.problems.examples.push_back(fmt::format("{}: over 1 MiB, skipped", f.string()));
      continue;
    }
    std::ifstream in(f);
    std::string line, last_end;
    while (std::getline(in, line))
      if (line.find("\"operation_end\"") != std::string::npos) last_end = line;
    Snapshot s;
    s.events_file = f.string();
    if (!last_end.empty() && j.parse(last_end)) {
      const auto& o = j.root();
      auto get = [&](std::string_view k) {
        const auto* v = j.find(o, k);
        return v && v->type == Type::string ? std::string(v->text) : std::string();
      };
      s.time = get("time");
      s.part = get("part");
      s.target = get("target");
      s.outcome = get("outcome");
      s.message = get("message");
    }
    if (!s.time.empty()) {
      const auto ms = parse_time_ms(s.time);
      if (ms && !in_filter(filter, *ms)) continue;
    }
    fs::path image = f;
    image.replace_extension(".jpg");
    if (fs::exists(image, ec)) s.image_file = image.string();
    else {
      ++r.problems.missing_snapshot_files;
      if (r.problems.examples.size() < kExamples) r.problems.examples.push_back(fmt::format("{}: its image is missing", f.string()));
    }
    r.snapshots.push_back(std::move(s));
  }
}

}  // namespace

std::optional<std::int64_t> parse_time_ms(const std::string& t) {
  if (auto fast = fast_utc_ms(t)) return fast;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char z = 0;
  std::tm tm{};
  if (std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &z) == 7 && z == 'Z' && t.size() == 20) {
    if (!valid_time(y, mo, d, h, mi, s)) return std::nullopt;
    return ((days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 24 + h) * 60 + mi) * 60000LL + s * 1000LL;
  }
  const int n = std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d", &y, &mo, &d, &h, &mi);
  if ((n == 3 && t.size() == 10) || (n == 5 && t.size() == 16)) {  // local time
    if (!valid_time(y, mo, d, n == 5 ? h : 0, n == 5 ? mi : 0, 0)) return std::nullopt;
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = n == 5 ? h : 0;
    tm.tm_min = n == 5 ? mi : 0;
    tm.tm_isdst = -1;
    const std::time_t tt = std::mktime(&tm);
    if (tt == -1) return std::nullopt;
    return static_cast<std::int64_t>(tt) * 1000;
  }
  return std::nullopt;
}

std::optional<std::pair<int, int>> parse_shift(const std::string& t) {
  int h1 = -1, m1 = -1, h2 = -1, m2 = -1;
  if (t.size() != 11 || std::sscanf(t.c_str(), "%2d:%2d-%2d:%2d", &h1, &m1, &h2, &m2) != 4) return std::nullopt;
  if (h1 < 0 || h1 > 24 || h2 < 0 || h2 > 24 || m1 < 0 || m1 > 59 || m2 < 0 || m2 > 59) return std::nullopt;
  const int a = h1 * 60 + m1, b = h2 * 60 + m2;
  if (a == b || a > 1440 || b > 1440) return std::nullopt;
  return std::pair{a % 1440, b % 1440 == 0 && b != 0 ? 1440 : b};
}

Review read_logs(const std::vector<std::string>& paths, const Filter& filter, std::size_t traces_kept) {
  std::vector<std::string> files;
  std::vector<fs::path> snapshot_dirs;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> logs;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("events-", 0) == 0 && e.path().extension() == ".jsonl") logs.push_back(e.path().string());
      }
      std::sort(logs.begin(), logs.end());
      files.insert(files.end(), logs.begin(), logs.end());
      snapshot_dirs.push_back(fs::path(p) / "snapshots");
    } else {
      files.push_back(p);
    }
  }
  // One file per thread at a time (a week is seven daily files), merged in file order: the
  // result is the same as reading them one after the other.
  std::vector<Review> parts(files.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    Reader reader(filter, traces_kept);
    for (std::size_t i; (i = next++) < files.size();) reader.file(files[i], parts[i]);
  };
  const std::size_t n = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), files.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  Review r;
  for (auto& x : parts) {
    r.files.insert(r.files.end(), x.files.begin(), x.files.end());
    r.lines += x.lines;
    r.jobs += x.jobs;
    if (x.first_ms && (!r.first_ms || x.first_ms < r.first_ms)) r.first_ms = x.first_ms;
    r.last_ms = std::max(r.last_ms, x.last_ms);
    std::move(x.operations.begin(), x.operations.end(), std::back_inserter(r.operations));
    r.alignments.insert(r.alignments.end(), x.alignments.begin(), x.alignments.end());
    for (const auto& [key, seen] : x.learned)  // the latest one per station, whichever file it is in
      if (auto it = r.learned.find(key); it == r.learned.end() || seen.time_ms >= it->second.time_ms) r.learned[key] = seen;
    for (auto& t : x.traces) keep_trace(r.traces, traces_kept, std::move(t));
    r.problems.bad_lines += x.problems.bad_lines;
    r.problems.unknown_schema += x.problems.unknown_schema;
    r.problems.unreadable_files += x.problems.unreadable_files;
    r.problems.long_lines += x.problems.long_lines;
    for (auto& e : x.problems.examples)
      if (r.problems.examples.size() < kExamples) r.problems.examples.push_back(std::move(e));
  }
  for (const auto& d : snapshot_dirs) read_snapshots(d, filter, r);
  return r;
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.n = static_cast<int>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {  // linear interpolation between closest ranks
    const double x = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(x);
    return i + 1 < v.size() ? v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
  };
  p.p50 = at(0.5);
  p.p95 = at(0.95);
  p.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  p.mean = sum / static_cast<double>(v.size());
  return p;
}

Summary summarize(const Review& r) {
  Summary s;
  s.operations = static_cast<int>(r.operations.size());
  std::vector<double> cycle;
  cycle.reserve(r.operations.size());
  for (const auto& o : r.operations) {
    if (o.outcome == "ok") ++s.succeeded;
    else ++s.failures_by_reason[o.outcome];
    cycle.push_back(o.duration_s);
  }
  s.failed = s.operations - s.succeeded;
  s.cycle_time_s = percentiles(std::move(cycle));
  std::vector<double> moves, coarse;
  std::array<std::vector<double>, 6> errs;
  std::vector<std::pair<double, double>> coarse_t;  // (hours since the first, mm)
  for (const auto& a : r.alignments) {
    moves.push_back(a.moves);
    for (int k = 0; k < 6; ++k)
      errs[k].push_back(std::abs(k == 4 ? a.final_errors[k] * 180.0 / std::numbers::pi : a.final_errors[k]));
    if (a.coarse_mm) {
      coarse.push_back(*a.coarse_mm);
      coarse_t.emplace_back((a.end_ms - r.first_ms) / 3.6e6, *a.coarse_mm);
    }
  }
  s.moves_per_alignment = percentiles(moves);
  for (int k = 0; k < 6; ++k) s.final_abs_errors[k] = percentiles(errs[k]);
  s.coarse_mm = percentiles(coarse);
  if (coarse_t.size() >= static_cast<std::size_t>(kTrendMinimum)) {
    const std::size_t q = coarse_t.size() / 4;
    double a = 0, b = 0;
    for (std::size_t i = 0; i < q; ++i) a += coarse_t[i].second, b += coarse_t[coarse_t.size() - 1 - i].second;
    s.coarse_first_quarter_mm = a / static_cast<double>(q);
    s.coarse_last_quarter_mm = b / static_cast<double>(q);
    double mt = 0, my = 0;
    for (const auto& [t, y] : coarse_t) mt += t, my += y;
    mt /= static_cast<double>(coarse_t.size());
    my /= static_cast<double>(coarse_t.size());
    double sxy = 0, sxx = 0;
    for (const auto& [t, y] : coarse_t) sxy += (t - mt) * (y - my), sxx += (t - mt) * (t - mt);
    // A rate per hour from a few minutes of log would be noise scaled up: only over half an hour.
    const double span_h = coarse_t.back().first - coarse_t.front().first;
    if (span_h >= 0.5 && sxx > 0) s.coarse_slope_mm_per_h = sxy / sxx;
    // Parts are scattered, so the coarse move varies; a drift is the last quarter's mean clearly
    // above the first's, by half again and by at least 2 mm.
    if (s.coarse_last_quarter_mm > 1.5 * s.coarse_first_quarter_mm && s.coarse_last_quarter_mm - s.coarse_first_quarter_mm > 2.0)
      s.drift_warning = fmt::format(
          "the coarse correction grew from {:.1f} mm (first quarter) to {:.1f} mm (last quarter): has the camera moved, or the "
          "calibration gone bad? Run `parapick check`",
          s.coarse_first_quarter_mm, s.coarse_last_quarter_mm);
  }
  return s;
}

namespace {
common::Json pjson(const Percentiles& p) {
  return common::Json::object().set("p50", p.p50).set("p95", p.p95).set("max", p.max).set("mean", p.mean).set("n", p.n);
}
std::string iso(std::int64_t ms) { return ms == 0 ? "" : format_ms(ms, "%Y-%m-%dT%H:%M:%SZ", false); }
}  // namespace

common::Json to_json(const Review& r, const Summary& s) {
  using common::Json;
  Json j = Json::object();
  j.set("schema", "parapick.review/1");
  Json files = Json::array();
  for (const auto& f : r.files) files.push(f);
  j.set("files", files).set("lines", static_cast<std::int64_t>(r.lines)).set("jobs", r.jobs);
  j.set("from", iso(r.first_ms)).set("to", iso(r.last_ms));
  j.set("operations", s.operations).set("succeeded", s.succeeded).set("failed", s.failed);
  j.set("success_rate", s.operations ? static_cast<double>(s.succeeded) / s.operations : 0.0);
  Json reasons = Json::object();
  for (const auto& [k, v] : s.failures_by_reason) reasons.set(k, v);
  j.set("failures_by_reason", reasons);
  j.set("cycle_time_s", pjson(s.cycle_time_s));
  j.set("alignments", static_cast<int>(r.alignments.size()));
  j.set("moves_per_alignment", pjson(s.moves_per_alignment));
  Json fe = Json::object();
  static constexpr const char* names[] = {"e1_px", "e2_px", "e3_px", "e4_px", "e5_deg", "e6_mm"};
  for (int k = 0; k < 6; ++k) fe.set(names[k], pjson(s.final_abs_errors[k]));
  j.set("final_abs_errors", fe);
  Json c = pjson(s.coarse_mm);
  c.set("first_quarter_mean", s.coarse_first_quarter_mm).set("last_quarter_mean", s.coarse_last_quarter_mm);
  c.set("slope_mm_per_h", s.coarse_slope_mm_per_h ? common::Json(*s.coarse_slope_mm_per_h) : common::Json());
  j.set("coarse_correction_mm", c);
  j.set("drift_warning", s.drift_warning.empty() ? Json() : Json(s.drift_warning));
  Json learned = Json::object();
  for (const auto& [k, v] : r.learned)
    learned.set(k, Json::object().set("mm", v.mm).set("deg", v.deg).set("samples", v.samples).set("time", iso(v.time_ms)));
  j.set("learned_corrections", learned);
  Json snaps = Json::array();
  for (const auto& x : r.snapshots)
    snaps.push(Json::object().set("time", x.time).set("part", x.part).set("outcome", x.outcome).set("events", x.events_file).set(
        "image", x.image_file.empty() ? Json() : Json(x.image_file)));
  j.set("snapshots", snaps);
  Json p = Json::object();
  p.set("bad_lines", r.problems.bad_lines).set("unknown_schema", r.problems.unknown_schema);
  p.set("missing_snapshot_files", r.problems.missing_snapshot_files).set("unreadable_files", r.problems.unreadable_files);
  p.set("long_lines", r.problems.long_lines);
  Json ex = Json::array();
  for (const auto& e : r.problems.examples) ex.push(e);
  p.set("examples", ex);
  j.set("problems", p);
  return j;
}

std::string to_text(const Review& r, const Summary& s) {
  std::string o;
  o += fmt::format("{} file(s), {} lines, {} job(s){}\n", r.files.size(), r.lines, r.jobs,
                   r.first_ms ? fmt::format(", {} to {}", short_local(r.first_ms), short_local(r.last_ms)) : "");
  o += fmt::format("operations  {}: {} succeeded, {} failed ({:.1f} % success)\n", s.operations, s.succeeded, s.failed,
                   s.operations ? 100.0 * s.succeeded / s.operations : 0.0);
  for (const auto& [k, v] : s.failures_by_reason) o += fmt::format("  {:<22} {}\n", k, v);
  o += fmt::format("cycle time  p50 {:.2f} s, p95 {:.2f} s, max {:.2f} s\n", s.cycle_time_s.p50, s.cycle_time_s.p95, s.cycle_time_s.max);
  o += fmt::format("moves per alignment  mean {:.2f}, p95 {:.0f}, max {:.0f} ({} alignments)\n", s.moves_per_alignment.mean,
                   s.moves_per_alignment.p95, s.moves_per_alignment.max, s.moves_per_alignment.n);
  const auto& e = s.final_abs_errors;
  o += fmt::format("final errors (mean / p95)  e1..e4 {:.3f}/{:.3f} {:.3f}/{:.3f} {:.3f}/{:.3f} {:.3f}/{:.3f} px, e5 {:.3f}/{:.3f} deg, "
                   "e6 {:.3f}/{:.3f} mm\n",
                   e[0].mean, e[0].p95, e[1].mean, e[1].p95, e[2].mean, e[2].p95, e[3].mean, e[3].p95, e[4].mean, e[4].p95, e[5].mean,
                   e[5].p95);
  if (s.coarse_mm.n >= kTrendMinimum)
    o += fmt::format("coarse correction  mean {:.1f} mm; first quarter {:.1f} mm, last quarter {:.1f} mm, trend {}\n", s.coarse_mm.mean,
                     s.coarse_first_quarter_mm, s.coarse_last_quarter_mm,
                     s.coarse_slope_mm_per_h ? fmt::format("{:+.2f} mm/h", *s.coarse_slope_mm_per_h) : "n/a (under half an hour)");
  else if (s.coarse_mm.n)
    o += fmt::format("coarse correction  mean {:.1f} mm (too few alignments for a trend)\n", s.coarse_mm.mean);
  if (!s.drift_warning.empty()) o += "WARNING: " + s.drift_warning + "\n";
  for (const auto& [k, v] : r.learned)
    o += fmt::format("learned correction  {}: {:.3f} mm, {:.3f} deg ({} samples)\n", k, v.mm, v.deg, v.samples);
  if (!r.snapshots.empty()) o += fmt::format("failure snapshots  {}\n", r.snapshots.size());
  const auto& p = r.problems;
  if (p.any()) {
    o += fmt::format("skipped  {} bad line(s), {} over 1 MiB, {} of an unknown schema, {} missing snapshot file(s), {} unreadable file(s)\n",
                     p.bad_lines, p.long_lines, p.unknown_schema, p.missing_snapshot_files, p.unreadable_files);
    for (const auto& x : p.examples) o += "  " + x + "\n";
  }
  return o;
}

}  // namespace parapick::review
