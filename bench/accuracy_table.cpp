// The corner and pose accuracy table: rendered 720 x 1280 frames of the 60 mm square over random
// views (tilt 0-45 degrees about any axis, any yaw, off-centre), detected, and compared with the
// truth. Prints a Markdown table.   build/bin/parapick_accuracy [frames_per_row]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "lib/vision/detector.hpp"
#include "lib/vision/marker_pose.hpp"
#include "tests/support/views.hpp"

namespace parapick {
namespace {

using geometry::rad_to_deg;

struct Condition {
  const char* label;
  double dist_lo, dist_hi, tilt_max, noise, blur;
  bool centred = false;
};

struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / static_cast<double>(v.size());
  }
  double rms() const {
    double s = 0;
    for (double x : v) s += x * x;
    return v.empty() ? NAN : std::sqrt(s / static_cast<double>(v.size()));
  }
  double p95() const {
    if (v.empty()) return NAN;
    auto c = v;
    std::sort(c.begin(), c.end());
    return c[static_cast<std::size_t>(0.95 * static_cast<double>(c.size() - 1))];
  }
};

// The truth pose turned by the symmetry step that best matches the detected corner order.
geometry::Pose matched_truth(const vision::Corners& found, const sim::MarkerTruth& t) {
  int best_shift = 0;
  double best = 1e18;
  for (int s = 0; s < 4; ++s) {
    double e = 0;
    for (int i = 0; i < 4; ++i) e += (found[i] - t.corners_px[(i + s) % 4]).squaredNorm();
    if (e < best) best = e, best_shift = s;
  }
  return t.cam_T_marker * geometry::make_pose(geometry::rot_z(geometry::deg_to_rad(90.0 * best_shift)), {0, 0, 0});
}

double corner_error_sq(const vision::Corners& found, const vision::Corners& truth) {
  double best = 1e18;
  for (int s = 0; s < 4; ++s) {
    double e = 0;
    for (int i = 0; i < 4; ++i) e += (found[i] - truth[(i + s) % 4]).squaredNorm();
    best = std::min(best, e);
  }
  return best;
}

// A random view: distance in [lo, hi], tilt in [0, tilt_max] about any axis, any yaw, the centre
// within +-150 px (u) and +-250 px (v) of the principal point unless `centred`.
testing::ViewParams random_view(std::mt19937& rng, double lo, double hi, double tilt_max, bool centred) {
  std::uniform_real_distribution<double> dist(lo, hi), tilt(0, tilt_max), angle(-180, 180), du(-150, 150), dv(-250, 250);
  testing::ViewParams v;
  v.distance_mm = dist(rng);
  v.tilt_deg = tilt(rng);
  v.tilt_axis_deg = angle(rng);
  v.yaw_deg = angle(rng);
  v.offset_u_px = centred ? 0 : du(rng);
  v.offset_v_px = centred ? 0 : dv(rng);
  return v;
}

// Per-corner errors in the order that best matches the truth (the square's symmetry).
void add_corner_errors(Stats& corner, const vision::Corners& found, const vision::Corners& truth) {
  double best = 1e18;
  int bs = 0;
  for (int s = 0; s < 4; ++s) {
    double e = 0;
    for (int i = 0; i < 4; ++i) e += (found[i] - truth[(i + s) % 4]).squaredNorm();
    if (e < best) best = e, bs = s;
  }
  for (int i = 0; i < 4; ++i) corner.add((found[i] - truth[(i + bs) % 4]).norm());
}

// Frames like a webcam's (issue 14): the true camera's tone response applied after the blur, MJPG,
// defocus; measured by a detector that knows the response or does not. 200-300 mm, tilt to 45
// degrees, read noise 2 (grey levels of light), blur 0.8 px.
void response_table(int frames) {
  using vision::Response;
  struct Row {
    const char* label;
    Response truth, configured;
    int jpeg = 0;
    double focus_mm = 0;
  };
  const std::vector<Row> rows = {
      {"linear frames, linear model", Response::linear(), Response::linear()},
      {"sRGB frames, linear model (before issue 14)", Response::srgb(), Response::linear()},
      {"sRGB frames, sRGB model", Response::srgb(), Response::srgb()},
      {"gamma 2.2 frames, gamma 2.2 model", Response::power(2.2), Response::power(2.2)},
      {"gamma 2.2 frames, sRGB model (response not calibrated)", Response::power(2.2), Response::srgb()},
      {"sRGB + JPEG 90, sRGB model", Response::srgb(), Response::srgb(), 90},
      {"sRGB + JPEG 85, sRGB model", Response::srgb(), Response::srgb(), 85},
      {"sRGB + JPEG 85 + focus at 250 mm (f/2), sRGB model", Response::srgb(), Response::srgb(), 85, 250},
  };
  fmt::print("\nCamera response: {} frames per row, 200-300 mm, tilt 0-45 degrees, read noise 2, blur 0.8 px.\n\n", frames);
  fmt::print("| frames, detector | found / in view | corner RMS px | corner p95 px | depth bias mm | depth p95 mm |\n");
  fmt::print("|---|---|---|---|---|---|\n");
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  for (const auto& row : rows) {
    auto true_camera = testing::paper_camera();
    true_camera.response = row.truth;
    auto model = testing::paper_camera();
    model.response = row.configured;
    const sim::Renderer renderer(true_camera, 8);
    const vision::Detector detector(model);
    std::mt19937 rng(2019);
    Stats corner, depth_abs;
    double depth_sum = 0;
    int found = 0, in_view = 0;
    for (int k = 0; k < frames; ++k) {
      const testing::ViewParams v = random_view(rng, 200, 300, 45, false);
      auto fx = testing::effects(2.0, 0.8, 9000 + static_cast<std::uint64_t>(k));
      fx.jpeg_quality = row.jpeg;
      fx.focus_mm = row.focus_mm;
      const auto out = renderer.render(scene, testing::view_pose(v, true_camera), fx);
      const auto& truth = out.markers[0];
      bool clear = truth.in_view;
      for (const auto& p : truth.corners_px) clear = clear && true_camera.contains(p, 8.0);
      if (!clear) continue;
      ++in_view;
      const auto r = detector.detect(out.bgr, spec);
      if (!r.found()) continue;
      ++found;
      const auto& d = r.markers[0];
      add_corner_errors(corner, d.corners_px, truth.corners_px);
      const auto est = vision::estimate_pose(d.corners_undistorted_px, spec, model, vision::PoseMethod::ippe);
      const double dz = est.translation().z() - truth.cam_T_marker.translation().z();
      depth_sum += dz;
      depth_abs.add(std::abs(dz));
    }
    fmt::print("| {} | {}/{} | {:.4f} | {:.4f} | {:+.3f} | {:.3f} |\n", row.label, found, in_view, corner.rms(), corner.p95(),
               found ? depth_sum / found : NAN, depth_abs.p95());
    std::fflush(stdout);
  }
}

}  // namespace
}  // namespace parapick

int main(int argc, char** argv) {
  using namespace parapick;
  const int frames = argc > 1 ? std::max(4, std::atoi(argv[1])) : 60;
  const auto camera = testing::paper_camera();
  const sim::Renderer renderer(camera);
  const vision::Detector detector(camera);
  vision::DetectorOptions paper_options;
  paper_options.method = vision::DetectionMethod::paper;
  const vision::Detector paper_detector(camera, paper_options);  // the paper's contour vertices
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);

  const std::vector<Condition> conditions = {
      {"200-300 mm, noise 2, blur 0.7 (target)", 200, 300, 45, 2, 0.7},
      {"200 mm, noise 2, blur 0.7 (pose target)", 200, 200, 45, 2, 0.7},
      {"200 mm, affine view (tilt 0, centred)", 200, 200, 0, 2, 0.7, true},
      {"150 mm, noise 2, blur 0.7", 150, 150, 45, 2, 0.7},
      {"400 mm, noise 2, blur 0.7", 400, 400, 45, 2, 0.7},
      {"600 mm, noise 2, blur 0.7", 600, 600, 45, 2, 0.7},
      {"200-300 mm, noise 4, blur 0.7", 200, 300, 45, 4, 0.7},
      {"200-300 mm, noise 2, blur 1.5", 200, 300, 45, 2, 1.5},
  };

  fmt::print("{} frames per row; tilt uniform in [0, max], tilt axis and yaw uniform, centre within +-150 px (u) "
             "and +-250 px (v) of the principal point unless centred.\n\n",
             frames);
  fmt::print("| condition | found / in view | corner RMS px | corner p95 px | paper pipeline (detector.method: paper) RMS px | IPPE tilt mean / p95 deg | "
             "IPPE depth mean / p95 mm | paper tilt mean / p95 deg | paper depth mean / p95 mm | SVD tilt mean deg | "
             "eq. 3 depth mean mm |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::mt19937 rng(2018);
  for (const auto& c : conditions) {
    Stats corner, plain, ippe_tilt, ippe_depth, paper_tilt, paper_depth, svd_tilt, eq3_depth;
    int found = 0;
    int in_view = 0;
    for (int k = 0; k < frames; ++k) {
      const testing::ViewParams v = random_view(rng, c.dist_lo, c.dist_hi, c.tilt_max, c.centred);
      const auto out = renderer.render(scene, testing::view_pose(v, camera), testing::effects(c.noise, c.blur, 7000 + k));
      const auto& truth = out.markers[0];
      bool clear_of_border = truth.in_view;
      for (const auto& p : truth.corners_px) clear_of_border = clear_of_border && camera.contains(p, 8.0);
      if (!clear_of_border) continue;  // partly outside the image: rightly not found, not counted
      ++in_view;
      if (const auto p = paper_detector.detect(out.bgr, spec); p.found())
        plain.add(std::sqrt(corner_error_sq(p.markers[0].corners_px, truth.corners_px) / 4));
      const auto r = detector.detect(out.bgr, spec);
      if (!r.found()) continue;
      ++found;
      const auto& d = r.markers[0];
      add_corner_errors(corner, d.corners_px, truth.corners_px);
      const auto t = matched_truth(d.corners_px, truth);
      for (auto [method, tilt_s, depth_s] : {std::tuple{vision::PoseMethod::ippe, &ippe_tilt, &ippe_depth},
                                             std::tuple{vision::PoseMethod::paper, &paper_tilt, &paper_depth},
                                             std::tuple{vision::PoseMethod::svd, &svd_tilt, static_cast<Stats*>(nullptr)}}) {
        const auto est = vision::estimate_pose(d.corners_undistorted_px, spec, camera, method);
        tilt_s->add(rad_to_deg(geometry::z_axis_angle_between(est.linear(), t.linear())));
        if (depth_s) depth_s->add(std::abs(est.translation().z() - t.translation().z()));
      }
      eq3_depth.add(std::abs(vision::depth_from_area_mm(d.corners_undistorted_px, spec, camera) - t.translation().z()));
    }
    fmt::print("| {} | {}/{} | {:.4f} | {:.4f} | {:.3f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | "
               "{:.3f} | {:.2f} |\n",
               c.label, found, in_view, corner.rms(), corner.p95(), plain.rms(), ippe_tilt.mean(), ippe_tilt.p95(),
               ippe_depth.mean(), ippe_depth.p95(), paper_tilt.mean(), paper_tilt.p95(), paper_depth.mean(),
               paper_depth.p95(), svd_tilt.mean(), eq3_depth.mean());
    std::fflush(stdout);
  }
  response_table(frames);
  return 0;
}
