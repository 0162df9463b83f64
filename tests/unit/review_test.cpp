// The shift review on hand-written logs whose figures are known, and on logs that are damaged in
// every way a disk, a crash or another version can damage them; the event log's file names,
// rotation and size cap; the JSON line reader underneath.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <thread>

#include <filesystem>
#include <fstream>
#include <set>

#include "lib/cell/event_log.hpp"
#include "lib/common/json_read.hpp"
#include "lib/review/html_parts.hpp"
#include "lib/review/review.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/vocabulary_checks.hpp"

namespace parapick::review {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("parapick-review-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name, const std::string& text) const {
    const auto p = path / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
};

std::string ev(const std::string& time, const std::string& rest) {
  return R"({"schema":"parapick.events/1","time":")" + time + R"(",)" + rest + "}\n";
}

// One operation: pick aligned in `moves` moves after a coarse move of `coarse_mm`, then the end.
std::string operation(const std::string& time, int op, const std::string& outcome, double duration,
                      int moves, double coarse_mm) {
  std::string s = ev(time, R"("t_s":0,"kind":"operation_start","cycle":0,"operation":)" +
                               std::to_string(op) + R"(,"part":"p")");
  if (moves > 0) {
    s += ev(
        time,
        R"("kind":"look","cycle":0,"operation":)" + std::to_string(op) +
            R"(,"part":"p","phase":"pick","state":"coarse","errors":{"e1":10,"e2":-8,"e3":2,"e4":1,"e5":0.1,"e6":30},"move":{"t_mm":[)" +
            std::to_string(coarse_mm) + R"(,0,0],"r_deg":[0,0,1]},"moves":0)");
    s += ev(
        time,
        R"("kind":"aligned","cycle":0,"operation":)" + std::to_string(op) +
            R"(,"part":"p","phase":"pick","state":"aligned","errors":{"e1":0.1,"e2":-0.2,"e3":0.01,"e4":0.02,"e5":0.001,"e6":0.05},"moves":)" +
            std::to_string(moves));
  }
  s += ev(time, R"("kind":"operation_end","cycle":0,"operation":)" + std::to_string(op) +
                    R"(,"part":"p","target":"t","duration_s":)" + std::to_string(duration) +
                    R"(,"outcome":")" + outcome + R"(")");
  return s;
}

TEST(JsonReader, ReadsNestedValuesAndRejectsWhatIsNotOneValue) {
  common::JsonReader j;
  ASSERT_TRUE(j.parse(R"({"a": [1, -2.5e1, true, null], "b": {"c": "x\"y\u00e9"}, "d": false})"));
  const auto* a = j.find(j.root(), "a");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->count, 4u);
  EXPECT_DOUBLE_EQ(common::JsonReader::number(*j.at(*a, 1)), -25.0);
  EXPECT_EQ(j.at(*a, 3)->type, common::JsonReader::Type::null);
  const auto* c = j.find(*j.find(j.root(), "b"), "c");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->text, "x\"y\xc3\xa9");
  EXPECT_FALSE(j.find(j.root(), "zz"));
  for (const char* bad :
       {"", "{", R"({"a":1)", R"({"a":1}})", R"({"a" 1})", "[1,]", "nan", "+1", R"({"a":"\q"})",
        "{\"a\":\"x", R"({"a":01x})", "tru", "1.", "-", "1e", ".5", "--1"})
    EXPECT_FALSE(j.parse(bad)) << bad;
  EXPECT_FALSE(j.parse(std::string(100, '[') + std::string(100, ']')));  // nesting is bounded
  EXPECT_THAT(j.error(), HasSubstr("nesting"));
}

TEST(Times, UtcLocalDatesAndShifts) {
  EXPECT_EQ(parse_time_ms("1970-01-01T00:00:01.500Z"), 1500);
  EXPECT_EQ(parse_time_ms("2026-12-12T00:00:00Z"), 1797033600000LL);  // date -d 2026-12-12Z +%s
  EXPECT_TRUE(parse_time_ms("2026-12-12"));
  EXPECT_TRUE(parse_time_ms("2026-12-12T06:00"));
  EXPECT_FALSE(parse_time_ms("yesterday"));
  EXPECT_FALSE(parse_time_ms("2026-13-01"));
  // Dates that do not exist, in each of the three layouts.
  for (const char* no : {"2026-13-01T00:00:00.000Z", "2026-12-45T00:00:00.000Z",
                         "2026-02-29T00:00:00.000Z", "2026-04-31T00:00:00Z", "2026-13-01T00:00:00Z",
                         "2026-00-10T00:00:00Z", "2026-12-12T24:00:00Z", "2026-12-12T23:60:00Z",
                         "2026-02-30", "2026-12-45T06:00", "2026-12-12T25:00"})
    EXPECT_FALSE(parse_time_ms(no)) << no;
  EXPECT_TRUE(parse_time_ms("2024-02-29T00:00:00.000Z"));  // a leap year
  EXPECT_TRUE(parse_time_ms("2026-12-31T23:59:60Z"));      // a leap second
  EXPECT_EQ(parse_shift("06:00-14:00"), std::make_pair(360, 840));
  EXPECT_EQ(parse_shift("22:00-06:00"), std::make_pair(1320, 360));
  EXPECT_FALSE(parse_shift("6-14"));
  EXPECT_FALSE(parse_shift("06:00-06:00"));
}

TEST(Review, CountsTimesAndErrorsOfAKnownLog) {
  TempDir d;
  std::string log = ev("2026-12-12T06:00:00.000Z", R"("t_s":0,"kind":"job_start")");
  log += operation("2026-12-12T06:01:00.000Z", 0, "ok", 10.0, 2, 40);
  log += operation("2026-12-12T06:02:00.000Z", 1, "ok", 20.0, 4, 40);
  log += operation("2026-12-12T06:03:00.000Z", 2, "marker_not_found", 30.0, 0, 0);
  log += operation("2026-12-12T06:04:00.000Z", 3, "robot_fault", 40.0, 3, 40);
  d.file("events-2026-12-12.jsonl", log);
  const Review r = read_logs({d.path.string()}, {});
  const Summary s = summarize(r);
  EXPECT_EQ(r.jobs, 1);
  EXPECT_EQ(s.operations, 4);
  EXPECT_EQ(s.succeeded, 2);
  EXPECT_EQ(s.failed, 2);
  EXPECT_EQ(s.failures_by_reason.at("marker_not_found"), 1);
  EXPECT_EQ(s.failures_by_reason.at("robot_fault"), 1);
  EXPECT_DOUBLE_EQ(s.cycle_time_s.p50, 25.0);
  EXPECT_DOUBLE_EQ(s.cycle_time_s.max, 40.0);
  EXPECT_NEAR(s.cycle_time_s.p95, 38.5, 1e-9);
  EXPECT_EQ(s.moves_per_alignment.n, 3);
  EXPECT_DOUBLE_EQ(s.moves_per_alignment.mean, 3.0);
  EXPECT_NEAR(s.final_abs_errors[1].mean, 0.2, 1e-12);
  EXPECT_NEAR(s.final_abs_errors[4].mean, 0.001 * 180 / M_PI, 1e-9);  // e5 reported in degrees
  EXPECT_DOUBLE_EQ(s.coarse_mm.mean, 40.0);
  EXPECT_EQ(r.problems.bad_lines + r.problems.unknown_schema, 0);
  ASSERT_FALSE(r.traces.empty());
  EXPECT_EQ(r.traces.front().steps.size(), 2u);  // the look and the aligned errors
  const auto j = to_json(r, s).dump();
  EXPECT_THAT(j, HasSubstr(R"("operations":4)"));
  EXPECT_THAT(j, HasSubstr(R"("failures_by_reason":{"marker_not_found":1,"robot_fault":1})"));
  EXPECT_THAT(to_text(r, s), HasSubstr("4: 2 succeeded, 2 failed"));
}

TEST(Review, ShowsEachStationsLatestLearnedCorrection) {
  TempDir d;
  auto aligned = [](const std::string& time, const std::string& phase, const std::string& station,
                    double x, int samples, int moves = 1) {
    return ev(time, R"("kind":"aligned","cycle":0,"operation":0,"part":"p","target":")" + station +
                        R"(","phase":")" + phase + R"(","state":"aligned","moves":)" +
                        std::to_string(moves) + R"(,"correction":{"t_mm":[)" + std::to_string(x) +
                        R"(,0.4,0],"r_deg":[0,0,0.1],"samples":)" + std::to_string(samples) + "}");
  };
  std::string log = ev("2026-12-12T06:00:00.000Z", R"("t_s":0,"kind":"job_start")");
  log += aligned("2026-12-12T06:01:00.000Z", "place", "t1", 0.1, 2);
  log += aligned("2026-12-12T06:02:00.000Z", "place", "t1", 0.3, 3);     // the latest counts
  log += aligned("2026-12-12T06:00:30.000Z", "place", "t1", 0.9, 1, 2);  // older, two moves
  d.file("events-2026-12-12.jsonl", log);
  const Review r = read_logs({d.path.string()}, {});
  ASSERT_EQ(r.learned.count("place/t1"), 1u);
  EXPECT_NEAR(r.learned.at("place/t1").mm, 0.5, 1e-9);
  EXPECT_NEAR(r.learned.at("place/t1").deg, 0.1, 1e-9);
  EXPECT_EQ(r.learned.at("place/t1").samples, 3);
  const Summary s = summarize(r);
  EXPECT_EQ(r.learned.at("place/t1").applied, 3);
  EXPECT_EQ(r.learned.at("place/t1").one_move, 2);
  EXPECT_THAT(to_text(r, s), HasSubstr("learned correction  place/t1: 0.500 mm, 0.100 deg (3 "
                                       "samples); one move in 2 of 3"));
  EXPECT_THAT(to_json(r, s).dump(), HasSubstr(R"("learned_corrections":{"place/t1":{"mm":0.5)"));
  EXPECT_THAT(to_json(r, s).dump(), HasSubstr(R"("samples":3,"applied":3,"one_move":2)"));
}

// The looks after release (issue 18): per target and part, what was seen, how often it was off or
// lost, the truth beside it in simulation, and the latest learned offset.
TEST(Review, ShowsWhereThePartsWereSeenPlaced) {
  TempDir d;
  auto placed = [](const std::string& time, const std::string& outcome, double mm,
                   const std::string& extra) {
    return ev(
        time,
        R"("kind":"placed","cycle":0,"operation":0,"part":"p","target":"t","phase":"place","outcome":")" +
            outcome + R"(","placed":{"t_mm":[)" + std::to_string(mm) + R"(,0,0.01],"mm":)" +
            std::to_string(mm) + R"(,"deg":-0.02})" + extra);
  };
  std::string log = ev("2026-12-12T06:00:00.000Z", R"("t_s":0,"kind":"job_start")");
  log += placed("2026-12-12T06:01:00.000Z", "ok", 0.10,
                R"(,"placed_truth":{"t_mm":[0.12,0],"mm":0.12,"deg":0})");
  log += placed("2026-12-12T06:02:00.000Z", "placed_off", 0.50,
                R"(,"placement_correction":{"t_mm":[-0.1,0],"mm":0.1,"deg":0,"samples":1})");
  log += placed("2026-12-12T06:03:00.000Z", "ok", 0.02,
                R"(,"placement_correction":{"t_mm":[-0.2,0],"mm":0.2,"deg":0,"samples":2})");
  log += ev(
      "2026-12-12T06:04:00.000Z",
      R"("kind":"placed","cycle":0,"operation":0,"part":"p","target":"t","outcome":"part_lost")");
  d.file("events-2026-12-12.jsonl", log);
  const Review r = read_logs({d.path.string()}, {});
  ASSERT_EQ(r.placements.size(), 4u);
  const Summary s = summarize(r);
  ASSERT_EQ(s.placed.count("t/p"), 1u);
  const PlacedAt& at = s.placed.at("t/p");
  EXPECT_EQ(at.mm.n, 3);
  EXPECT_NEAR(at.mm.max, 0.5, 1e-9);
  EXPECT_NEAR(at.deg.max, 0.02, 1e-9);
  EXPECT_EQ(at.off, 1);
  EXPECT_EQ(at.lost, 1);
  ASSERT_TRUE(at.truth_mean_mm && at.correction_mm);
  EXPECT_NEAR(*at.truth_mean_mm, 0.12, 1e-9);
  EXPECT_NEAR(*at.correction_mm, 0.2, 1e-9);  // the latest
  EXPECT_EQ(at.correction_samples, 2);
  const std::string text = to_text(r, s);
  EXPECT_THAT(text, HasSubstr("placed  t/p: seen p50 0.100 mm"));
  EXPECT_THAT(text, HasSubstr("max 0.500 mm"));
  EXPECT_THAT(
      text,
      HasSubstr("1 placed_off, 1 part_lost; true mean 0.120 mm; learned 0.200 mm (2 samples)"));
  EXPECT_THAT(to_json(r, s).dump(), HasSubstr(R"("placements":{"t/p":{"seen_mm":{)"));
}

TEST(Review, SinceUntilAndShiftSelectByTime) {
  TempDir d;
  std::string log;
  for (int h = 0; h < 24; ++h)
    log += operation(fmt::format("2026-12-12T{:02d}:30:00.000Z", h), h, "ok", 1.0 + h, 1, 10);
  d.file("events-2026-12-12.jsonl", log);
  Filter f;
  f.since_ms = parse_time_ms("2026-12-12T06:00:00Z");
  f.until_ms = parse_time_ms("2026-12-12T14:00:00Z");
  EXPECT_EQ(summarize(read_logs({d.path.string()}, f)).operations, 8);
  Filter shift;
  shift.shift_min = parse_shift("22:00-06:00");  // local time: 8 of the 24 hours whatever the zone
  EXPECT_EQ(summarize(read_logs({d.path.string()}, shift)).operations, 8);
}

TEST(Review, AGrowingCoarseCorrectionRaisesTheDriftWarningAndASteadyOneDoesNot) {
  TempDir d;
  std::string steady, drifting;
  for (int i = 0; i < 40; ++i) {
    const std::string t = fmt::format("2026-12-12T{:02d}:{:02d}:00.000Z", 6 + i / 6, (i % 6) * 10);
    steady += operation(t, i, "ok", 5, 2, 30 + (i % 3));
    drifting += operation(t, i, "ok", 5, 2, 30 + 0.8 * i);
  }
  d.file("a/events-2026-12-12.jsonl", steady);
  d.file("b/events-2026-12-12.jsonl", drifting);
  const Summary a = summarize(read_logs({(d.path / "a").string()}, {}));
  EXPECT_EQ(a.drift_warning, "");
  const Summary b = summarize(read_logs({(d.path / "b").string()}, {}));
  EXPECT_THAT(b.drift_warning, HasSubstr("coarse correction grew"));
  ASSERT_TRUE(b.coarse_slope_mm_per_h);  // 40 operations over 6.5 hours
  EXPECT_GT(*b.coarse_slope_mm_per_h, 4.0);
}

// The lines of `log` as a cell that names itself writes them.
std::string as_cell(const std::string& cell, std::string log) {
  const std::string from = R"({"schema":"parapick.events/1",)";
  const std::string to = from + R"("cell":")" + cell + R"(",)";
  for (std::size_t at = 0; (at = log.find(from, at)) != std::string::npos; at += to.size())
    log.replace(at, from.size(), to);
  return log;
}

const CellReview& cell_named(const std::vector<CellReview>& cells, const std::string& name) {
  for (const auto& c : cells)
    if (c.cell == name) return c;
  ADD_FAILURE() << "no cell " << name;
  static const CellReview none;
  return none;
}

TEST(ByCell, CellsAreNamedByTheirEventsOrElseByTheirLogDirectory) {
  TempDir d;
  // One directory where two named cells wrote (their logs gathered there), their lines
  // interleaved; and one old directory whose events name no cell.
  std::string mixed =
      as_cell("cell-x", ev("2026-12-12T06:00:00.000Z", R"("t_s":0,"kind":"job_start")"));
  mixed += as_cell("cell-y", ev("2026-12-12T06:00:30.000Z", R"("t_s":0,"kind":"job_start")"));
  const double x_cycles[] = {5, 1, 4, 2, 3};
  const char* x_outcomes[] = {"ok", "marker_not_found", "ok", "robot_fault", "marker_not_found"};
  for (int i = 0; i < 5; ++i) {
    mixed += as_cell("cell-x", operation(fmt::format("2026-12-12T06:0{}:00.000Z", i + 1), i,
                                         x_outcomes[i], x_cycles[i], 2 + i % 2, 40));
    if (i < 2)
      mixed += as_cell("cell-y", operation(fmt::format("2026-12-12T06:0{}:30.000Z", i + 1), i, "ok",
                                           10.0 * (i + 1), 5, 60));
  }
  d.file("gathered/events-2026-12-12.jsonl", mixed);
  std::string old = ev("2026-12-11T06:00:00.000Z", R"("t_s":0,"kind":"job_start")");
  old += operation("2026-12-11T06:01:00.000Z", 0, "not_converged", 7.0, 9, 30);
  d.file("old-cell/events-2026-12-11.jsonl", old);

  Review r = read_logs({(d.path / "gathered").string(), (d.path / "old-cell").string()}, {});
  const auto cells = split_by_cell(r);
  EXPECT_TRUE(r.operations.empty() && r.alignments.empty());  // moved into the cells
  EXPECT_EQ(r.files.size(), 2u);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[0].cell, "cell-x");  // in name order
  EXPECT_EQ(cells[1].cell, "cell-y");
  EXPECT_EQ(cells[2].cell, "old-cell");

  const Summary& x = cell_named(cells, "cell-x").summary;
  EXPECT_EQ(x.operations, 5);
  EXPECT_EQ(x.succeeded, 2);
  EXPECT_EQ(x.failures_by_reason,
            (std::map<std::string, int>{{"marker_not_found", 2}, {"robot_fault", 1}}));
  EXPECT_DOUBLE_EQ(x.cycle_time_s.p50, 3.0);          // 1 2 3 4 5
  EXPECT_NEAR(x.cycle_time_s.p95, 4.8, 1e-12);        // 4 + 0.8 * (5 - 4)
  EXPECT_DOUBLE_EQ(x.moves_per_alignment.mean, 2.4);  // 2 3 2 3 2
  EXPECT_EQ(cell_named(cells, "cell-x").review.jobs, 1);

  const Summary& y = cell_named(cells, "cell-y").summary;
  EXPECT_EQ(y.operations, 2);
  EXPECT_EQ(y.succeeded, 2);
  EXPECT_TRUE(y.failures_by_reason.empty());
  EXPECT_DOUBLE_EQ(y.cycle_time_s.p50, 15.0);
  EXPECT_NEAR(y.cycle_time_s.p95, 19.5, 1e-12);
  EXPECT_DOUBLE_EQ(y.moves_per_alignment.mean, 5.0);
  EXPECT_DOUBLE_EQ(y.coarse_mm.mean, 60.0);

  const CellReview& o = cell_named(cells, "old-cell");
  EXPECT_EQ(o.summary.operations, 1);
  EXPECT_EQ(o.summary.failures_by_reason.at("not_converged"), 1);
  EXPECT_EQ(o.review.first_ms, *parse_time_ms("2026-12-11T06:00:00.000Z"));

  // The outputs: a row per cell.
  const auto j = to_json(cells).dump();
  EXPECT_THAT(j,
              HasSubstr(R"({"cells":[{"cell":"cell-x","operations":5,"succeeded":2,"failed":3,)"));
  EXPECT_THAT(j, HasSubstr(R"("failures_by_reason":{"marker_not_found":2,"robot_fault":1})"));
  EXPECT_THAT(j, HasSubstr(R"({"cell":"old-cell","operations":1,)"));
  const std::string text = to_text(r, cells);
  EXPECT_THAT(text, HasSubstr("3 cell(s)"));
  EXPECT_THAT(text, HasSubstr("marker_not_found 2, robot_fault 1"));
  EXPECT_THAT(text, ::testing::ContainsRegex("cell-y +2 +2 +100.0 % +15.00 s +19.50 s +5.00"));
}

TEST(ByCell, ACellsRowIsWhatTheReviewOfItsOwnLogSays) {
  TempDir d;
  std::string steady, drifting;
  for (int i = 0; i < 40; ++i) {
    const std::string t = fmt::format("2026-12-12T{:02d}:{:02d}:00.000Z", 6 + i / 6, (i % 6) * 10);
    steady += operation(t, i, i % 7 ? "ok" : "ambiguous", 5 + i % 4, 2 + i % 3, 30 + (i % 3));
    drifting += operation(t, i, "ok", 5, 2, 30 + 0.8 * i);
  }
  d.file("a/events-2026-12-12.jsonl", as_cell("a-cell", steady));
  d.file("b/events-2026-12-12.jsonl", drifting);  // an old log: named after its directory
  const std::string a = (d.path / "a").string(), b = (d.path / "b").string();
  Review both = read_logs({a, b}, {});
  const auto cells = split_by_cell(both);
  ASSERT_EQ(cells.size(), 2u);
  auto same = [](const Percentiles& p, const Percentiles& q) {
    return p.n == q.n && p.p50 == q.p50 && p.p95 == q.p95 && p.max == q.max && p.mean == q.mean;
  };
  for (const auto& [dir, name] : {std::pair{a, "a-cell"}, std::pair{b, "b"}}) {
    const Review own = read_logs({dir}, {});
    const Summary alone = summarize(own);
    const CellReview& c = cell_named(cells, name);
    const Summary& s = c.summary;
    EXPECT_EQ(s.operations, alone.operations) << name;
    EXPECT_EQ(s.succeeded, alone.succeeded) << name;
    EXPECT_EQ(s.failures_by_reason, alone.failures_by_reason) << name;
    EXPECT_TRUE(same(s.cycle_time_s, alone.cycle_time_s)) << name;
    EXPECT_TRUE(same(s.moves_per_alignment, alone.moves_per_alignment)) << name;
    EXPECT_TRUE(same(s.coarse_mm, alone.coarse_mm)) << name;
    for (int k = 0; k < 6; ++k) EXPECT_TRUE(same(s.final_abs_errors[k], alone.final_abs_errors[k]));
    EXPECT_EQ(s.coarse_first_quarter_mm, alone.coarse_first_quarter_mm) << name;
    EXPECT_EQ(s.coarse_last_quarter_mm, alone.coarse_last_quarter_mm) << name;
    EXPECT_EQ(s.coarse_slope_mm_per_h, alone.coarse_slope_mm_per_h) << name;
    EXPECT_EQ(s.drift_warning, alone.drift_warning) << name;
    EXPECT_EQ(c.review.first_ms, own.first_ms) << name;
    EXPECT_EQ(c.review.last_ms, own.last_ms) << name;
    EXPECT_EQ(c.review.jobs, own.jobs) << name;
  }
  EXPECT_THAT(cell_named(cells, "b").summary.drift_warning, HasSubstr("coarse correction grew"));
  EXPECT_EQ(cell_named(cells, "a-cell").summary.drift_warning, "");
  EXPECT_THAT(to_text(both, cells), HasSubstr("WARNING b: the coarse correction grew"));
}

TEST(ByCell, TwentyCellsWithLongNamesStayApartAndTheirLegendsFitTheirPlots) {
  TempDir d;
  std::vector<std::string> dirs;
  for (int c = 0; c < 20; ++c) {
    std::string log;
    for (int i = 0; i < 3; ++i)
      log += operation(fmt::format("2026-12-12T06:{:02d}:00.000Z", i), i, "ok", 5 + c, 2, 30 + c);
    const std::string name = fmt::format("assembly-line-{:02d}-station-west", c);  // 31 chars
    d.file(fmt::format("c{}/events-2026-12-12.jsonl", c), as_cell(name, log));
    dirs.push_back((d.path / fmt::format("c{}", c)).string());
  }
  Review r = read_logs(dirs, {});
  const auto cells = split_by_cell(r);
  ASSERT_EQ(cells.size(), 20u);
  const std::string html = to_html(r, cells);
  // Every plot's SVG is tall enough for its legend: the last entry's baseline inside it.
  std::size_t plots = 0;
  for (std::size_t at = 0; (at = html.find("<svg class=\"plot\"", at)) != std::string::npos; ++at) {
    const std::size_t end = html.find("</svg>", at);
    const std::string svg = html.substr(at, end - at);
    const int height = std::stoi(svg.substr(svg.find("height=\"") + 8));
    int last = 0;
    for (std::size_t k = 0; (k = svg.find("class=\"lg\"", k)) != std::string::npos; ++k)
      last = std::stoi(svg.substr(svg.rfind("y=\"", k) + 3));
    EXPECT_LE(last + 4, height) << svg.substr(0, 200);
    ++plots;
  }
  EXPECT_EQ(plots, 4u);
  // Names are cut to 20 characters in the legends, whole in their tooltips.
  EXPECT_THAT(html,
              HasSubstr("assembly-line-00-st\u2026<title>assembly-line-00-station-west</title>"));
  EXPECT_THAT(html, Not(HasSubstr(">assembly-line-19-station-west</text>")));
  // A cut never splits a character: "ü" is two bytes, its first the last one that would fit.
  EXPECT_EQ(utf8_prefix("zelle-nord-s\xc3\xbc"
                        "d-7",
                        13),
            "zelle-nord-s");
  EXPECT_EQ(utf8_prefix("zelle-nord-s\xc3\xbc"
                        "d-7",
                        14),
            "zelle-nord-s\xc3\xbc");
  EXPECT_EQ(utf8_prefix("abc", 20), "abc");
  // Lines: 20 different (colour, pattern) pairs; points: 20 different (shape, colour) markers
  // (all four patterns and shapes).
  std::set<std::string> lines, points;
  for (std::size_t at = 0; (at = html.find("<polyline ", at)) != std::string::npos; ++at) {
    const std::string p = html.substr(at, html.find("<title>", at) - at);
    lines.insert(p.substr(p.find("stroke=")));
  }
  EXPECT_EQ(lines.size(), 20u);
  const std::size_t errors = html.find("Final image error");
  ASSERT_NE(errors, std::string::npos);
  const std::string scatter = html.substr(errors, html.find("</svg>", errors) - errors);
  for (std::size_t at = 0; (at = scatter.find('<', at)) != std::string::npos; ++at)
    if (scatter.compare(at, 7, "<circle") == 0 || scatter.compare(at, 5, "<rect") == 0) {
      std::string m = scatter.substr(at, scatter.find("/>", at) - at);
      m.erase(m.find(' '), m.find(" fill") - m.find(' '));  // the position out: the look stays
      if (m.find("opacity") != std::string::npos) points.insert(m);  // the data, not the legend
    }
  EXPECT_EQ(points.size(), 20u);
}

TEST(ByCell, AFileGivenByItselfIsNamedAfterItsDirectoryHoweverThePathIsWritten) {
  TempDir d;
  d.file("hall-3/events-2026-12-12.jsonl",
         operation("2026-12-12T06:01:00.000Z", 0, "ok", 1.0, 2, 40));
  Review r = read_logs({(d.path / "hall-3" / "." / "events-2026-12-12.jsonl").string()}, {});
  const auto cells = split_by_cell(r);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].cell, "hall-3");
}

TEST(Review, GarbledLinesUnknownSchemasAndMissingSnapshotsAreCountedAndTheRestReviewed) {
  TempDir d;
  std::string log = operation("2026-12-12T06:01:00.000Z", 0, "ok", 10.0, 2, 40);
  log += "{\"schema\":\"parapick.events/1\",\"kind\":\"operation_end\",\"outc\n";  // truncated by a
                                                                                   // power cut
  log += std::string("\x00\x01\xff garbage\n", 12);
  log += R"({"schema":"parapick.events/9","kind":"operation_end","outcome":"ok"})"
         "\n";
  log += R"({"schema":"parapick.events/1"})"
         "\n";  // no kind
  log += "[1,2,3]\n";
  log += operation("2026-12-12T06:02:00.000Z", 1, "not_converged", 12.0, 5, 40);
  d.file("events-2026-12-12.jsonl", log);
  d.file(
      "snapshots/snap-20261212T060200.000Z-c0-o1-not_converged.jsonl",
      ev("2026-12-12T06:02:00.000Z",
         R"("kind":"operation_end","part":"p","target":"t","outcome":"not_converged","message":"m")"));
  const Review r = read_logs({d.path.string(), (d.path / "nonexistent.jsonl").string()}, {});
  const Summary s = summarize(r);
  EXPECT_EQ(s.operations, 2);
  EXPECT_EQ(s.failures_by_reason.at("not_converged"), 1);
  EXPECT_EQ(r.problems.bad_lines, 4);
  EXPECT_EQ(r.problems.unknown_schema, 1);
  EXPECT_EQ(r.problems.missing_snapshot_files, 1);
  EXPECT_EQ(r.problems.unreadable_files, 1);
  ASSERT_EQ(r.snapshots.size(), 1u);
  EXPECT_EQ(r.snapshots[0].outcome, "not_converged");
  EXPECT_THAT(r.problems.examples.front(), HasSubstr("events-2026-12-12.jsonl:"));
  const std::string html = to_html(r, s);
  EXPECT_THAT(html, HasSubstr("image missing"));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<script")));
  EXPECT_THAT(
      to_text(r, s),
      HasSubstr("4 bad line(s), 0 over 1 MiB, 1 of an unknown schema, 1 missing snapshot file(s)"));
}

TEST(Review, AKindItDoesNotKnowIsSkippedWithoutCountingAsDamage) {
  TempDir d;
  std::string log = operation("2026-12-12T06:01:00.000Z", 0, "ok", 10.0, 2, 40);
  // A later writer's kind within version 1, and a step and a phase this version does not know.
  log += ev("2026-12-12T06:01:30.000Z",
            R"("kind":"vacuum_check","cycle":0,"operation":1,"phase":"pick")");
  log += ev("2026-12-12T06:01:31.000Z",
            R"("kind":"look","cycle":0,"operation":1,"phase":"hover","state":"fine_spiral")");
  log += operation("2026-12-12T06:02:00.000Z", 1, "not_converged", 12.0, 5, 40);
  d.file("events-2026-12-12.jsonl", log);
  const Review r = read_logs({d.path.string()}, {});
  const Summary s = summarize(r);
  EXPECT_EQ(s.operations, 2);
  EXPECT_EQ(s.failures_by_reason.at("not_converged"), 1);
  EXPECT_EQ(r.problems.bad_lines + r.problems.unknown_schema, 0);
  EXPECT_EQ(s.moves_per_alignment.n, 2);
  EXPECT_DOUBLE_EQ(s.coarse_mm.mean, 40.0);
}

TEST(Review, ALineOverOneMebibyteIsSkippedAndReportedWithoutEndingTheFile) {
  TempDir d;
  std::string log = operation("2026-12-12T06:01:00.000Z", 0, "ok", 10.0, 2, 40);
  const int first_lines = 4;
  log += std::string(3u << 20, 'x') + "\n";  // longer than a read: streams past
  log += "{\"a\":\"" + std::string((1u << 20) + 10, 'y') + "\"}\n";  // just over, whole in one read
  log += std::string(1000, 'z') + "\n";  // short garbage: a bad line as before
  log += operation("2026-12-12T06:02:00.000Z", 1, "ok", 12.0, 3, 40);
  log += std::string(2u << 20, 'w');  // unfinished at the end of the file
  d.file("events-2026-12-12.jsonl", log);
  const Review r = read_logs({d.path.string()}, {});
  EXPECT_EQ(r.problems.long_lines, 3);
  EXPECT_EQ(r.problems.bad_lines, 1);
  EXPECT_EQ(summarize(r).operations, 2);
  EXPECT_EQ(r.lines, first_lines + 3 + 4 + 1);
  ASSERT_FALSE(r.problems.examples.empty());
  EXPECT_THAT(r.problems.examples[0],
              HasSubstr(fmt::format("events-2026-12-12.jsonl:{}: longer than 1 MiB, skipped",
                                    first_lines + 1)));
  EXPECT_THAT(r.problems.examples[1],
              HasSubstr(fmt::format(":{}: longer than 1 MiB", first_lines + 2)));
}

TEST(EventLog, NamesPerDayAndPerShiftWithTheNightShiftBelongingToItsFirstDay) {
  config::LogPolicy p;
  std::tm tm{};
  tm.tm_year = 126, tm.tm_mon = 11, tm.tm_mday = 12, tm.tm_hour = 3, tm.tm_min = 5,
  tm.tm_isdst = -1;
  EXPECT_EQ(cell::event_log_name(p, tm), "events-2026-12-12.jsonl");
  p.per_shift = true;  // 06:00, 14:00, 22:00
  EXPECT_EQ(cell::event_log_name(p, tm), "events-2026-12-11-2200.jsonl");
  tm.tm_hour = 14;
  EXPECT_EQ(cell::event_log_name(p, tm), "events-2026-12-12-1400.jsonl");
  tm.tm_mday = 1, tm.tm_mon = 0, tm.tm_hour = 1;  // across a year boundary
  EXPECT_EQ(cell::event_log_name(p, tm), "events-2025-12-31-2200.jsonl");
}

TEST(EventLog, TheOldestFilesGoFirstAndTheCurrentOneNever) {
  TempDir d;
  for (const char* n :
       {"events-2026-12-01.jsonl", "events-2026-12-02.jsonl", "events-2026-12-03.jsonl"})
    d.file(n, std::string(1000, 'x'));
  d.file("other.txt", std::string(5000, 'x'));
  EXPECT_EQ(cell::enforce_cap(d.path.string(), "events-", 2000, 0, "events-2026-12-01.jsonl"), 1);
  EXPECT_TRUE(fs::exists(d.path / "events-2026-12-01.jsonl"));  // kept: it is being written
  EXPECT_FALSE(fs::exists(d.path / "events-2026-12-02.jsonl"));
  EXPECT_TRUE(fs::exists(d.path / "other.txt"));
  config::LogPolicy p;
  p.dir = (d.path / "logs").string();
  cell::RotatingEventLog log(p);
  cell::Event e;
  e.kind = cell::EventKind::job_start;
  e.time = std::chrono::system_clock::now();
  log.emit(e);
  std::ifstream in(log.path());
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_THAT(line, HasSubstr(R"("time":")"));
  EXPECT_THAT(line, HasSubstr(R"("kind":"job_start")"));
}

using testing::FileSizeLimit;

cell::Event event(cell::EventKind kind) {
  cell::Event e;
  e.kind = kind;
  e.time = std::chrono::system_clock::now();
  e.message = std::string(100, 'm');
  return e;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(EventLog, WritingResumesWhenTheDiskHasRoomAgainAndStartsOnAFreshLine) {
  TempDir d;
  config::LogPolicy p;
  p.dir = (d.path / "logs").string();
  cell::RotatingEventLog log(p);
  log.emit(event(cell::EventKind::job_start));
  const auto before = fs::file_size(log.path());
  {
    FileSizeLimit full(before + 40);  // the next line is cut after 40 bytes, then nothing fits
    for (int k = 0; k < 5; ++k) log.emit(event(cell::EventKind::look));
  }
  EXPECT_EQ(log.lost(), 5u);
  std::this_thread::sleep_for(
      std::chrono::milliseconds(1100));  // a failed log is opened again after a second
  log.emit(event(cell::EventKind::operation_end));
  EXPECT_EQ(log.lost(), 5u);
  const auto lines = lines_of(log.path());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_THAT(lines[0], HasSubstr(R"("kind":"job_start")"));
  EXPECT_EQ(lines[1].size(), 40u);  // the line the full disk cut, ended so that it is one bad line
  EXPECT_THAT(lines[2], ::testing::StartsWith("{"));
  EXPECT_THAT(lines[2], HasSubstr(R"("kind":"operation_end")"));
}

TEST(EventLog, TheFileBeingWrittenCountsAgainstTheCapAndNeverGrowsPastIt) {
  TempDir d;
  config::LogPolicy p;
  p.dir = (d.path / "logs").string();
  p.max_total_bytes = 6000;
  d.file("logs/events-2020-01-01.jsonl", std::string(2500, 'x') + "\n");
  d.file("logs/events-2020-01-02.jsonl", std::string(2500, 'x') + "\n");
  cell::RotatingEventLog log(p);
  for (int k = 0; k < 100; ++k) log.emit(event(cell::EventKind::look));
  std::uint64_t total = 0;
  for (const auto& e : fs::directory_iterator(p.dir)) total += e.file_size();
  EXPECT_LE(total, p.max_total_bytes);
  EXPECT_LE(fs::file_size(log.path()), p.max_total_bytes);
  EXPECT_FALSE(fs::exists(fs::path(p.dir) / "events-2020-01-01.jsonl"));  // the oldest went first
  EXPECT_FALSE(fs::exists(fs::path(p.dir) / "events-2020-01-02.jsonl"));
  EXPECT_GT(log.lost(), 0u);
  EXPECT_GT(fs::file_size(log.path()),
            p.max_total_bytes - 300);  // filled up to the cap, not stopped early
  for (const auto& l : lines_of(log.path()))
    EXPECT_THAT(l, HasSubstr(R"("kind":"look")"));  // whole lines only
}

TEST(EventVocabulary, KindsAndPhasesAreWrittenAsEveryLogHasThemAndUnknownOnesAreNone) {
  using K = cell::EventKind;
  testing::expect_wire_strings(cell::kEventKinds,
                               {{K::job_start, "job_start"},
                                {K::operation_start, "operation_start"},
                                {K::look, "look"},
                                {K::step, "step"},
                                {K::aligned, "aligned"},
                                {K::gripping, "gripping"},
                                {K::pick, "pick"},
                                {K::place, "place"},
                                {K::placed, "placed"},
                                {K::operation_end, "operation_end"},
                                {K::job_end, "job_end"},
                                {K::paused, "paused"},
                                {K::resumed, "resumed"}},
                               cell::event_kind_from_string);
  using P = cell::OperationPhase;
  testing::expect_wire_strings(cell::kOperationPhases, {{P::pick, "pick"}, {P::place, "place"}},
                               cell::operation_phase_from_string);
  // As a line of the log: the same bytes as when the three were strings.
  cell::Event e;
  e.kind = K::step;
  e.operation = 0;
  e.phase = P::place;
  e.state = control::AlignState::fine_pose;
  EXPECT_EQ(
      cell::to_json(e).dump(),
      R"({"schema":"parapick.events/1","t_s":0,"kind":"step","cycle":0,"operation":0,"phase":"place","state":"fine_pose"})");
  e = cell::Event{};
  e.kind = K::job_end;
  EXPECT_EQ(cell::to_json(e).dump(), R"({"schema":"parapick.events/1","t_s":0,"kind":"job_end"})");
}

}  // namespace
}  // namespace parapick::review
