// Detection and pose time per 720 x 1280 frame (Google Benchmark).
//   build/bin/parapick_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "tests/support/views.hpp"

namespace parapick {
namespace {

struct Fixture {
  vision::CameraModel camera = testing::paper_camera();
  sim::Renderer renderer{camera};
  vision::Detector detector{camera};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// A typical look: 60 mm marker at 250 mm, tilted 20 degrees, turned, off-centre, sigma 2, blur 0.7.
cv::Mat typical_frame(const vision::MarkerSpec& spec, const cv::Vec3d& colour,
                      double distance = 250) {
  testing::ViewParams v;
  v.distance_mm = distance;
  v.tilt_deg = 20;
  v.tilt_axis_deg = 30;
  v.yaw_deg = 17;
  v.offset_u_px = 60;
  v.offset_v_px = -90;
  return fixture()
      .renderer
      .render(testing::single_marker_scene(spec, colour), testing::view_pose(v, fixture().camera),
              testing::effects(2.0, 0.7))
      .bgr;
}

void BM_DetectFullFrame(benchmark::State& state) {
  const auto spec = testing::square_spec();
  const cv::Mat frame = typical_frame(spec, {40, 40, 200}, static_cast<double>(state.range(0)));
  for (auto _ : state) {
    auto r = fixture().detector.detect(frame, spec);
    if (!r.found()) state.SkipWithError("not found");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DetectFullFrame)
    ->ArgName("distance_mm")
    ->Arg(150)
    ->Arg(250)
    ->Arg(400)
    ->Arg(600)
    ->Unit(benchmark::kMicrosecond);

void BM_DetectWithRegionHint(benchmark::State& state) {
  const auto spec = testing::square_spec();
  const cv::Mat frame = typical_frame(spec, {40, 40, 200});
  const auto first = fixture().detector.detect(frame, spec);
  cv::Rect box;
  for (const auto& p : first.markers.at(0).corners_px)
    box |= cv::Rect(static_cast<int>(p.x()), static_cast<int>(p.y()), 1, 1);
  vision::DetectionHints hints;
  hints.region_px = box;
  hints.previous = &first.markers[0];
  for (auto _ : state) {
    auto r = fixture().detector.detect(frame, spec, hints);
    if (!r.found() || !r.used_region_hint) state.SkipWithError("hint not used");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DetectWithRegionHint)->Unit(benchmark::kMicrosecond);

void BM_DetectDarkOnLightKeyed(benchmark::State& state) {
  const auto spec = testing::keyed_spec();
  const cv::Mat frame = typical_frame(spec, {45, 45, 45});
  for (auto _ : state) {
    auto r = fixture().detector.detect(frame, spec);
    if (!r.found()) state.SkipWithError("not found");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DetectDarkOnLightKeyed)->Unit(benchmark::kMicrosecond);

void BM_Pose(benchmark::State& state) {
  const auto spec = testing::square_spec();
  const cv::Mat frame = typical_frame(spec, {40, 40, 200});
  const auto corners = fixture().detector.detect(frame, spec).markers.at(0).corners_undistorted_px;
  const auto method = static_cast<vision::PoseMethod>(state.range(0));
  state.SetLabel(std::string(vision::to_string(method)));
  for (auto _ : state)
    benchmark::DoNotOptimize(vision::estimate_pose(corners, spec, fixture().camera, method));
}
BENCHMARK(BM_Pose)->ArgName("method")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_ImageErrors(benchmark::State& state) {
  const auto spec = testing::square_spec();
  const cv::Mat frame = typical_frame(spec, {40, 40, 200});
  const auto corners = fixture().detector.detect(frame, spec).markers.at(0).corners_undistorted_px;
  for (auto _ : state)
    benchmark::DoNotOptimize(vision::image_errors(corners, spec, fixture().camera, {0.0, 250}));
}
BENCHMARK(BM_ImageErrors)->Unit(benchmark::kNanosecond);

void BM_RenderFrame(benchmark::State& state) {
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  testing::ViewParams v;
  v.tilt_deg = 20;
  const auto pose = testing::view_pose(v, fixture().camera);
  for (auto _ : state)
    benchmark::DoNotOptimize(fixture().renderer.render(scene, pose, testing::effects(2.0, 0.7)));
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace parapick

BENCHMARK_MAIN();
