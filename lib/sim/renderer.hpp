// Renders what a camera sees of a Scene: an 8-bit BGR image with anti-aliased sub-pixel edges,
// lens distortion, a lighting gradient, blur and sensor noise, plus the ground truth.
//
// Anti-aliasing: a pixel whose four corners see the same thing (and holds no polygon vertex) takes
// that value; any other pixel is supersampled on a jittered n x n grid, so edges are located
// without bias to well under 0.01 px. The lens is applied by casting each sample's ray through the
// true camera's distortion, so straight edges curve as they do through a real lens.
//
// Thread-safety: a Renderer is immutable after construction (it caches the per-pixel rays of its
// camera); render() may run concurrently.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"
#include "lib/sim/scene.hpp"
#include "lib/vision/camera_model.hpp"
#include "lib/vision/marker_pose.hpp"

namespace parapick::sim {

struct MarkerTruth {
  std::string name;
  vision::Corners corners_px;  ///< raw (distorted) pixels, as the detector reports them
  geometry::Pose cam_T_marker = geometry::Pose::Identity();
  bool in_view = false;  ///< all four corners in front of the camera and inside the image
};

struct Rendered {
  cv::Mat bgr;  ///< CV_8UC3, camera size
  std::vector<MarkerTruth> markers;
};

/// The light that reaches the sensor from one camera pose: the scene through the lens, lit
/// (gradient, vignetting) and blurred (blur, defocus), in linear grey levels, before the gain and
/// everything the sensor and the encoder add. A camera that does not move between frames (the
/// arm at rest at a stop) sees the same exposure in every one of them: expose() once, develop()
/// each frame with its own noise_seed.
struct Exposure {
  cv::Mat light;  ///< CV_32FC3, camera size; never modified once made (shared between frames)
  std::vector<MarkerTruth> markers;
};

/// The defocus blur (Gaussian sigma, px) of a thin lens focused at `fx.focus_mm` for a surface
/// `depth_mm` away: a circle of confusion of diameter ku * (f / N) * |Z - Zf| / (Z (Zf - f)),
/// taken as sigma = diameter / 4, at most 30 px. 0 when fx.focus_mm is 0 or the surface is no
/// farther than the focal length.
double defocus_sigma_px(const ImageEffects& fx, double ku_px, double depth_mm);

class Renderer {
 public:
  /// `camera` is the true camera (it may differ from the one the detector is configured with).
  /// Throws std::invalid_argument for an unusable camera or samples_per_axis outside 1..32.
  explicit Renderer(vision::CameraModel camera, int samples_per_axis = 16);

  /// develop(expose(...)): one frame.
  Rendered render(const Scene& scene, const geometry::Pose& world_T_cam,
                  const ImageEffects& fx) const;
  /// Uses fx's blur, focus, lens and lighting-shape fields; ignores the rest.
  Exposure expose(const Scene& scene, const geometry::Pose& world_T_cam,
                  const ImageEffects& fx) const;
  /// One frame of an exposure: fx's gain and exposure drift, shot and read noise (both seeded by
  /// fx.noise_seed), the tone curve, JPEG or YUYV. Throws std::invalid_argument if the exposure's
  /// size is not the camera's.
  Rendered develop(const Exposure& exposure, const ImageEffects& fx) const;

  const vision::CameraModel& camera() const { return camera_; }

 private:
  vision::CameraModel camera_;
  int samples_;
  // Undistorted normalised ray (x, y) through each pixel corner: (width+1) x (height+1). Floats:
  // 1e-7 of a normalised coordinate is 1e-4 px, and the table is half the size of doubles'.
  std::vector<Eigen::Vector2f> corner_rays_;
  // Unit Gaussian noise larger than the image; each frame takes a window at a seeded offset, which
  // is far cheaper than drawing 2.7 million normals per frame. Stored as int16 in steps of
  // 1/kNoiseSteps sigma: half the memory of floats, and the same noise to 1e-3 grey levels (int8
  // was tried: its coarser noise moved the calibration tests' estimates by a quarter pixel).
  cv::Mat noise_;
  static constexpr int kNoiseMargin = 256;
  // The true camera's tone curve over 0..255 of light in steps of 1/64, interpolated: sRGB's toe
  // (slope 12.92) stays within 0.2 encoded levels before rounding. Empty for a linear response.
  static constexpr int kEncodeSteps = 64 * 255;
  std::vector<float> encode_table_;
  static constexpr double kNoiseSteps = 4096.0;
};

}  // namespace parapick::sim
