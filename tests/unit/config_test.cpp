// Loading cell, job and scene files: the shipped ones load; bad ones fail with file, line, column,
// key path, the value seen and what is allowed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lib/cell/cell_file.hpp"
#include "lib/cell/config_error.hpp"
#include "lib/cell/job_file.hpp"
#include "lib/cell/scene_file.hpp"

namespace parapick::cell {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kSource = PARAPICK_SOURCE_DIR;

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("parapick-config-test-" + std::to_string(::getpid()))) {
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

TEST(CellFile, MissingFileIsNamed) {
  EXPECT_THAT(error_of([] { load_cell_file("/nonexistent/cell.yaml"); }),
              AllOf(HasSubstr("/nonexistent/cell.yaml"), HasSubstr("cannot open")));
}

TEST(CellFile, MalformedYamlGivesLineAndColumn) {
  TempDir d;
  const auto f = d.write("cell.yaml", "camera:\n  image_size_px: [720, 1280\n  intrinsics: {\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }), AllOf(HasSubstr(f + ":"), HasSubstr("not valid YAML")));
}

TEST(CellFile, NegativeFocalLengthNamesKeyValueAndRange) {
  TempDir d;
  const auto f = d.write("cell.yaml", "camera:\n  image_size_px: [720, 1280]\n  intrinsics: {ku: -5, kv: 984.62, u0: 378, v0: 619}\n");
  EXPECT_EQ(error_of([&] { load_cell_file(f); }), f + ":3:20: camera.intrinsics.ku: -5 is not allowed: 1 to 1000000 px");
}

TEST(CellFile, UnknownKeyIsCaught) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "detectr: {decimation: 4}\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(f + ":4:1: detectr: unknown key"), HasSubstr("camera, detector")));
}

TEST(CellFile, WrongDistortionCount) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "  distortion: [0.1, 0.2, 0.3]\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              AllOf(HasSubstr(":4:15: camera.distortion:"), HasSubstr("has 3 values: expected 0 or 4 or 5 or 8")));
}

TEST(CellFile, DetectorOptionOutOfRange) {
  TempDir d;
  const auto f = d.write("cell.yaml", std::string(kCamera) + "detector:\n  decimation: 20\n");
  EXPECT_THAT(error_of([&] { load_cell_file(f); }),
              HasSubstr(":5:15: detector.decimation: 20 is not allowed: a whole number 1 to 8"));
}

std::string job_with(const std::string& marker_body) { return "markers:\n  - name: m\n" + marker_body; }

TEST(JobFile, NotAParallelogramNamesTheCorners) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    corners_mm: [[-30, -30], [30, -30], [33, 30], [-30, 30]]\n"
                                              "    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(f + ":3:17: markers[0].corners_mm:"), HasSubstr("is not a parallelogram"),
                    HasSubstr("x1-x2+x3-x4 = 3 mm")));
}

TEST(JobFile, ZeroSize) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: 0, height: 40}\n    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr(":3:22: markers[0].size_mm.width: 0 is not allowed: must be > 0 mm"));
}

TEST(JobFile, EmptyColourRange) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: 40, height: 40}\n"
                                              "    appearance: {colour: {hue_deg: [120, 120]}}\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(":4:36: markers[0].appearance.colour.hue_deg:"), HasSubstr("empty range")));
}

TEST(JobFile, SymmetryThatDoesNotFit) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: 60, height: 40}\n    appearance: dark_on_light\n"
                                              "    symmetry_deg: 90\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), AllOf(HasSubstr(":5:19: markers[0].symmetry_deg:"), HasSubstr("only for a square")));
}

TEST(JobFile, UnknownAppearance) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: 60, height: 40}\n    appearance: shiny\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }),
              AllOf(HasSubstr(":4:17: markers[0].appearance: 'shiny' is not allowed"), HasSubstr("dark_on_light")));
}

TEST(JobFile, BothOrNeitherGeometry) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("give exactly one of corners_mm"));
}

TEST(JobFile, DuplicateName) {
  TempDir d;
  const auto f = d.write("job.yaml", "markers:\n  - {name: a, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n"
                                     "  - {name: a, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n");
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr(":3:12: markers[1].name: 'a' is not allowed: a marker of that name"));
}

TEST(JobFile, WrongTypeIsNamed) {
  TempDir d;
  const auto f = d.write("job.yaml", job_with("    size_mm: {width: wide, height: 40}\n    appearance: dark_on_light\n"));
  EXPECT_THAT(error_of([&] { load_job_file(f); }), HasSubstr("markers[0].size_mm.width: 'wide' is not allowed: expected a number"));
}

TEST(SceneFile, UnknownMarkerListsTheKnownOnes) {
  TempDir d;
  d.write("job.yaml", "markers:\n  - {name: red, size_mm: {width: 9, height: 9}, appearance: dark_on_light}\n");
  const auto f = d.write("scene.yaml", std::string("markers_from: job.yaml\n") + kCamera +
                                           "camera_pose: {look_from_mm: [0, 0, 300], look_at_mm: [0, 0, 0]}\n"
                                           "objects:\n  - {marker: blue, pose: {xyz_mm: [0, 0, 0]}}\n");
  EXPECT_THAT(error_of([&] { load_scene_file(f); }),
              AllOf(HasSubstr("objects[0].marker: 'blue' is not a marker of"), HasSubstr("known are red")));
}

TEST(SceneFile, DegenerateCameraPose) {
  TempDir d;
  const auto f = d.write("scene.yaml", std::string(kCamera) + "camera_pose: {look_from_mm: [0, 0, 0], look_at_mm: [0, 0, 0]}\nobjects: []\n");
  EXPECT_THAT(error_of([&] { load_scene_file(f); }), AllOf(HasSubstr(":4:14: camera_pose:"), HasSubstr("must differ")));
}

}  // namespace
}  // namespace parapick::cell
