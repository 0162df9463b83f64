#include "lib/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace parapick::sim {

using Eigen::Vector2d;
using Eigen::Vector3d;
using geometry::Pose;

namespace {

std::uint32_t hash3(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  auto h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
           static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
           (static_cast<std::uint64_t>(seed) << 32);
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return static_cast<std::uint32_t>(h);
}

double lattice(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  return hash3(x, y, seed) * (2.0 / 4294967295.0) - 1.0;
}

// Smooth value noise in [-1, 1], unit lattice.
double value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = lattice(ix, iy, seed), b = lattice(ix + 1, iy, seed);
  const double c = lattice(ix, iy + 1, seed), d = lattice(ix + 1, iy + 1, seed);
  return (1 - sy) * ((1 - sx) * a + sx * b) + sy * ((1 - sx) * c + sx * d);
}

double procedural_texture(double x_mm, double y_mm, const Table& t) {
  const double s = t.texture_scale_mm;
  return 0.55 * value_noise(x_mm / s, y_mm / s, t.texture_seed) +
         0.30 * value_noise(x_mm / (s / 3), y_mm / (s / 3), t.texture_seed + 1) +
         0.15 * value_noise(x_mm / (s / 9), y_mm / (s / 9), t.texture_seed + 2);
}

double table_texture(double x_mm, double y_mm, const Table& t) {
  if (t.baked) {
    const cv::Mat& m = *t.baked;
    const double fx = x_mm / t.baked_mm_per_texel + (m.cols - 1) / 2.0;
    const double fy = y_mm / t.baked_mm_per_texel + (m.rows - 1) / 2.0;
    const int ix = static_cast<int>(std::floor(fx));
    const int iy = static_cast<int>(std::floor(fy));
    if (ix >= 0 && iy >= 0 && ix + 1 < m.cols && iy + 1 < m.rows) {
      const double ax = fx - ix, ay = fy - iy;
      const std::int16_t* r0 = m.ptr<std::int16_t>(iy);
      const std::int16_t* r1 = m.ptr<std::int16_t>(iy + 1);
      return ((1 - ay) * ((1 - ax) * r0[ix] + ax * r0[ix + 1]) +
              ay * ((1 - ax) * r1[ix] + ax * r1[ix + 1])) /
             kBakedTextureScale;
    }
  }
  return procedural_texture(x_mm, y_mm, t);
}

}  // namespace

void bake_texture(Table& table, double half_extent_mm, double mm_per_texel) {
  table.baked.reset();
  const int n = static_cast<int>(std::ceil(2.0 * half_extent_mm / mm_per_texel)) + 1;
  auto m = std::make_shared<cv::Mat>(n, n, CV_16S);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m->at<std::int16_t>(j, i) = static_cast<std::int16_t>(std::lround(
          kBakedTextureScale * procedural_texture((i - (n - 1) / 2.0) * mm_per_texel,
                                                  (j - (n - 1) / 2.0) * mm_per_texel, table)));
  table.baked = std::move(m);
  table.baked_mm_per_texel = mm_per_texel;
}

namespace {

// A patch seen from the camera: maps a normalised ray to the patch's label there.
struct PatchView {
  Eigen::Matrix3d patch_R_cam;
  Vector3d n_cam;  // plane normal in the camera frame
  Vector3d c_cam;  // plane origin in the camera frame
  double n_dot_c;
  std::vector<Vector2d> poly;
  std::vector<Vector2d> edge;  // poly[i+1] - poly[i]
  const Patch* patch;

  PatchView(const Patch& p, const Pose& cam_T_patch) : patch(&p) {
    patch_R_cam = cam_T_patch.linear().transpose();
    n_cam = cam_T_patch.linear().col(2);
    c_cam = cam_T_patch.translation();
    n_dot_c = n_cam.dot(c_cam);
    poly = p.polygon_mm;
    for (std::size_t i = 0; i < poly.size(); ++i)
      edge.push_back(poly[(i + 1) % poly.size()] - poly[i]);
  }

  // 0: not on the patch, 1: patch, 2: key.
  int label(double x, double y) const {
    const Vector3d d(x, y, 1.0);
    const double nd = n_cam.dot(d);
    if (std::abs(nd) < 1e-12) return 0;
    const double t = n_dot_c / nd;
    if (t <= 0) return 0;
    const Vector3d q = patch_R_cam * (t * d - c_cam);
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const double cr = edge[i].x() * (q.y() - poly[i].y()) - edge[i].y() * (q.x() - poly[i].x());
      if (cr < 0) return 0;
    }
    if (patch->key) {
      const double dx = q.x() - patch->key->centre_mm.x();
      const double dy = q.y() - patch->key->centre_mm.y();
      if (dx * dx + dy * dy < patch->key->radius_mm * patch->key->radius_mm) return 2;
    }
    return 1;
  }
};

}  // namespace

Renderer::Renderer(vision::CameraModel camera, int samples_per_axis)
    : camera_(std::move(camera)), samples_(samples_per_axis) {
  const auto problems = camera_.problems();
  if (!problems.empty()) throw std::invalid_argument("camera: " + problems.front());
  if (samples_ < 1 || samples_ > 32)
    throw std::invalid_argument("renderer: samples_per_axis must be 1..32");
  const int w = camera_.width_px + 1;
  const int h = camera_.height_px + 1;
  corner_rays_.resize(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      corner_rays_[static_cast<std::size_t>(j) * w + i] =
          camera_.undistort_to_normalised(Vector2d(i - 0.5, j - 0.5)).cast<float>();
  cv::Mat unit(camera_.height_px + kNoiseMargin, camera_.width_px + kNoiseMargin, CV_32FC3);
  cv::RNG rng(0x6e6f697365ull);
  rng.fill(unit, cv::RNG::NORMAL, 0.0, 1.0);
  unit.convertTo(noise_, CV_16SC3,
                 kNoiseSteps);  // saturates at +-32767: the normal clipped at 8 sigma
  if (camera_.response.kind != vision::Response::Kind::linear) {
    encode_table_.resize(kEncodeSteps + 2);
    for (int t = 0; t <= kEncodeSteps + 1; ++t)
      encode_table_[static_cast<std::size_t>(t)] =
          static_cast<float>(camera_.response.to_encoded(t * 255.0 / kEncodeSteps));
  }
}

double defocus_sigma_px(const ImageEffects& fx, double ku_px, double depth_mm) {
  // Nothing is imaged nearer than the focal length; far beyond the lens's reach the blur is capped
  // (30 px: more than any marker survives) so a degenerate view cannot ask for a huge kernel.
  if (fx.focus_mm <= 0 || depth_mm <= fx.focal_length_mm || fx.focus_mm <= fx.focal_length_mm)
    return 0.0;
  const double aperture_mm = fx.focal_length_mm / fx.f_number;
  const double diameter_px = ku_px * aperture_mm * std::abs(depth_mm - fx.focus_mm) /
                             (depth_mm * (fx.focus_mm - fx.focal_length_mm));
  return std::min(diameter_px / 4.0, 30.0);
}

Rendered Renderer::render(const Scene& scene, const Pose& world_T_cam,
                          const ImageEffects& fx) const {
  return develop(expose(scene, world_T_cam, fx), fx);
}

Exposure Renderer::expose(const Scene& scene, const Pose& world_T_cam,
                          const ImageEffects& fx) const {
  // The scene's colours are what the true camera would report for them: light is their decoded
  // value.
  const vision::Response& response = camera_.response;
  auto light = [&](const cv::Vec3d& c) {
    return cv::Vec3f(static_cast<float>(response.to_linear(c[0])),
                     static_cast<float>(response.to_linear(c[1])),
                     static_cast<float>(response.to_linear(c[2])));
  };
  const int width = camera_.width_px;
  const int height = camera_.height_px;
  const int gw = width + 1;
  const Pose cam_T_world = world_T_cam.inverse();
  auto ray = [&](int ci, int cj) -> Vector2d {
    return corner_rays_[static_cast<std::size_t>(cj) * gw + ci].cast<double>();
  };

  cv::Mat img(height, width, CV_32FC3);
  // The table's plane in the camera frame, n . p = n . c: a ray (x, y, 1) meets it at depth
  // (n . c) / (n . (x, y, 1)).
  const Pose cam_T_table = cam_T_world * scene.table.world_T_table;
  const Vector3d table_n = cam_T_table.linear().col(2);
  const Vector3d table_c = cam_T_table.translation();
  const double table_ndc = table_n.dot(table_c);
  // The table, sampled at pixel centres: its texture is smooth, so no anti-aliasing is needed.
  {
    const Eigen::Matrix3d table_R_cam = cam_T_table.linear().transpose();
    const cv::Vec3f tc = light(scene.table.colour_bgr);
    const cv::Vec3f beyond = light(cv::Vec3d(25, 25, 25));
    for (int j = 0; j < height; ++j) {
      auto* row = img.ptr<cv::Vec3f>(j);
      for (int i = 0; i < width; ++i) {
        const Vector2d r = 0.25 * (ray(i, j) + ray(i + 1, j) + ray(i, j + 1) + ray(i + 1, j + 1));
        const Vector3d d(r.x(), r.y(), 1.0);
        const double nd = table_n.dot(d);
        const double t = std::abs(nd) > 1e-12 ? table_ndc / nd : -1.0;
        if (t <= 0) {
          row[i] = beyond;
          continue;
        }
        const Vector3d q = table_R_cam * (t * d - table_c);
        const double f =
            1.0 + scene.table.texture_amplitude * table_texture(q.x(), q.y(), scene.table);
        row[i] = tc * static_cast<float>(f);
      }
    }
  }

  // Patches, farthest first, so nearer ones cover them.
  std::vector<std::pair<double, const Patch*>> order;
  for (const auto& p : scene.patches)
    order.emplace_back((cam_T_world * p.world_T_patch).translation().norm(), &p);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.second->layer != b.second->layer ? a.second->layer < b.second->layer
                                              : a.first > b.first;
  });

  std::vector<int> labels;
  for (const auto& [dist, patch] : order) {
    const Pose cam_T_patch = cam_T_world * patch->world_T_patch;
    const PatchView view(*patch, cam_T_patch);
    // The pixel box the patch can touch: its outline, sampled densely enough to follow the lens.
    int x0 = 0, y0 = 0, x1 = width - 1, y1 = height - 1;
    std::vector<cv::Point> vertex_pixels;
    bool all_in_front = true;
    double minx = 1e18, miny = 1e18, maxx = -1e18, maxy = -1e18;
    const auto& poly = patch->polygon_mm;
    for (std::size_t k = 0; k < poly.size() && all_in_front; ++k) {
      for (int s = 0; s < 16; ++s) {
        const Vector2d q = poly[k] + (poly[(k + 1) % poly.size()] - poly[k]) * (s / 16.0);
        const Vector3d pc = cam_T_patch * Vector3d(q.x(), q.y(), 0.0);
        if (pc.z() <= 1e-6) {
          all_in_front = false;
          break;
        }
        const Vector2d px = camera_.project(pc);
        minx = std::min(minx, px.x()), maxx = std::max(maxx, px.x());
        miny = std::min(miny, px.y()), maxy = std::max(maxy, px.y());
        if (s == 0)
          vertex_pixels.emplace_back(static_cast<int>(std::lround(px.x())),
                                     static_cast<int>(std::lround(px.y())));
      }
    }
    if (all_in_front) {
      x0 = std::max(0, static_cast<int>(std::floor(minx)) - 3);
      y0 = std::max(0, static_cast<int>(std::floor(miny)) - 3);
      x1 = std::min(width - 1, static_cast<int>(std::ceil(maxx)) + 3);
      y1 = std::min(height - 1, static_cast<int>(std::ceil(maxy)) + 3);
      if (x0 > x1 || y0 > y1) continue;
    }
    const int bw = x1 - x0 + 2;  // corners
    const int bh = y1 - y0 + 2;
    labels.assign(static_cast<std::size_t>(bw) * bh, 0);
    for (int j = 0; j < bh; ++j)
      for (int i = 0; i < bw; ++i) {
        const Vector2d r = ray(x0 + i, y0 + j);
        labels[static_cast<std::size_t>(j) * bw + i] = view.label(r.x(), r.y());
      }
    auto has_vertex = [&](int i, int j) {
      for (const auto& v : vertex_pixels)
        if (v.x == i && v.y == j) return true;
      return false;
    };
    const cv::Vec3f pc = light(patch->colour_bgr);
    const cv::Vec3f kc = light(patch->key_colour_bgr);
    const int n = samples_;
    const double inv_n = 1.0 / n;
    for (int j = y0; j <= y1; ++j) {
      auto* row = img.ptr<cv::Vec3f>(j);
      for (int i = x0; i <= x1; ++i) {
        const std::size_t li = static_cast<std::size_t>(j - y0) * bw + (i - x0);
        const int l00 = labels[li], l10 = labels[li + 1], l01 = labels[li + bw],
                  l11 = labels[li + bw + 1];
        float cover[3] = {0, 0, 0};
        if (l00 == l10 && l00 == l01 && l00 == l11 && !has_vertex(i, j)) {
          if (l00 == 0) continue;
          cover[l00] = 1.0f;
        } else {
          const Vector2d r00 = ray(i, j);
          const Vector2d r10 = ray(i + 1, j);
          const Vector2d r01 = ray(i, j + 1);
          const Vector2d r11 = ray(i + 1, j + 1);
          int counts[3] = {0, 0, 0};
          for (int b = 0; b < n; ++b)
            for (int a = 0; a < n; ++a) {
              const std::uint32_t h = hash3(i * 64 + a, j * 64 + b, 0x5eed);
              const double sx = (a + (h & 0xffff) / 65536.0) * inv_n;
              const double sy = (b + (h >> 16) / 65536.0) * inv_n;
              const Vector2d r =
                  (1 - sy) * ((1 - sx) * r00 + sx * r10) + sy * ((1 - sx) * r01 + sx * r11);
              ++counts[view.label(r.x(), r.y())];
            }
          const float total = static_cast<float>(n * n);
          for (int k = 0; k < 3; ++k) cover[k] = counts[k] / total;
        }
        row[i] = cover[0] * row[i] + cover[1] * pc + cover[2] * kc;
      }
    }
  }

  // The lighting's shape, then the optics' blur, in linear light; the gain (which drifts from frame
  // to frame) scales the blurred light in develop(): the blur is linear, so the order is
  // immaterial.
  const double half_diag2 =
      0.25 * (static_cast<double>(width) * width + static_cast<double>(height) * height);
  for (int j = 0; j < height; ++j) {
    auto* row = img.ptr<cv::Vec3f>(j);
    for (int i = 0; i < width; ++i) {
      const double du = i - width / 2.0, dv = j - height / 2.0;
      const double l = (1.0 + fx.gradient_u * (i / static_cast<double>(width) - 0.5) +
                        fx.gradient_v * (j / static_cast<double>(height) - 0.5)) *
                       (1.0 - fx.vignetting * (du * du + dv * dv) / half_diag2);
      row[i] *= static_cast<float>(l);
    }
  }
  double blur = fx.blur_sigma_px;
  if (fx.focus_mm > 0) {
    // The table's depth along the optical axis at the image centre: most of a frame is table.
    const double depth = std::abs(table_n.z()) > 1e-9 ? table_ndc / table_n.z() : 0.0;
    const double d = defocus_sigma_px(fx, camera_.ku, depth);
    blur = std::sqrt(blur * blur + d * d);
  }
  if (blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur, blur, cv::BORDER_REFLECT);

  Exposure out;
  out.light = img;
  for (const auto& p : scene.patches) {
    if (!p.is_marker) continue;
    MarkerTruth t;
    t.name = p.name;
    t.cam_T_marker = cam_T_world * p.world_T_patch;
    t.in_view = p.polygon_mm.size() == 4;
    for (std::size_t k = 0; k < 4 && k < p.polygon_mm.size(); ++k) {
      const Vector3d pc = t.cam_T_marker * Vector3d(p.polygon_mm[k].x(), p.polygon_mm[k].y(), 0.0);
      t.in_view = t.in_view && pc.z() > 1e-6;
      t.corners_px[k] = pc.z() > 1e-6 ? camera_.project(pc) : Vector2d(NAN, NAN);
      t.in_view = t.in_view && camera_.contains(t.corners_px[k]);
    }
    out.markers.push_back(t);
  }
  return out;
}

Rendered Renderer::develop(const Exposure& exposure, const ImageEffects& fx) const {
  const int width = camera_.width_px;
  const int height = camera_.height_px;
  if (exposure.light.type() != CV_32FC3 || exposure.light.cols != width ||
      exposure.light.rows != height)
    throw std::invalid_argument(
        "renderer: the exposure is not a CV_32FC3 image of the camera's size");
  double gain = fx.gain;
  if (fx.exposure_drift > 0) {
    cv::RNG drift(fx.noise_seed ^ 0x6472696674ull);
    gain *= std::max(0.05, 1.0 + fx.exposure_drift * drift.gaussian(1.0));
  }
  // Row by row, each element through the same operations as a whole image would take them
  // (OpenCV's conversions are element-wise), so the frame is the same to the bit. A frame-sized
  // float working image would be 11 MB: fresh for every frame (which ASan's allocator maps, and
  // the kernel faults in and zeroes, anew: a third of a sanitized sequencer test's time) or kept
  // by each rendering thread (11 MB more in the dry run's daemon).
  cv::RNG shot_rng(fx.noise_seed ^ 0x73686f74ull);
  const int shot_ox = shot_rng.uniform(0, kNoiseMargin);
  const int shot_oy = shot_rng.uniform(0, kNoiseMargin);
  cv::RNG read_rng(fx.noise_seed);
  const int read_ox = read_rng.uniform(0, kNoiseMargin);
  const int read_oy = read_rng.uniform(0, kNoiseMargin);
  const auto shot_k = static_cast<float>(1.0 / kNoiseSteps);
  const auto shot = static_cast<float>(fx.shot_noise);
  const auto read_k = static_cast<float>(fx.noise_sigma / kNoiseSteps);
  const std::vector<float>& table = encode_table_;  // built for every response but linear
  constexpr float kScale = kEncodeSteps / 255.0f;
  Rendered out;
  out.bgr.create(height, width, CV_8UC3);
  cv::Mat line;  // one row, CV_32FC3
  for (int j = 0; j < height; ++j) {
    exposure.light.row(j).convertTo(line, CV_32FC3, gain);
    float* v = line.ptr<float>(0);
    if (fx.shot_noise > 0) {
      // Before the read noise, so it scales with the light itself. A second window of the same
      // unit noise, its rows in reverse and offset: practically independent of the read noise's.
      const std::int16_t* q =
          noise_.ptr<std::int16_t>(camera_.height_px + kNoiseMargin - 1 - shot_oy - j) +
          3 * shot_ox;
      for (int i = 0; i < 3 * width; ++i)
        v[i] += shot_k * q[i] * std::sqrt(shot * std::max(v[i], 0.0f));
    }
    if (fx.noise_sigma > 0) {
      const std::int16_t* q = noise_.ptr<std::int16_t>(read_oy + j) + 3 * read_ox;
      for (int i = 0; i < 3 * width; ++i) v[i] += read_k * q[i];
    }
    if (!table.empty()) {
      for (int i = 0; i < 3 * width; ++i) {
        // NaN-safe: a NaN (from a degenerate pose) becomes black, as convertTo makes it on the
        // linear path.
        const float x = (v[i] > 0.0f ? std::min(v[i], 255.0f) : 0.0f) * kScale;
        const int t = static_cast<int>(x);
        const float f = x - static_cast<float>(t);
        v[i] = table[static_cast<std::size_t>(t)] +
               f * (table[static_cast<std::size_t>(t) + 1] - table[static_cast<std::size_t>(t)]);
      }
    }
    cv::Mat row = out.bgr.row(j);
    line.convertTo(row, CV_8UC3);  // rounds and saturates
  }
  if (fx.jpeg_quality > 0) {
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", out.bgr, jpeg,
                 {cv::IMWRITE_JPEG_QUALITY, std::clamp(fx.jpeg_quality, 1, 100)});
    out.bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  }
  if (fx.yuyv_chroma) {
    // YUYV: one Cb and one Cr per two pixels of a row, full-resolution luma (BT.601, as JPEG's).
    cv::Mat ycc;
    cv::cvtColor(out.bgr, ycc, cv::COLOR_BGR2YCrCb);
    for (int j = 0; j < ycc.rows; ++j) {
      auto* row = ycc.ptr<cv::Vec3b>(j);
      for (int i = 0; i + 1 < ycc.cols; i += 2)
        for (int c = 1; c < 3; ++c)
          row[i][c] = row[i + 1][c] = static_cast<uchar>((row[i][c] + row[i + 1][c] + 1) / 2);
    }
    cv::cvtColor(ycc, out.bgr, cv::COLOR_YCrCb2BGR);
  }
  out.markers = exposure.markers;
  return out;
}

}  // namespace parapick::sim
