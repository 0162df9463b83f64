// Reading the event logs: a Reader turns one file's lines into records, read_logs runs one Reader
// per thread over the files and merges their parts in file order, then adds the snapshots.
#include "lib/review/reading.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "lib/cell/event_vocabulary.hpp"
#include "lib/common/json_read.hpp"
#include "lib/control/align_state.hpp"
#include "lib/review/calendar.hpp"

namespace parapick::review {

namespace {

namespace fs = std::filesystem;
using common::JsonReader;
using Type = JsonReader::Type;

constexpr std::string_view kSchema = "parapick.events/1";
constexpr std::size_t kExamples = 8;
// No line the sequencer writes comes near this; a longer one is damage, skipped and reported.
constexpr std::size_t kMaxLine = std::size_t{1} << 20;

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

// Keeps the `kept` alignments that took the most moves; among equals the latest.
void keep_trace(std::vector<Trace>& traces, std::size_t kept, Trace t) {
  if (t.steps.empty() || kept == 0) return;
  if (traces.size() == kept) {
    auto least = std::min_element(traces.begin(), traces.end(),
                                  [](const Trace& a, const Trace& b) { return a.moves < b.moves; });
    if (least->moves > t.moves) return;
    traces.erase(least);
  }
  traces.push_back(std::move(t));
}

// The name of the directory `file` is in, whatever way the path was written ("logs/x.jsonl",
// "./logs/./x.jsonl", "x.jsonl" in the current directory).
std::string directory_name(const fs::path& file) {
  std::error_code ec;
  const fs::path full = fs::absolute(file, ec).lexically_normal();
  return (ec ? file : full).parent_path().filename().string();
}

// The index of the cell named `name` in r.cells, added when it is not there yet.
std::uint32_t cell_index(Review& r, std::string_view name) {
  for (std::size_t k = 0; k < r.cells.size(); ++k)
    if (r.cells[k].name == name) return static_cast<std::uint32_t>(k);
  r.cells.push_back(CellSeen{std::string(name)});
  return static_cast<std::uint32_t>(r.cells.size() - 1);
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
    directory_cell_ = directory_name(path);
    last_cell_ = 0;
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
      for (std::size_t nl; (nl = std::string_view(buf.data(), have).find('\n', scanned)) !=
                           std::string_view::npos;) {
        if (skipping)
          skipping = false;
        else
          take(std::string_view(buf.data() + start, nl - start));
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
  static std::string_view str(const JsonReader& j, const JsonReader::Value& o,
                              std::string_view key) {
    const auto* v = j.find(o, key);
    return v && v->type == Type::string ? v->text : std::string_view();
  }
  static std::optional<double> num(const JsonReader& j, const JsonReader::Value& o,
                                   std::string_view key) {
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
      example(r, fmt::format("{}:{}: not a JSON object ({})", path, number,
                             j_.error().empty() ? "another value" : j_.error()));
      return;
    }
    const auto& o = j_.root();
    const std::string_view schema = str(j_, o, "schema");
    if (schema != kSchema) {
      ++r.problems.unknown_schema;
      example(r, fmt::format("{}:{}: schema '{}' is not {}", path, number, schema, kSchema));
      return;
    }
    const std::string_view kind_text = str(j_, o, "kind");
    if (kind_text.empty()) {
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
    if (ms == 0 && (filter_.since_ms || filter_.until_ms || filter_.shift_min))
      return;  // cannot place it in time
    if (ms != 0) {
      if (r.first_ms == 0 || ms < r.first_ms) r.first_ms = ms;
      r.last_ms = std::max(r.last_ms, ms);
    }
    const int cycle = static_cast<int>(num(j_, o, "cycle").value_or(0));
    const int op = static_cast<int>(num(j_, o, "operation").value_or(-1));
    const std::string_view phase = str(j_, o, "phase");
    const std::string_view named = str(j_, o, "cell");
    // Lines of one cell come in runs: the last one's index first, then a search of a few.
    const std::string_view name = named.empty() ? std::string_view(directory_cell_) : named;
    if (last_cell_ >= r.cells.size() || r.cells[last_cell_].name != name)
      last_cell_ = cell_index(r, name);
    const std::uint32_t cell = last_cell_;
    CellSeen& seen = r.cells[cell];
    if (ms != 0) {
      if (seen.first_ms == 0 || ms < seen.first_ms) seen.first_ms = ms;
      seen.last_ms = std::max(seen.last_ms, ms);
    }
    // A kind this version does not know (a later writer's, within version 1): nothing to count.
    const auto kind = cell::event_kind_from_string(kind_text);
    if (!kind) return;
    using K = cell::EventKind;
    if (kind == K::job_start) {
      ++r.jobs;
      ++seen.jobs;
      open_ = {};
    } else if (kind == K::look || kind == K::step) {
      auto& a = slot(phase);
      if (const auto e = errors(o)) a.steps.push_back(*e);
      if (!a.coarse_mm &&
          control::align_state_from_string(str(j_, o, "state")) == control::AlignState::coarse) {
        if (const auto* m = j_.find(o, "move")) {
          const auto* t = j_.find(*m, "t_mm");
          if (t && t->type == Type::array && t->count == 3) {
            double s2 = 0;
            for (std::uint32_t k = 0; k < 3; ++k)
              if (const auto* x = j_.at(*t, k); x && x->type == Type::number)
                s2 += JsonReader::number(*x) * JsonReader::number(*x);
            a.coarse_mm = std::sqrt(s2);
          }
        }
      }
    } else if (kind == K::aligned) {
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
      done.cell = cell;
      r.alignments.push_back(done);
      if (const auto* c = j_.find(o, "correction"); c && c->type == Type::object) {
        auto norm3 = [&](const char* key) {
          double s2 = 0;
          if (const auto* v = j_.find(*c, key); v && v->type == Type::array && v->count == 3)
            for (std::uint32_t k = 0; k < 3; ++k)
              if (const auto* x = j_.at(*v, k); x && x->type == Type::number)
                s2 += JsonReader::number(*x) * JsonReader::number(*x);
          return std::sqrt(s2);
        };
        const std::string station(str(j_, o, is_place(phase) ? "target" : "part"));
        const std::string key = std::string(phase) + "/" + station;
        LearnedSeen& learned = r.learned[key];
        if (learned.applied == 0 || ms >= learned.time_ms) {
          learned.mm = norm3("t_mm"), learned.deg = norm3("r_deg");
          learned.samples = static_cast<int>(num(j_, *c, "samples").value_or(0));
          learned.time_ms = ms;
        }
        ++learned.applied;
        learned.one_move += done.moves == 1;
      }
      if (wanted(r, done.moves) && !a.steps.empty())
        keep_trace(r,
                   fmt::format("{} {}, cycle {} op {}{}", str(j_, o, "part"), phase, cycle, op,
                               ms ? ", " + short_local(ms) : ""),
                   done.moves, std::move(a.steps));
    } else if (kind == K::placed) {
      Placement x;
      x.end_ms = ms;
      x.station = fmt::format("{}/{}", str(j_, o, "target"), str(j_, o, "part"));
      x.outcome = str(j_, o, "outcome");
      if (const auto* p = j_.find(o, "placed"); p && p->type == Type::object) {
        x.mm = num(j_, *p, "mm");
        x.deg = num(j_, *p, "deg");
      }
      if (const auto* t = j_.find(o, "placed_truth"); t && t->type == Type::object)
        x.truth_mm = num(j_, *t, "mm");
      if (const auto* c = j_.find(o, "placement_correction"); c && c->type == Type::object) {
        x.correction_mm = num(j_, *c, "mm");
        x.correction_samples = static_cast<int>(num(j_, *c, "samples").value_or(0));
      }
      x.cell = cell;
      r.placements.push_back(std::move(x));
    } else if (kind == K::operation_start) {
      open_ = {};
    } else if (kind == K::operation_end) {
      Operation x;
      x.end_ms = ms;
      x.cycle = cycle;
      x.operation = op;
      x.part = str(j_, o, "part");
      x.target = str(j_, o, "target");
      x.outcome = str(j_, o, "outcome");
      x.message = str(j_, o, "message");
      x.duration_s = num(j_, o, "duration_s").value_or(0.0);
      x.cell = cell;
      if (x.outcome.empty()) {
        ++r.problems.bad_lines;
        example(r, fmt::format("{}:{}: operation_end without outcome", path, number));
        return;
      }
      r.operations.push_back(std::move(x));
      open_ = {};
    }
    // The other kinds (gripping, pick, place, paused, resumed, job_end) carry nothing the review
    // counts.
  }

  // Two alignments can be open at once only across phases: one slot each, no map.
  // The phase as written (a key's text and a trace's label keep it); a missing or unknown one is
  // counted with the picks.
  static bool is_place(std::string_view phase) {
    return cell::operation_phase_from_string(phase) == cell::OperationPhase::place;
  }
  OpenAlignment& slot(std::string_view phase) { return is_place(phase) ? open_[1] : open_[0]; }
  bool wanted(const Review& r, int moves) const {
    if (traces_kept_ == 0) return false;
    if (r.traces.size() < traces_kept_) return true;
    for (const auto& t : r.traces)
      if (t.moves <= moves) return true;
    return false;
  }

  void keep_trace(Review& r, std::string label, int moves,
                  std::vector<std::array<double, 6>> steps) {
    review::keep_trace(r.traces, traces_kept_, Trace{std::move(label), moves, std::move(steps)});
  }

  const Filter& filter_;
  std::size_t traces_kept_;
  std::string directory_cell_;  // the file's directory's name: the cell of events without one
  std::uint32_t last_cell_ = 0;
  JsonReader j_;
  std::array<OpenAlignment, 2> open_;  // by phase: pick, place
};

void read_snapshots(const fs::path& dir, const Filter& filter, Review& r) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".jsonl" && e.path().filename().string().rfind("snap-", 0) == 0)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  JsonReader j;
  for (const auto& f : files) {
    // Fifty events make a few kilobytes: anything near the line cap is damage, not a snapshot.
    if (fs::file_size(f, ec) > kMaxLine || ec) {
      ++r.problems.long_lines;
      if (r.problems.examples.size() < kExamples)
        r.problems.examples.push_back(fmt::format("{}: over 1 MiB, skipped", f.string()));
      continue;
    }
    std::ifstream in(f);
    std::string line, last_end;
    while (std::getline(in, line))
      if (line.find("\"operation_end\"") != std::string::npos) last_end = line;
    Snapshot s;
    s.events_file = f.string();
    std::string cell;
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
      cell = get("cell");
    }
    if (!s.time.empty()) {
      const auto ms = parse_time_ms(s.time);
      if (ms && !in_filter(filter, *ms)) continue;
    }
    fs::path image = f;
    image.replace_extension(".jpg");
    if (fs::exists(image, ec))
      s.image_file = image.string();
    else {
      ++r.problems.missing_snapshot_files;
      if (r.problems.examples.size() < kExamples)
        r.problems.examples.push_back(fmt::format("{}: its image is missing", f.string()));
    }
    // A snapshot's events are its cell's; snapshots/ is in the log directory.
    s.cell = cell_index(r, cell.empty() ? directory_name(dir) : cell);
    r.snapshots.push_back(std::move(s));
  }
}

}  // namespace

std::vector<std::string> log_files(const std::string& dir) {
  std::vector<std::string> logs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("events-", 0) == 0 && e.path().extension() == ".jsonl")
      logs.push_back(e.path().string());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

Review read_logs(const std::vector<std::string>& paths, const Filter& filter,
                 std::size_t traces_kept) {
  std::vector<std::string> files;
  std::vector<fs::path> snapshot_dirs;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      const std::vector<std::string> logs = log_files(p);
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
  const std::size_t n =
      std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), files.size());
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
    std::vector<std::uint32_t> to(x.cells.size());  // the part's cell indices in r's
    for (std::size_t k = 0; k < x.cells.size(); ++k) {
      const CellSeen& seen = x.cells[k];
      to[k] = cell_index(r, seen.name);
      CellSeen& c = r.cells[to[k]];
      if (seen.first_ms && (!c.first_ms || seen.first_ms < c.first_ms)) c.first_ms = seen.first_ms;
      c.last_ms = std::max(c.last_ms, seen.last_ms);
      c.jobs += seen.jobs;
    }
    for (auto& o : x.operations) o.cell = to[o.cell];
    for (auto& a : x.alignments) a.cell = to[a.cell];
    for (auto& p : x.placements) p.cell = to[p.cell];
    std::move(x.operations.begin(), x.operations.end(), std::back_inserter(r.operations));
    r.alignments.insert(r.alignments.end(), x.alignments.begin(), x.alignments.end());
    std::move(x.placements.begin(), x.placements.end(), std::back_inserter(r.placements));
    for (const auto& [key, seen] :
         x.learned)  // the latest one per station, whichever file it is in
      if (auto it = r.learned.find(key);
          it == r.learned.end() || seen.time_ms >= it->second.time_ms)
        r.learned[key] = seen;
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

}  // namespace parapick::review
