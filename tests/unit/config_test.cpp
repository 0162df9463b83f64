// Loading cell, job and scene files: the shipped ones load; bad ones fail with file, line, column,
// key path, the value seen and what is allowed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "lib/config/cell_file.hpp"
#include "lib/config/config_error.hpp"
#include "lib/config/job_file.hpp"
#include "lib/config/scene_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::config {
namespace {

using ::testing::AllOf;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kSource = PARAPICK_SOURCE_DIR;

class TempDir {
 public:
  TempDir()
      : path_(fs::temp_directory_path() / ("parapick-config-test-" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  fs::path path_;
};

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ShippedFiles, Load) {
  const CellConfig cell = load_cell_file(kSource + "/config/cell.yaml");
  EXPECT_DOUBLE_EQ(cell.camera.ku, 985.03);
  EXPECT_EQ(cell.camera.distortion.size(), 5u);
  const JobConfig job = load_job_file(kSource + "/config/jobs/demo.yaml");
  ASSERT_GE(job.markers.size(), 3u);
  ASSERT_NE(job.find_marker("square"), nullptr);
  EXPECT_EQ(job.find_marker("square")->spec.symmetry_deg, 90);
  ASSERT_NE(job.find_marker("skewed"), nullptr);
  EXPECT_NEAR(job.find_marker("skewed")->spec.area_mm2(), 2400, 0.1);
  EXPECT_TRUE(job.find_marker("keyed")->spec.key.has_value());
  const SceneConfig scene = load_scene_file(kSource + "/config/scenes/demo.yaml");
  EXPECT_GE(scene.scene.patches.size(), 4u);
  EXPECT_DOUBLE_EQ(scene.effects.noise_sigma, 2.0);
}

const char* kCamera = R"(camera:
  image_size_px: [720, 1280]
  intrinsics: {ku: 985.03, kv: 984.62, u0: 378.33, v0: 619.76}
)";

TEST(CellFile, TextInMemoryIsNamedInErrors) {
  EXPECT_THAT(error_of([] {
                load_cell_text("embedded:cell.yaml", "camera: {image_size_px: [720, 1280]}\n");
              }),
              HasSubstr("embedded:cell.yaml:1:9: camera.intrinsics: missing"));
  EXPECT_THAT(error_of([] { load_job_text("embedded:job.yaml", "markers: [\n"); }),
              HasSubstr("embedded:job.yaml:"));
}

TEST(CellFile, MissingFileIsNamed) {
  EXPECT_THAT(error_of([] { load_cell_file("/nonexistent/cell.yaml"); }),
              AllOf(HasSubstr("/nonexistent/cell.yaml"), HasSubstr("cannot open")));
}

TEST(CellFile, MalformedYamlGivesLineAndColumn) {
  TempDir d;
  const auto f = d.write("cell.yaml", "camera:\n  image_size_px: [720, 1280\n  intrinsics: {\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(f + ":"), HasSubstr("not valid YAML")));
}

TEST(CellFile, NegativeFocalLengthNamesKeyValueAndRange) {
  TempDir d;
  const auto f = d.write("cell.yaml",
                         "camera:\n  image_size_px: [720, 1280]\n  intrinsics: {ku: -5, kv: "
                         "984.62, u0: 378, v0: 619}\n");
  EXPECT_EQ(error_of([&] { load_cell_file(f); }),
            f + ":3:20: camera.intrinsics.ku: -5 is not allowed: 1 to 1000000 px");
}

TEST(CellFile, UnknownKeyIsCaught) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "detectr: {decimation: 4}\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      AllOf(HasSubstr(f + ":4:1: detectr: unknown key"), HasSubstr("camera, capture, detector")));
}

TEST(CellFile, WrongDistortionCount) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "  distortion: [0.1, 0.2, 0.3]\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(":4:15: camera.distortion:"),
                    HasSubstr("has 3 values: expected 0 or 4 or 5 or 8")));
}

TEST(CellFile, DetectorOptionOutOfRange) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "detector:\n  decimation: 20\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr(":5:15: detector.decimation: 20 is not allowed: a whole number 1 to 8"));
}

// detector.max_reprojection_px: read, 0.2 px by default, named with its range when out of it.
TEST(CellFile, TheReprojectionLimitIsReadAndNamedWhenOutOfRange) {
  TempDir d;
  EXPECT_DOUBLE_EQ(load_cell_text("embedded", kCamera).detector.max_reprojection_px, 0.2);
  const auto ok =
      d.write("ok.yaml", std::string(kCamera) + "detector: {max_reprojection_px: 0.5}\n");
  EXPECT_DOUBLE_EQ(load_cell_file(ok).detector.max_reprojection_px, 0.5);
  const auto bad =
      d.write("bad.yaml", std::string(kCamera) + "detector:\n  max_reprojection_px: 0\n");
  EXPECT_THAT(error_of([&] { load_cell_file(bad); }),
              HasSubstr(":5:24: detector.max_reprojection_px: 0 is not allowed: 0.01 to 10 px"));
}

TEST(CellFile, DetectorMethodAndGainUnitsAreReadAndNamedWhenWrong) {
  TempDir d;
  const auto ok = d.write(
      "ok.yaml", std::string(kCamera) +
                     "detector: {method: paper}\nstrategy:\n  gains: {units: depth_normalised}\n");
  const CellConfig cell = load_cell_file(ok);
  EXPECT_EQ(cell.detector.method, vision::DetectionMethod::paper);
  EXPECT_EQ(cell.alignment.gains.units, control::GainUnits::depth_normalised);
  EXPECT_EQ(load_cell_text("embedded", kCamera).detector.method, vision::DetectionMethod::subpixel);
  EXPECT_EQ(load_cell_text("embedded", kCamera).alignment.gains.units,
            control::GainUnits::mm_per_px);
  const auto bad_method =
      d.write("m.yaml", std::string(kCamera) + "detector:\n  method: contours\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(bad_method); }),
      HasSubstr(":5:11: detector.method: 'contours' is not allowed: subpixel (ours) or paper"));
  const auto bad_units =
      d.write("u.yaml", std::string(kCamera) + "strategy:\n  gains:\n    units: mm\n");
  EXPECT_THAT(error_of([&] { load_cell_file(bad_units); }),
              HasSubstr(":6:12: strategy.gains.units: 'mm' is not allowed: mm_per_px (K1, K2 in mm "
                        "per px of error) or "
                        "depth_normalised"));
}

TEST(CellFile, FramesNearToleranceIsReadAndNamedWhenWrong) {
  TempDir d;
  const auto ok =
      d.write("ok.yaml", std::string(kCamera) + "strategy: {frames_near_tolerance: 9}\n");
  EXPECT_EQ(load_cell_file(ok).alignment.frames_near_tolerance, 9);
  EXPECT_EQ(load_cell_text("embedded", kCamera).alignment.frames_near_tolerance,
            0);  // off unless asked
  const auto bad =
      d.write("f.yaml", std::string(kCamera) + "strategy:\n  frames_near_tolerance: 100\n");
  EXPECT_EQ(
      error_of([&] { load_cell_file(bad); }),
      bad + ":5:26: strategy.frames_near_tolerance: 100 is not allowed: a whole number 0 to 60");
}

std::string job_with(const std::string& marker_body) {
  return "markers:\n  - name: m\n" + marker_body;
}

TEST(JobFile, NotAParallelogramNamesTheCorners) {
  TempDir d;
  const auto f =
      d.write("job.yaml", job_with("    corners_mm: [[-30, -30], [30, -30], [33, 30], [-30, 30]]\n"
                                   "    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(f + ":3:17: markers[0].corners_mm:"),
                    HasSubstr("is not a parallelogram"), HasSubstr("x1-x2+x3-x4 = 3 mm")));
}

TEST(JobFile, ATargetNamedLikeAPartIsRefused) {
  TempDir d;
  std::string path = PARAPICK_SOURCE_DIR;
  path += "/config/jobs/demo.yaml";
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string slot = "name: slot_red";
  ASSERT_NE(text.find(slot), std::string::npos);
  text.replace(text.find(slot), slot.size(), "name: red_block");
  const auto f = d.write("job.yaml", text);
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("'red_block' is not allowed: a part of that name is defined"));
}

TEST(JobFile, ZeroSize) {
  TempDir d;
  const auto f = d.write(
      "job.yaml", job_with("    size_mm: {width: 0, height: 40}\n    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr(":3:22: markers[0].size_mm.width: 0 is not allowed: must be > 0 mm"));
}

TEST(JobFile, EmptyColourRange) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: 40, height: 40}\n"
                                              "    appearance: {colour: {hue_deg: [120, 120]}}\n"));
  EXPECT_THAT(
      error_of([&] { load_job_file(f); }),
      AllOf(HasSubstr(":4:36: markers[0].appearance.colour.hue_deg:"), HasSubstr("empty range")));
}

TEST(JobFile, ABorderedMarkerIsReadAndItsBandChecked) {
  TempDir d;
  const auto ok = d.write(
      "ok.yaml", job_with("    size_mm: {width: 50, height: 50}\n    appearance: dark_on_light\n"
                          "    border_mm: 5\n"));
  const auto job = load_job_file(ok);
  ASSERT_EQ(job.markers.size(), 1u);
  EXPECT_DOUBLE_EQ(job.markers.front().spec.border_mm, 5.0);
  const auto wide = d.write(
      "wide.yaml", job_with("    size_mm: {width: 50, height: 30}\n    appearance: dark_on_light\n"
                            "    border_mm: 15\n"));
  EXPECT_THAT(error_of([&] { load_job_file(wide); }),
              HasSubstr(":5:16: markers[0].border_mm: 15 is not allowed: 0 < border_mm < 15 mm "
                        "(half the marker's smaller width)"));
  const auto zero = d.write(
      "zero.yaml", job_with("    size_mm: {width: 50, height: 50}\n    appearance: dark_on_light\n"
                            "    border_mm: 0\n"));
  EXPECT_THAT(error_of([&] { load_job_file(zero); }),
              HasSubstr(":5:16: markers[0].border_mm: 0 is not allowed: a border is > 0 mm wide"));
}

TEST(JobFile, SymmetryThatDoesNotFit) {
  TempDir d;
  const auto f = d.write(
      "job.yaml", job_with("    size_mm: {width: 60, height: 40}\n    appearance: dark_on_light\n"
                           "    symmetry_deg: 90\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(":5:19: markers[0].symmetry_deg:"), HasSubstr("only for a square")));
}

TEST(JobFile, UnknownAppearance) {
  TempDir d;
  const auto f = d.write("job.yaml",
                         job_with("    size_mm: {width: 60, height: 40}\n    appearance: shiny\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(":4:17: markers[0].appearance: 'shiny' is not allowed"),
                    HasSubstr("dark_on_light")));
}

TEST(JobFile, BothOrNeitherGeometry) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("give exactly one of corners_mm"));
}

TEST(JobFile, DuplicateName) {
  TempDir d;
  const auto f =
      d.write("job.yaml",
              "markers:\n  - {name: a, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n"
              "  - {name: a, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr(":3:12: markers[1].name: 'a' is not allowed: a marker of that name"));
}

TEST(JobFile, WrongTypeIsNamed) {
  TempDir d;
  const auto f =
      d.write("job.yaml",
              job_with("    size_mm: {width: wide, height: 40}\n    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("markers[0].size_mm.width: 'wide' is not allowed: expected a number"));
}

TEST(SceneFile, UnknownMarkerListsTheKnownOnes) {
  TempDir d;
  d.write("job.yaml",
          "markers:\n  - {name: red, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n");
  const auto f =
      d.write("scene.yaml", std::string("markers_from: job.yaml\n") + kCamera +
                                "camera_pose: {look_from_mm: [0, 0, 300], look_at_mm: [0, 0, 0]}\n"
                                "objects:\n  - {marker: blue, pose: {xyz_mm: [0, 0, 0]}}\n");
  EXPECT_THAT(
      error_of([&] { load_scene_file(f); }),
      AllOf(HasSubstr("objects[0].marker: 'blue' is not a marker of"), HasSubstr("known are red")));
}

TEST(SceneFile, DegenerateCameraPose) {
  TempDir d;
  const auto f =
      d.write("scene.yaml",
              std::string(kCamera) +
                  "camera_pose: {look_from_mm: [0, 0, 0], look_at_mm: [0, 0, 0]}\nobjects: []\n");
  EXPECT_THAT(error_of([&] { load_scene_file(f); }),
              AllOf(HasSubstr(":4:14: camera_pose:"), HasSubstr("must differ")));
}

// --- the sections the alignment loop added --------------------------------------------------

TEST(ShippedFiles, ScenariosAndTheFullCellLoad) {
  const CellConfig cell = load_cell_file(kSource + "/config/cell.yaml");
  EXPECT_EQ(cell.alignment.strategy, control::Strategy::fast);
  EXPECT_DOUBLE_EQ(cell.alignment.gains.k_deg_per_px, 0.3175);
  EXPECT_EQ(cell.recovery[Outcome::robot_fault].action, RecoveryAction::stop);
  EXPECT_EQ(cell.recovery[Outcome::marker_not_found].attempts, 2);
  EXPECT_NEAR(cell.sim.kinematics.scale, 0.005, 1e-12);
  EXPECT_NEAR(cell.tool_T_cam.translation().x(), 100, 1e-12);
  for (const char* f : {"/config/scenarios/paper-exp1.yaml", "/config/scenarios/paper-exp2.yaml"}) {
    const JobConfig job = load_job_file(kSource + f);
    EXPECT_TRUE(job.sim_exact_positions);
    ASSERT_EQ(job.sequence.size(), 1u);
  }
  const JobConfig exp1 = load_job_file(kSource + "/config/scenarios/paper-exp1.yaml");
  ASSERT_EQ(exp1.parts[0].look.kind, LookSpec::Kind::cam_T_marker);
  EXPECT_NEAR(exp1.parts[0].look.cam_T_marker.translation().z(), 474.4364, 1e-9);
  EXPECT_NEAR(exp1.parts[0].goal.depth_mm, 200, 1e-12);
}

TEST(CellFile, UnknownRecoveryActionAndOutcome) {
  TempDir d;
  auto f =
      d.write("cell.yaml", std::string(kCamera) + "recovery:\n  robot_fault: {action: ignore}\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      AllOf(HasSubstr(":5:25: recovery.robot_fault.action: 'ignore' is not allowed: retry, skip"),
            HasSubstr("stop")));
  f = d.write("cell2.yaml", std::string(kCamera) + "recovery:\n  robot_falt: {action: stop}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr("recovery.robot_falt: unknown key"), HasSubstr("robot_fault")));
}

// The learned first move (issue 15): on as shipped, its window, and the former 'rate' ignored
// with a notice that says so (a cell file written before still loads).
TEST(CellFile, LearnedFirstMoveSettings) {
  const CellConfig shipped = load_cell_file(kSource + "/config/cell.yaml");
  EXPECT_TRUE(shipped.learn.enabled);
  EXPECT_EQ(shipped.learn.window, 8);
  TempDir d;
  auto f =
      d.write("a.yaml", std::string(kCamera) + "strategy: {learn: {enabled: false, window: 5}}\n");
  EXPECT_FALSE(load_cell_file(f).learn.enabled);
  EXPECT_EQ(load_cell_file(f).learn.window, 5);
  EXPECT_TRUE(load_cell_file(f).notices.empty());
  f = d.write("b.yaml", std::string(kCamera) + "strategy: {learn: {enabled: true, rate: 0.5}}\n");
  const CellConfig former = load_cell_file(f);
  EXPECT_TRUE(former.learn.enabled);
  ASSERT_EQ(former.notices.size(), 1u);
  EXPECT_THAT(former.notices[0], AllOf(HasSubstr(f), HasSubstr("strategy.learn.rate"),
                                       HasSubstr("ignored"), HasSubstr("window")));
  f = d.write("b2.yaml", std::string(kCamera) + "strategy: {learn: {rate: 5}}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("strategy.learn.rate"));
  f = d.write("c.yaml", std::string(kCamera) + "strategy: {learn: {window: 1}}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("strategy.learn.window"));
}

// The look after release and its outcomes (issue 18): the shipped defaults, and what is refused.
TEST(CellFile, PlacementVerifyToleranceAndLearn) {
  const CellConfig shipped = load_cell_file(kSource + "/config/cell.yaml");
  EXPECT_TRUE(shipped.placement.verify);
  EXPECT_TRUE(shipped.placement.learn.enabled);
  EXPECT_DOUBLE_EQ(shipped.placement.tolerance_mm, 0.3);
  EXPECT_DOUBLE_EQ(shipped.placement.tolerance_deg, 0.5);
  EXPECT_EQ(shipped.recovery[Outcome::placed_off].action, RecoveryAction::retry);
  EXPECT_EQ(shipped.recovery[Outcome::part_lost].action, RecoveryAction::stop);
  TempDir d;
  auto f = d.write("a.yaml", std::string(kCamera) + "placement: {verify: false}\n");
  EXPECT_FALSE(load_cell_file(f).placement.learn.enabled);  // nothing to learn from
  f = d.write("b.yaml", std::string(kCamera) + "placement: {verify: false, learn: true}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("placement.learn: true needs verify: true"));
  f = d.write("c.yaml", std::string(kCamera) + "placement: {tolerance: {mm: 0}}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(f), HasSubstr("placement.tolerance.mm")));
  f = d.write("d.yaml", std::string(kCamera) + "recovery:\n  part_lost: {action: retry}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("recovery.part_lost.action: 'retry' is not allowed for part_lost: stop"));
  f = d.write("d2.yaml", std::string(kCamera) + "recovery:\n  part_lost: {action: skip}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("may still be in the gripper"));
  f = d.write("e.yaml", std::string(kCamera) + "recovery:\n  placed_off: {action: skip}\n");
  EXPECT_EQ(load_cell_file(f).recovery[Outcome::placed_off].action, RecoveryAction::skip);
}

TEST(CellFile, SimSectionRanges) {
  TempDir d;
  const auto f =
      d.write("cell.yaml", std::string(kCamera) + "sim:\n  kinematic_error: {scale: 0.5}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("sim.kinematic_error.scale: 0.5 is not allowed: -0.1 to 0.1"));
}

std::string job_base() {
  return "markers:\n  - {name: m, size_mm: {width: 50, height: 50}, appearance: dark_on_light}\n"
         "parts:\n  - {name: p, marker: m, at: {xyz_mm: [400, 0, 20], abc_deg: [180, 0, 0]}, "
         "LOOK}\n"
         "targets:\n  - {name: t, marker: m, at: {xyz_mm: [400, 200, 0], abc_deg: [180, 0, 0]}}\n"
         "sequence:\n  - {part: p, target: t}\n";
}

std::string with_look(const std::string& look) {
  std::string s = job_base();
  s.replace(s.find("LOOK"), 4, look);
  return s;
}

TEST(JobFile, LookMustBeExactlyOneKind) {
  TempDir d;
  const auto f =
      d.write("job.yaml", with_look("look: {height_mm: 250, tool_pose: {xyz_mm: [0, 0, 0]}}"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr("parts[0].look:"), HasSubstr("give exactly one of tool_pose")));
}

TEST(JobFile, CamTMarkerMustBeARotation) {
  TempDir d;
  const auto f = d.write(
      "job.yaml",
      with_look(
          "look: {cam_T_marker: {R: [[1, 0, 0], [0, 1, 0], [0, 0.1, 1]], t_mm: [0, 0, 300]}}"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr("parts[0].look.cam_T_marker.R:"), HasSubstr("is not a rotation")));
}

TEST(JobFile, PartWithAnUnknownMarker) {
  TempDir d;
  std::string s = with_look("look: {height_mm: 250}");
  s.replace(s.find("marker: m, at: {xyz_mm: [400, 0"), 9, "marker: q");
  const auto f = d.write("job.yaml", s);
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("parts[0].marker: 'q' is not a marker of this job: known are m"));
}

TEST(JobFile, SequenceWithAnUnknownPart) {
  TempDir d;
  std::string s = with_look("look: {height_mm: 250}");
  s.replace(s.find("{part: p,"), 9, "{part: x,");
  const auto f = d.write("job.yaml", s);
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("sequence[0].part: 'x' is not a part of this job: known are p"));
}

TEST(JobFile, CyclesMustBePositive) {
  TempDir d;
  const auto f = d.write("job.yaml", with_look("look: {height_mm: 250}") + "cycles: 0\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("cycles: 0 is not allowed: a whole number 1 to 1000000"));
}

TEST(JobFile, RehearsedFailuresNameRealPartsAndMoves) {
  TempDir d;
  auto f = d.write("job.yaml", with_look("look: {height_mm: 250}") +
                                   "simulation: {missing: [p], robot_fault_at_moves: [3, 9]}\n");
  const JobConfig job = load_job_file(f);
  EXPECT_EQ(job.sim_missing, std::vector<std::string>{"p"});
  EXPECT_EQ(job.sim_robot_fault_moves, (std::vector<int>{3, 9}));
  f = d.write("job.yaml",
              with_look("look: {height_mm: 250}") + "simulation: {missing: [nobody]}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("simulation.missing[0]"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("no part or target of this name"));
  f = d.write("job.yaml",
              with_look("look: {height_mm: 250}") + "simulation: {robot_fault_at_moves: [0]}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("robot_fault_at_moves[0]: 0 is not allowed"));
  f = d.write("job.yaml", with_look("look: {height_mm: 250}") +
                              "simulation: {slip_at_release: [{part: p, xy_mm: [1.5, -0.5], "
                              "yaw_deg: 2}], lost_at_release: [p]}\n");
  const JobConfig slipping = load_job_file(f);
  ASSERT_EQ(slipping.sim_slips.size(), 1u);
  EXPECT_DOUBLE_EQ(slipping.sim_slips[0].x_mm, 1.5);
  EXPECT_DOUBLE_EQ(slipping.sim_slips[0].yaw_deg, 2.0);
  EXPECT_EQ(slipping.sim_lost_at_release, std::vector<std::string>{"p"});
  f = d.write("job.yaml", with_look("look: {height_mm: 250}") +
                              "simulation: {slip_at_release: [{part: t, xy_mm: [1, 0]}]}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("slip_at_release[0].part: 't' is not a part of this job"));
  f = d.write("job.yaml", with_look("look: {height_mm: 250}") +
                              "simulation: {slip_at_release: [{part: p, xy_mm: [1]}]}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("slip_at_release[0].xy_mm: give [x, y]"));
}

TEST(CellFile, ServiceResumeAfterCrashIsOperatorUnlessSaidOtherwise) {
  TempDir d;
  EXPECT_FALSE(load_cell_file(d.write("a.yaml", kCamera)).service.resume_after_crash_automatic);
  auto f = d.write("b.yaml", std::string(kCamera) + "service: {resume_after_crash: automatic}\n");
  EXPECT_TRUE(load_cell_file(f).service.resume_after_crash_automatic);
  f = d.write("c.yaml", std::string(kCamera) + "service: {resume_after_crash: always}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr("service.resume_after_crash: 'always' is not allowed: operator"),
                    HasSubstr("automatic")));
}

TEST(CellFile, CellNameIsTheHostNameUnlessGivenAndOnlyOfSafeCharacters) {
  TempDir d;
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  EXPECT_EQ(load_cell_file(d.write("a.yaml", kCamera)).cell_name, std::string(host));
  auto f = d.write("b.yaml", std::string(kCamera) + "cell_name: cell-07.hall_B\n");
  EXPECT_EQ(load_cell_file(f).cell_name, "cell-07.hall_B");
  // Each bad value: the file, its line, the key, the value seen and what is allowed.
  const std::pair<const char*, const char*> bad[] = {
      {"cell_name: \"\"", "cell_name: '' is not allowed: 1 to 64 letters, digits"},
      {"cell_name: \"cell 7\"", "cell_name: 'cell 7' is not allowed: 1 to 64 letters, digits"},
      {"cell_name: c\u00e9ll", "is not allowed"},
      {"cell_name: a/b", "cell_name: 'a/b' is not allowed"},
      {"cell_name: [a, b]", "cell_name: '[a, b]' is not allowed"},
      {"cell_name: {a: 1}", "is not allowed"},
  };
  for (const auto& [yaml, want] : bad) {
    f = d.write("c.yaml", std::string(kCamera) + yaml + "\n");
    const std::string e = error_of([&] { load_cell_file(f); });
    EXPECT_THAT(e, AllOf(HasSubstr(f + ":4:"), HasSubstr(want), HasSubstr("'.', '_' or '-'")))
        << yaml;
  }
  // A key without a value is left out, as everywhere in the file: the host name.
  f = d.write("n.yaml", std::string(kCamera) + "cell_name:\n");
  EXPECT_EQ(load_cell_file(f).cell_name, std::string(host));
  f = d.write("d.yaml", std::string(kCamera) + "cell_name: " + std::string(65, 'x') + "\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("1 to 64"));
  f = d.write("e.yaml", std::string(kCamera) + "cell_name: " + std::string(64, 'x') + "\n");
  EXPECT_EQ(load_cell_file(f).cell_name, std::string(64, 'x'));
}

TEST(CellFile, MetricsListenOnlyWhereTheFileSaysAndOnlyAnAddress) {
  TempDir d;
  EXPECT_EQ(load_cell_file(d.write("a.yaml", kCamera)).metrics.listen, "");  // absent: off
  auto f = d.write("b.yaml", std::string(kCamera) + "metrics: {listen: \"127.0.0.1:9464\"}\n");
  EXPECT_EQ(load_cell_file(f).metrics.listen, "127.0.0.1:9464");
  // A bare port or 0.0.0.0 would listen on every interface, a name on whatever it resolves to:
  // refused, with the file, the line, the key, the value and what is allowed.
  f = d.write("d.yaml", std::string(kCamera) + "metrics:\n  listen: \"9464\"\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(ContainsRegex(R"(d\.yaml:[0-9]+:[0-9]+: metrics\.listen: '9464' is not)"),
                    HasSubstr("A.B.C.D:PORT"), HasSubstr("no IPv6")));
  for (const char* bad : {"localhost:9464", "0.0.0.0:9464", "127.0.0.1:0", "[::1]:9464"}) {
    f = d.write("e.yaml", std::string(kCamera) + "metrics: {listen: \"" + bad + "\"}\n");
    EXPECT_THAT(error_of([&] { load_cell_file(f); }),
                HasSubstr(std::string("metrics.listen: '") + bad + "' is not allowed"));
  }
  f = d.write("h.yaml", std::string(kCamera) + "metrics: {port: 9464}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("metrics"));
}

TEST(CellFile, TransfersHaveACapToo) {
  TempDir d;
  auto f =
      d.write("a.yaml", std::string(kCamera) + "limits: {transfer_step: {mm: 800, deg: 120}}\n");
  const CellConfig c = load_cell_file(f);
  EXPECT_EQ(c.limits.max_transfer_step_mm, 800);
  EXPECT_EQ(c.limits.max_transfer_step_deg, 120);
  f = d.write("b.yaml", std::string(kCamera) + "limits: {transfer_step: {mm: 0}}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("limits.transfer_step.mm: 0 is not allowed"));
}

TEST(JobFile, RehearsedErrorsAndStateWriteFailures) {
  TempDir d;
  auto f = d.write("job.yaml",
                   with_look("look: {height_mm: 250}") +
                       "simulation: {robot_error_at_moves: [2], state_write_fails_at: gripping}\n");
  const JobConfig job = load_job_file(f);
  EXPECT_EQ(job.sim_robot_error_moves, std::vector<int>{2});
  EXPECT_EQ(job.sim_state_write_fails_at, "gripping");
  f = d.write("job.yaml",
              with_look("look: {height_mm: 250}") + "simulation: {state_write_fails_at: place}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr("simulation.state_write_fails_at: 'place' is not allowed"),
                    HasSubstr("gripping")));
}

TEST(CellFile, ARepeatedKeyIsAnErrorNamingBothLines) {
  TempDir d;
  // The second limits: (a 1 mm box) used to be ignored, the first one winning.
  auto f = d.write("cell.yaml", std::string(kCamera) +
                                    "limits:\n  frame_timeout_s: 2\nlimits:\n  workspace_mm: {min: "
                                    "[0, 0, 0], max: [1, 1, 1]}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr("cell.yaml:6:1: limits: given twice"), HasSubstr("line 4")));
  f = d.write("cell2.yaml", std::string(kCamera) + "limits: {coarse_step: {mm: 5, mm: 500}}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("limits.coarse_step.mm: given twice"));
  f = d.write("job.yaml", with_look("look: {height_mm: 250}") + "cycles: 2\ncycles: 3\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("cycles: given twice"));
  f = d.write("job2.yaml", with_look("look: {height_mm: 250, height_mm: 300}"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              HasSubstr("parts[0].look.height_mm: given twice"));
}

TEST(JobFile, AnEmptySequenceNamesItsLine) {
  TempDir d;
  std::string text = with_look("look: {height_mm: 250}");
  text.replace(text.find("sequence:\n  - {part: p, target: t}\n"),
               std::string("sequence:\n  - {part: p, target: t}\n").size(), "sequence: []\n");
  const auto f = d.write("job.yaml", text);
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr("job.yaml:7:"), HasSubstr("sequence: the list is empty")));
}

TEST(CellFile, LoggingPerShiftWithItsCapsAndBadTimesNamed) {
  TempDir d;
  const std::string base =
      "camera:\n  image_size_px: [720, 1280]\n  intrinsics: {ku: 985, kv: 984.62, u0: 378, v0: "
      "619}\n";
  auto f = d.write("cell.yaml",
                   base +
                       "logging: {dir: /tmp/x, per: shift, shift_starts: [\"05:30\", \"17:30\"], "
                       "max_total_mb: 50,\n"
                       "          snapshots: {max_files: 10, max_total_mb: 5, last_events: 20}}\n");
  const CellConfig c = load_cell_file(f);
  EXPECT_TRUE(c.logging.per_shift);
  EXPECT_EQ(c.logging.shift_starts_min, (std::vector<int>{330, 1050}));
  EXPECT_EQ(c.logging.max_total_bytes, 50ull << 20);
  EXPECT_EQ(c.logging.snapshots.max_files, 10);
  EXPECT_EQ(c.logging.snapshots.last_events, 20);
  f = d.write("cell.yaml", base + "logging: {shift_starts: [\"14:00\", \"06:00\"]}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("ascending"));
  f = d.write("cell.yaml", base + "logging: {shift_starts: [\"6am\"]}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("logging.shift_starts[0]"));
  f = d.write("cell.yaml", base + "logging: {per: week}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("day or shift is allowed"));
}

}  // namespace
}  // namespace parapick::config

namespace parapick::config {
namespace {

TEST(HiwinSection, TheShippedFakeHiwinCellMatchesTheDefaults) {
  const CellConfig c = load_cell_file(kSource + "/config/cell.fake-hiwin.yaml");
  EXPECT_EQ(c.robot.driver, "hiwin");
  EXPECT_EQ(c.hiwin.host, "127.0.0.1");
  EXPECT_EQ(c.hiwin.port, 15020);
  const HiwinConfig d;
  EXPECT_EQ(c.hiwin.registers.pose, d.registers.pose);
  EXPECT_EQ(c.hiwin.registers.motion_state, 524);
  EXPECT_EQ(c.hiwin.commands.stop, 6);
  EXPECT_EQ(c.hiwin.unit_id, 0xFF);
  EXPECT_EQ(c.hiwin.request_timeout, std::chrono::milliseconds(500));
  EXPECT_EQ(c.hiwin.word_order, WordOrder::low_first);
  EXPECT_EQ(c.hiwin.gripper_time, std::chrono::milliseconds(300));
  EXPECT_FALSE(c.hiwin.part_present_di.has_value());
}

TEST(HiwinSection, BadRegisterMapsAreRejectedWithFileAndLine) {
  TempDir d;
  auto cell = [&](const std::string& hiwin) {
    return d.write("hiwin.yaml", std::string(kCamera) + "hiwin:\n" + hiwin);
  };
  std::string f = cell("  registers: {pose_ir: 305}\n");
  EXPECT_EQ(error_of([&] { load_cell_file(f); }),
            f + ":5:14: hiwin.registers: pose_ir (305..316) overlaps joints_ir (300..311): each "
                "register has one meaning");
  f = cell("  registers: {command_hr: 190}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("trigger_hr (200..200) overlaps command_hr block (190..215)"));
  f = cell("  port: 70000\n");
  EXPECT_EQ(error_of([&] { load_cell_file(f); }),
            f + ":5:9: hiwin.port: 70000 is not allowed: a whole number 1 to 65535");
  f = cell("  commands: {ptp: 6}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), HasSubstr("ptp and stop are both command 6"));
  f = cell("  abc_convention: zyz\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      AllOf(HasSubstr(":5:19: hiwin.abc_convention: 'zyz' is not allowed"), HasSubstr("rz_ry_rx")));
  f = cell("  gripper: {do: 0}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("hiwin.gripper.do: 0 is not allowed: a whole number 1 to 4096"));
  f = cell("  registers: {coil_base: 300}\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      AllOf(HasSubstr("hiwin.registers.coil_base: unknown key"), HasSubstr("do_coil_base")));
  f = cell("  reconnect_backoff_s: {initial: 2, max: 1}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr("max (1000 ms) is below initial (2000 ms)"));
}

}  // namespace
}  // namespace parapick::config

#include "lib/config/cell_file_edit.hpp"

namespace parapick::config {
namespace {

TEST(CellFileEdit, CalibrationIsWrittenInPlaceAndEverythingElseKept) {
  std::ifstream in(kSource + "/config/cell.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  vision::CameraModel cam = load_cell_text("cell.yaml", text).camera;
  cam.ku = 990.125;
  cam.u0 = 380.5;
  cam.distortion = {-0.05, 0.08, 0.001, -0.002, 0.01};
  const std::string edited = with_camera_calibration("cell.yaml", text, cam);
  const CellConfig back = load_cell_text("cell.yaml", edited);
  EXPECT_DOUBLE_EQ(back.camera.ku, 990.125);
  EXPECT_DOUBLE_EQ(back.camera.u0, 380.5);
  EXPECT_EQ(back.camera.distortion.size(), 5u);
  EXPECT_NE(edited.find("# OpenCV order: k1 k2 p1 p2 [k3 [k4 k5 k6]]"),
            std::string::npos);  // the comment stays
  EXPECT_NE(edited.find("# The configured (calibrated) model"), std::string::npos);
  // Only the three camera lines changed.
  auto count_lines = [](const std::string& s) { return std::count(s.begin(), s.end(), '\n'); };
  EXPECT_EQ(count_lines(edited), count_lines(text));

  const geometry::Pose tc = geometry::pose_from_xyzabc({99.5, 0.25, -110.75, 0.5, -0.25, 0.125});
  const std::string with_he = with_hand_eye("cell.yaml", edited, tc);
  EXPECT_TRUE(load_cell_text("cell.yaml", with_he).tool_T_cam.isApprox(tc, 1e-9));
  EXPECT_EQ(count_lines(with_he), count_lines(text));
}

TEST(CellFileEdit, AMissingSectionIsAddedAndABrokenFileRefused) {
  const std::string minimal = std::string(kCamera);
  const geometry::Pose tc = geometry::pose_from_xyzabc({100, 0, -110, 0, 0, 90});
  const std::string out = with_hand_eye("m.yaml", minimal, tc);
  EXPECT_NE(out.find("hand_eye:\n  tool_T_cam: {xyz_mm: [100, 0, -110]"), std::string::npos) << out;
  EXPECT_THROW(with_hand_eye("bad.yaml", "camera: [\n", tc), ConfigError);
}

}  // namespace
}  // namespace parapick::config

namespace parapick::config {
namespace {

std::string camera_with_response(const std::string& response) {
  return "camera:\n  image_size_px: [720, 1280]\n  intrinsics: {ku: 985, kv: 985, u0: 378, v0: "
         "619}\n  response: " +
         response + "\n";
}

TEST(CellFile, CameraResponseIsSrgbUnlessSaid) {
  TempDir d;
  EXPECT_EQ(load_cell_file(d.write("a.yaml", std::string(kCamera))).camera.response,
            vision::Response::srgb());
  EXPECT_EQ(load_cell_file(d.write("b.yaml", camera_with_response("linear"))).camera.response,
            vision::Response::linear());
  EXPECT_EQ(load_cell_file(d.write("c.yaml", camera_with_response("srgb"))).camera.response,
            vision::Response::srgb());
  EXPECT_EQ(load_cell_file(d.write("d.yaml", camera_with_response("{gamma: 2.4}"))).camera.response,
            vision::Response::power(2.4));
  // The simulated cell's true camera has its own, which may differ (like the hand-eye error).
  const auto cell = load_cell_file(d.write(
      "e.yaml", std::string(kCamera) + "sim:\n  camera:\n    image_size_px: [720, 1280]\n"
                                       "    intrinsics: {ku: 985, kv: 985, u0: 378, v0: 619}\n"
                                       "    response: {gamma: 2.0}\n"));
  EXPECT_EQ(cell.sim.true_camera->response, vision::Response::power(2.0));
  // Without one, the configured camera's: a sim.camera that models an intrinsics error only must
  // not change the tone curve behind the detector's back.
  const auto same = load_cell_file(
      d.write("f.yaml", camera_with_response("linear") +
                            "sim:\n  camera:\n    image_size_px: [720, 1280]\n"
                            "    intrinsics: {ku: 990, kv: 985, u0: 378, v0: 619}\n"));
  EXPECT_EQ(same.sim.true_camera->response, vision::Response::linear());
}

// The simulated camera sends what the configured capture would: MJPG frames JPEG-compressed at 85,
// YUYV frames uncompressed with their chroma halved across, both from a lens sharp at 250 mm;
// sim.effects may say otherwise.
TEST(CellFile, TheSimulatedCameraCompressesAsTheCaptureFormatDoes) {
  TempDir d;
  const auto plain = load_cell_file(d.write("a.yaml", std::string(kCamera)));
  EXPECT_EQ(plain.capture.pixel_format, "MJPG");
  EXPECT_EQ(plain.sim.effects.jpeg_quality, 85);
  EXPECT_EQ(plain.sim.effects.focus_mm, 250.0);
  const auto yuyv =
      load_cell_file(d.write("b.yaml", std::string(kCamera) + "capture: {pixel_format: YUYV}\n"));
  EXPECT_EQ(yuyv.sim.effects.jpeg_quality, 0);
  EXPECT_TRUE(yuyv.sim.effects.yuyv_chroma);
  EXPECT_FALSE(plain.sim.effects.yuyv_chroma);
  const auto stated = load_cell_file(d.write(
      "c.yaml",
      std::string(kCamera) + "sim:\n  effects: {jpeg_quality: 60, focus_mm: 0, noise_sigma: 1}\n"));
  EXPECT_EQ(stated.sim.effects.jpeg_quality, 60);
  EXPECT_EQ(stated.sim.effects.focus_mm, 0.0);
  const auto f =
      d.write("e.yaml", std::string(kCamera) +
                            "capture: {pixel_format: YUYV}\nsim:\n  effects: {jpeg_quality: 85}\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      HasSubstr(
          f + ":6:27: sim.effects.jpeg_quality: 85 is not allowed with capture.pixel_format YUYV"));
  const auto partly = load_cell_file(
      d.write("d.yaml", std::string(kCamera) + "sim:\n  effects: {noise_sigma: 1}\n"));
  EXPECT_EQ(partly.sim.effects.jpeg_quality, 85);
  EXPECT_EQ(partly.sim.effects.focus_mm, 250.0);
}

TEST(CellFile, TheEdgeChannelIsLumaUnlessSaid) {
  TempDir d;
  EXPECT_EQ(load_cell_file(d.write("a.yaml", std::string(kCamera))).detector.edge_channel,
            vision::EdgeChannel::luma);
  EXPECT_EQ(
      load_cell_file(d.write("b.yaml", std::string(kCamera) + "detector: {edge_channel: colour}\n"))
          .detector.edge_channel,
      vision::EdgeChannel::colour);
  const auto f = d.write("c.yaml", std::string(kCamera) + "detector: {edge_channel: rgb}\n");
  EXPECT_THAT(
      error_of([&] { load_cell_file(f); }),
      AllOf(
          HasSubstr(f + ":4:26: detector.edge_channel: 'rgb' is not allowed: luma (MJPG and YUYV"),
          HasSubstr("or colour (frames with full-resolution chroma)")));
}

TEST(CellFile, ABadCameraResponseNamesLineValueAndWhatIsAllowed) {
  TempDir d;
  const auto f = d.write("cell.yaml", camera_with_response("sRGB2"));
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(f + ":4:13: camera.response: 'sRGB2' is not allowed:"),
                    HasSubstr("linear, srgb or {gamma: G} with 1.0 <= G <= 3.0")));
  const auto g = d.write("g.yaml", camera_with_response("{gamma: 0.5}"));
  EXPECT_THAT(error_of([&] { load_cell_file(g); }),
              HasSubstr(g + ":4:21: camera.response.gamma: 0.5 is not allowed: 1 to 3"));
  const auto h = d.write("h.yaml", camera_with_response("{gama: 2}"));
  EXPECT_THAT(error_of([&] { load_cell_file(h); }), HasSubstr("camera.response.gama: unknown key"));
  const auto s = d.write("s.yaml", camera_with_response("[2.2]"));
  EXPECT_THAT(error_of([&] { load_cell_file(s); }),
              AllOf(HasSubstr("camera.response: '"), HasSubstr("2.2"),
                    HasSubstr("is not allowed: linear, srgb or {gamma: G} with 1.0 <= G <= 3.0")));
}

}  // namespace
}  // namespace parapick::config
