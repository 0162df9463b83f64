// Frame sources without a camera: the V4L2 driver's error paths, the capture section's checks,
// image folders (with and without poses) and video files.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "drivers/camera/recorded_camera.hpp"
#include "drivers/camera/v4l2_camera.hpp"
#include "lib/config/cell_file.hpp"
#include "lib/config/config_error.hpp"
#include "lib/config/samples_file.hpp"
#include "lib/geometry/hiwin_abc.hpp"

namespace parapick::drivers {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct TempDir {
  TempDir()
      : path(fs::temp_directory_path() /
             ("parapick-camera-test-" + std::to_string(::getpid()) + "-" + std::to_string(n++))) {
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
  static inline int n = 0;
};

std::string error_of(const std::string& source) {
  config::CaptureConfig c;
  c.source = source;
  try {
    V4l2Camera cam(c);
  } catch (const ports::CameraError& e) {
    return e.what();
  }
  return "(opened)";
}

TEST(V4l2Camera, AMissingDeviceIsNamed) {
  EXPECT_THAT(error_of("/dev/video-parapick-missing"),
              HasSubstr("/dev/video-parapick-missing: no such device"));
  EXPECT_THAT(error_of("/dev/v4l/by-id/usb-Missing_Camera-video-index0"),
              HasSubstr("no such device (is the camera plugged in?"));
}

TEST(V4l2Camera, AFileOrANonCameraDeviceIsRefused) {
  TempDir d;
  const auto file = d.path / "video0";
  std::ofstream(file) << "not a camera";
  EXPECT_THAT(error_of(file.string()), HasSubstr("not a video device"));
  fs::create_symlink(file, d.path / "by-id-link");
  EXPECT_THAT(error_of((d.path / "by-id-link").string()), HasSubstr("is not a character device"));
  EXPECT_THAT(error_of("/dev/null"),
              HasSubstr("/dev/null: cannot be opened as a V4L2 capture device"));
}

const char* kCamera =
    "camera:\n  image_size_px: [720, 1280]\n  intrinsics: {ku: 985, kv: 985, u0: 360, v0: 640}\n";

std::string cell_error(const std::string& capture) {
  TempDir d;
  const auto f = (d.path / "cell.yaml").string();
  std::ofstream(f) << kCamera << "capture:\n" << capture;
  try {
    config::load_cell_file(f);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(CaptureSection, UnsupportedFormatsAndSizesAreRejected) {
  EXPECT_THAT(cell_error("  pixel_format: H264\n"),
              HasSubstr(":5:17: capture.pixel_format: 'H264' is not allowed: MJPG or YUYV"));
  EXPECT_THAT(cell_error("  size_px: [1920, 1080]\n"),
              HasSubstr("capture: size_px [1920, 1080] turned by 90 degrees gives 1080x1920 px, "
                        "but camera.image_size_px is [720, 1280]"));
  EXPECT_THAT(cell_error("  rotate_deg: 45\n"),
              HasSubstr("capture.rotate_deg: 45 is not allowed: 0, 90, 180 or 270"));
  EXPECT_EQ(cell_error("  source: /dev/v4l/by-id/usb-cam\n  exposure: 156\n  focus: 0\n"),
            "(loaded)");
}

TEST(ImageFolder, FramesComeInNameOrderThenRunOut) {
  TempDir d;
  for (int i : {2, 0, 1})
    cv::imwrite((d.path / fmt::format("f{}.png", i)).string(),
                cv::Mat(8, 8, CV_8UC3, cv::Scalar(i * 50, 0, 0)));
  std::ofstream(d.path / "notes.txt") << "ignored";
  ImageFolderCamera cam(d.path.string());
  ASSERT_EQ(cam.size(), 3u);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(cam.frame_after({}, std::chrono::seconds(1)).bgr.at<cv::Vec3b>(0, 0)[0], i * 50);
  EXPECT_FALSE(cam.last_pose().has_value());
  try {
    cam.frame_after({}, std::chrono::seconds(1));
    FAIL();
  } catch (const ports::CameraError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no more frames (3 used)"));
  }
}

TEST(ImageFolder, ASamplesFileGivesTheOrderAndEachFramesPose) {
  TempDir d;
  std::vector<config::PoseSample> samples;
  for (int i : {1, 0}) {
    const std::string name = fmt::format("{}.png", i);
    cv::imwrite((d.path / name).string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(i * 100, 0, 0)));
    samples.push_back({name, geometry::pose_from_xyzabc({400.0 + i, 0, 300, 180, 0, 0})});
  }
  std::ofstream(d.path / "samples.yaml") << config::samples_file_text(samples);
  ImageFolderCamera cam(d.path.string());
  EXPECT_EQ(cam.frame_after({}, std::chrono::seconds(1)).bgr.at<cv::Vec3b>(0, 0)[0], 100);
  ASSERT_TRUE(cam.last_pose().has_value());
  EXPECT_NEAR(cam.last_pose()->translation().x(), 401, 1e-9);
}

TEST(ImageFolder, MissingOrEmptyIsNamed) {
  TempDir d;
  EXPECT_THROW(ImageFolderCamera((d.path / "nope").string()), ports::CameraError);
  try {
    ImageFolderCamera cam(d.path.string());
    FAIL();
  } catch (const ports::CameraError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no images"));
  }
}

TEST(VideoFile, FramesAreReadInOrder) {
  TempDir d;
  const std::string path = (d.path / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 4; ++i)
      w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 + 50 * i, 40 + 50 * i, 40 + 50 * i)));
  }
  config::CaptureConfig c;
  c.source = "video:" + path;
  auto cam = open_camera(c);
  int previous = -1;
  for (int i = 0; i < 4; ++i) {
    const auto f = cam->frame_after({}, std::chrono::seconds(1));
    ASSERT_EQ(f.bgr.cols, 64);
    const int v = f.bgr.at<cv::Vec3b>(24, 32)[1];
    EXPECT_GT(v, previous);  // each frame brighter: the order is kept
    previous = v;
  }
  EXPECT_THROW(cam->frame_after({}, std::chrono::seconds(1)), ports::CameraError);
  EXPECT_THROW(VideoFileCamera((d.path / "none.avi").string()), ports::CameraError);
}

}  // namespace
}  // namespace parapick::drivers
