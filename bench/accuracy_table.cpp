// The corner and pose accuracy table: rendered 720 x 1280 frames of the 60 mm square over random
// views (tilt 0-45 degrees about any axis, any yaw, off-centre), detected, and compared with the
// truth. Prints a Markdown table.   build/bin/parapick_accuracy [frames_per_row]
#include <fmt/format.h>

#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
  return t.cam_T_marker *
         geometry::make_pose(geometry::rot_z(geometry::deg_to_rad(90.0 * best_shift)), {0, 0, 0});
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
testing::ViewParams random_view(std::mt19937& rng, double lo, double hi, double tilt_max,
                                bool centred) {
  std::uniform_real_distribution<double> dist(lo, hi), tilt(0, tilt_max), angle(-180, 180),
      du(-150, 150), dv(-250, 250);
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

// One row's sweep: `frames` random views at 200-300 mm, tilt 0-45 degrees, read noise 2, blur 0.8
// px (noise seeds from `noise_seed`, then `adjust`ed), rendered by `renderer` and measured as
// `spec` by `detector`, whose camera model is `model`. Views with a corner within 8 px of the
// border are not counted.
struct Sweep {
  Stats corner, depth_abs;
  double depth_sum = 0;
  int found = 0, in_view = 0;
  double depth_bias() const { return found ? depth_sum / found : NAN; }
};

Sweep sweep(const sim::Renderer& renderer, const vision::Detector& detector,
            const vision::CameraModel& model, const sim::Scene& scene,
            const vision::MarkerSpec& spec, int frames, std::uint32_t view_seed,
            std::uint64_t noise_seed, const std::function<void(sim::ImageEffects&)>& adjust) {
  const auto& true_camera = renderer.camera();
  std::mt19937 rng(view_seed);
  Sweep out;
  for (int k = 0; k < frames; ++k) {
    const testing::ViewParams v = random_view(rng, 200, 300, 45, false);
    auto fx = testing::effects(2.0, 0.8, noise_seed + static_cast<std::uint64_t>(k));
    adjust(fx);
    const auto rendered = renderer.render(scene, testing::view_pose(v, true_camera), fx);
    const auto& truth = rendered.markers[0];
    bool clear = truth.in_view;
    for (const auto& p : truth.corners_px) clear = clear && true_camera.contains(p, 8.0);
    if (!clear) continue;
    ++out.in_view;
    const auto r = detector.detect(rendered.bgr, spec);
    if (!r.found()) continue;
    ++out.found;
    const auto& d = r.markers[0];
    add_corner_errors(out.corner, d.corners_px, truth.corners_px);
    const auto est =
        vision::estimate_pose(d.corners_undistorted_px, spec, model, vision::PoseMethod::ippe);
    const double dz = est.translation().z() - truth.cam_T_marker.translation().z();
    out.depth_sum += dz;
    out.depth_abs.add(std::abs(dz));
  }
  return out;
}

// Frames like a webcam's (issue 14): the true camera's tone response applied after the blur, MJPG,
// defocus; measured by a detector that knows the response or does not. 200-300 mm, tilt to 45
// degrees, read noise 2 (grey levels of light), blur 0.8 px.
void response_table(int frames) {
  using vision::EdgeChannel;
  using vision::Response;
  struct Row {
    const char* label;
    Response truth, configured;
    EdgeChannel channel = EdgeChannel::luma;
    int jpeg = 0;
    double focus_mm = 0;
    bool yuyv = false;
  };
  constexpr auto colour = EdgeChannel::colour, luma = EdgeChannel::luma;
  const std::vector<Row> rows = {
      {"linear frames, linear model, colour", Response::linear(), Response::linear(), colour},
      {"sRGB frames, linear model, colour (before issue 14)", Response::srgb(), Response::linear(),
       colour},
      {"sRGB frames, sRGB model, colour", Response::srgb(), Response::srgb(), colour},
      {"sRGB frames, sRGB model, luma", Response::srgb(), Response::srgb(), luma},
      {"gamma 2.2 frames, gamma 2.2 model, luma", Response::power(2.2), Response::power(2.2), luma},
      {"gamma 2.2 frames, sRGB model (response not calibrated), luma", Response::power(2.2),
       Response::srgb(), luma},
      {"sRGB + JPEG 90, sRGB model, colour", Response::srgb(), Response::srgb(), colour, 90},
      {"sRGB + JPEG 90, sRGB model, luma", Response::srgb(), Response::srgb(), luma, 90},
      {"sRGB + JPEG 85, sRGB model, colour", Response::srgb(), Response::srgb(), colour, 85},
      {"sRGB + JPEG 85, sRGB model, luma", Response::srgb(), Response::srgb(), luma, 85},
      {"sRGB + JPEG 85 + focus at 250 mm (f/2), sRGB model, luma (the shipped cell)",
       Response::srgb(), Response::srgb(), luma, 85, 250},
      {"sRGB + YUYV (chroma halved across), sRGB model, colour", Response::srgb(), Response::srgb(),
       colour, 0, 0, true},
      {"sRGB + YUYV (chroma halved across), sRGB model, luma", Response::srgb(), Response::srgb(),
       luma, 0, 0, true},
  };
  fmt::print(
      "\nCamera response: {} frames per row, 200-300 mm, tilt 0-45 degrees, read noise 2, blur 0.8 "
      "px.\n\n",
      frames);
  fmt::print(
      "| frames, detector | found / in view | corner RMS px | corner p95 px | depth bias mm | "
      "depth p95 mm |\n");
  fmt::print("|---|---|---|---|---|---|\n");
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  for (const auto& row : rows) {
    auto true_camera = testing::paper_camera();
    true_camera.response = row.truth;
    auto model = testing::paper_camera();
    model.response = row.configured;
    const sim::Renderer renderer(true_camera, 8);
    vision::DetectorOptions options;
    options.edge_channel = row.channel;
    const vision::Detector detector(model, options);
    const Sweep w = sweep(renderer, detector, model, scene, spec, frames, 2019, 9000,
                          [&](sim::ImageEffects& fx) {
                            fx.jpeg_quality = row.jpeg;
                            fx.focus_mm = row.focus_mm;
                            fx.yuyv_chroma = row.yuyv;
                          });
    fmt::print("| {} | {}/{} | {:.4f} | {:.4f} | {:+.3f} | {:.3f} |\n", row.label, w.found,
               w.in_view, w.corner.rms(), w.corner.p95(), w.depth_bias(), w.depth_abs.p95());
    std::fflush(stdout);
  }
}

// Which part of MJPG moves the corners (issue 14): the frame's luma and chroma (YCrCb, as JPEG
// codes them) taken one from the compressed frame and one from the uncompressed, or the chroma
// halved and restored without any quantisation. Measured on both edge channels.
cv::Mat jpeg_round_trip(const cv::Mat& bgr, int quality) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}
cv::Mat luma_of_chroma_of(const cv::Mat& luma_from, const cv::Mat& chroma_from) {
  cv::Mat a, b, out;
  cv::cvtColor(luma_from, a, cv::COLOR_BGR2YCrCb);
  cv::cvtColor(chroma_from, b, cv::COLOR_BGR2YCrCb);
  std::vector<cv::Mat> pa, pb;
  cv::split(a, pa);
  cv::split(b, pb);
  pb[0] = pa[0];
  cv::merge(pb, out);
  cv::cvtColor(out, out, cv::COLOR_YCrCb2BGR);
  return out;
}
cv::Mat chroma_halved(const cv::Mat& bgr) {
  cv::Mat ycc, out;
  cv::cvtColor(bgr, ycc, cv::COLOR_BGR2YCrCb);
  std::vector<cv::Mat> p;
  cv::split(ycc, p);
  for (int c = 1; c < 3; ++c) {
    cv::Mat half;
    cv::resize(p[c], half, {}, 0.5, 0.5, cv::INTER_AREA);
    cv::resize(half, p[c], p[0].size(), 0, 0, cv::INTER_LINEAR);
  }
  cv::merge(p, ycc);
  cv::cvtColor(ycc, out, cv::COLOR_YCrCb2BGR);
  return out;
}

void mjpg_parts_table(int frames) {
  fmt::print(
      "\nMJPG 85 taken apart: {} frames per row, sRGB, 200-300 mm, tilt 0-45 degrees, read noise "
      "2, blur 0.8 px.\n\n",
      frames);
  fmt::print(
      "| frames | colour: corner RMS px | colour: depth bias mm | luma: corner RMS px | luma: "
      "depth bias mm |\n|---|---|---|---|---|\n");
  const auto spec = testing::square_spec();
  const auto scene = testing::single_marker_scene(spec);
  const auto camera = testing::paper_camera();  // sRGB, as configured
  const sim::Renderer renderer(camera, 8);
  vision::DetectorOptions on_colour;
  on_colour.edge_channel = vision::EdgeChannel::colour;
  const vision::Detector colour(camera, on_colour), luma(camera);
  const char* labels[] = {"uncompressed", "JPEG 85", "JPEG 85's luma, uncompressed chroma",
                          "uncompressed luma, JPEG 85's chroma",
                          "chroma halved and restored, nothing quantised"};
  for (int mode = 0; mode < 5; ++mode) {
    std::mt19937 rng(2019);
    Stats corner[2];
    double depth[2] = {0, 0};
    for (int k = 0; k < frames; ++k) {
      const testing::ViewParams v = random_view(rng, 200, 300, 45, false);
      const auto out =
          renderer.render(scene, testing::view_pose(v, camera),
                          testing::effects(2.0, 0.8, 9000 + static_cast<std::uint64_t>(k)));
      const auto& truth = out.markers[0];
      bool clear = truth.in_view;
      for (const auto& p : truth.corners_px) clear = clear && camera.contains(p, 8.0);
      if (!clear) continue;
      cv::Mat img = out.bgr;
      if (mode > 0 && mode < 4) {
        const cv::Mat j = jpeg_round_trip(img, 85);
        img = mode == 1 ? j : mode == 2 ? luma_of_chroma_of(j, img) : luma_of_chroma_of(img, j);
      } else if (mode == 4) {
        img = chroma_halved(img);
      }
      for (int c = 0; c < 2; ++c) {
        const auto r = (c == 0 ? colour : luma).detect(img, spec);
        if (!r.found()) continue;
        add_corner_errors(corner[c], r.markers[0].corners_px, truth.corners_px);
        const auto est = vision::estimate_pose(r.markers[0].corners_undistorted_px, spec, camera,
                                               vision::PoseMethod::ippe);
        depth[c] += est.translation().z() - truth.cam_T_marker.translation().z();
      }
    }
    fmt::print("| {} | {:.4f} | {:+.3f} | {:.4f} | {:+.3f} |\n", labels[mode], corner[0].rms(),
               4 * depth[0] / std::max<double>(1, corner[0].v.size()), corner[1].rms(),
               4 * depth[1] / std::max<double>(1, corner[1].v.size()));
    std::fflush(stdout);
  }
}

// Printed markers (issue 14, item 4): a band along the outline around content (lines of text and
// a code block, sim::marker_patches), on the shipped cell's frames (sRGB, MJPG 85, focus at 250
// mm), measured as the job file states them (border_mm) and as if they were solid.
void bordered_table(int frames) {
  struct Row {
    const char* label;
    vision::MarkerSpec spec;
    cv::Vec3d colour;
  };
  vision::MarkerSpec label;
  label.name = "label";
  label.corners_mm = vision::MarkerSpec::corners_from_size(50, 50, 0);
  label.appearance = vision::Appearance::dark_on_light;
  label.symmetry_deg = 90;
  label.border_mm = 5;
  vision::MarkerSpec keyed = testing::keyed_spec();
  keyed.border_mm = 5;
  keyed.key->radius_mm = 3;
  vision::MarkerSpec red = testing::square_spec(50);
  red.border_mm = 5;
  const std::vector<Row> rows = {{"black 5 mm band on a 50 mm white label", label, {45, 45, 45}},
                                 {"the same, key (a 3 mm dot) in the content", keyed, {45, 45, 45}},
                                 {"red 5 mm band on 50 mm, dark content", red, {40, 40, 200}}};
  fmt::print(
      "\nPrinted markers: {} frames per row, 200-300 mm, tilt 0-45 degrees, read noise 2, blur 0.8 "
      "px, sRGB, "
      "MJPG 85, focus at 250 mm.\n\n",
      frames);
  fmt::print(
      "| marker | measured as | found / in view | corner RMS px | corner p95 px | depth bias mm "
      "|\n");
  fmt::print("|---|---|---|---|---|---|\n");
  auto camera = testing::paper_camera();
  camera.response = vision::Response::srgb();
  const sim::Renderer renderer(camera, 8);
  const vision::Detector detector(camera);
  for (const auto& row : rows) {
    const auto scene = testing::single_marker_scene(row.spec, row.colour);
    vision::MarkerSpec solid = row.spec;
    solid.border_mm = 0;
    // A solid spec with a key would look for a light disc in a dark marker: the keyed row is
    // measured as solid without its key (symmetry 90).
    if (solid.key) {
      solid.key.reset();
      solid.symmetry_deg = 90;
    }
    for (const vision::MarkerSpec* as :
         {&row.spec, static_cast<const vision::MarkerSpec*>(&solid)}) {
      const Sweep w = sweep(renderer, detector, camera, scene, *as, frames, 2020, 11000,
                            [](sim::ImageEffects& fx) {
                              fx.jpeg_quality = 85;
                              fx.focus_mm = 250;
                            });
      fmt::print("| {} | {} | {}/{} | {:.4f} | {:.4f} | {:+.3f} |\n", row.label,
                 as->border_mm > 0 ? fmt::format("bordered (border_mm: {:g})", as->border_mm)
                                   : std::string("solid"),
                 w.found, w.in_view, w.corner.rms(), w.corner.p95(), w.depth_bias());
      std::fflush(stdout);
    }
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

  fmt::print(
      "{} frames per row; tilt uniform in [0, max], tilt axis and yaw uniform, centre within +-150 "
      "px (u) "
      "and +-250 px (v) of the principal point unless centred.\n\n",
      frames);
  fmt::print(
      "| condition | found / in view | corner RMS px | corner p95 px | paper pipeline "
      "(detector.method: paper) RMS px | IPPE tilt mean / p95 deg | "
      "IPPE depth mean / p95 mm | paper tilt mean / p95 deg | paper depth mean / p95 mm | SVD tilt "
      "mean deg | "
      "eq. 3 depth mean mm |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::mt19937 rng(2018);
  for (const auto& c : conditions) {
    Stats corner, plain, ippe_tilt, ippe_depth, paper_tilt, paper_depth, svd_tilt, eq3_depth;
    int found = 0;
    int in_view = 0;
    for (int k = 0; k < frames; ++k) {
      const testing::ViewParams v = random_view(rng, c.dist_lo, c.dist_hi, c.tilt_max, c.centred);
      const auto out = renderer.render(scene, testing::view_pose(v, camera),
                                       testing::effects(c.noise, c.blur, 7000 + k));
      const auto& truth = out.markers[0];
      bool clear_of_border = truth.in_view;
      for (const auto& p : truth.corners_px)
        clear_of_border = clear_of_border && camera.contains(p, 8.0);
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
      for (auto [method, tilt_s, depth_s] :
           {std::tuple{vision::PoseMethod::ippe, &ippe_tilt, &ippe_depth},
            std::tuple{vision::PoseMethod::paper, &paper_tilt, &paper_depth},
            std::tuple{vision::PoseMethod::svd, &svd_tilt, static_cast<Stats*>(nullptr)}}) {
        const auto est = vision::estimate_pose(d.corners_undistorted_px, spec, camera, method);
        tilt_s->add(rad_to_deg(geometry::z_axis_angle_between(est.linear(), t.linear())));
        if (depth_s) depth_s->add(std::abs(est.translation().z() - t.translation().z()));
      }
      eq3_depth.add(std::abs(vision::depth_from_area_mm(d.corners_undistorted_px, spec, camera) -
                             t.translation().z()));
    }
    fmt::print(
        "| {} | {}/{} | {:.4f} | {:.4f} | {:.3f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | {:.3f} / "
        "{:.3f} | {:.3f} / {:.3f} | "
        "{:.3f} | {:.2f} |\n",
        c.label, found, in_view, corner.rms(), corner.p95(), plain.rms(), ippe_tilt.mean(),
        ippe_tilt.p95(), ippe_depth.mean(), ippe_depth.p95(), paper_tilt.mean(), paper_tilt.p95(),
        paper_depth.mean(), paper_depth.p95(), svd_tilt.mean(), eq3_depth.mean());
    std::fflush(stdout);
  }
  response_table(frames);
  mjpg_parts_table(frames);
  bordered_table(frames);
  return 0;
}
