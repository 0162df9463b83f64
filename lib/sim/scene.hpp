// A simulated scene: a textured table plane and planar patches (markers and distractors) on or
// above it, all posed in one world frame. Plain data; the renderer reads it.
//
// Units: mm and radians; colours are BGR on the 0..255 scale of an 8-bit image before lighting.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"
#include "lib/vision/marker_spec.hpp"

namespace parapick::sim {

/// A flat convex polygon: a marker (named, with the spec it was made from) or a distractor.
struct Patch {
  std::string name;
  bool is_marker = false;
  geometry::Pose world_T_patch = geometry::Pose::Identity();
  std::vector<Eigen::Vector2d>
      polygon_mm;  ///< convex, in the patch's z = 0 plane, corner order as markers
  cv::Vec3d colour_bgr{40, 40, 200};
  std::optional<vision::OrientationKey> key;  ///< drawn in key_colour_bgr
  cv::Vec3d key_colour_bgr{170, 172, 168};
  int layer = 0;  ///< drawn after every lower layer; within a layer, farthest first
};

/// The table: the plane z = 0 of world_T_table, with a smooth random texture.
struct Table {
  geometry::Pose world_T_table = geometry::Pose::Identity();
  cv::Vec3d colour_bgr{168, 172, 170};
  double texture_amplitude = 0.08;  ///< relative brightness variation, 0..1
  double texture_scale_mm = 30.0;   ///< size of the coarsest texture blobs
  std::uint32_t texture_seed = 1;
  /// The texture sampled onto a grid (bake_texture): the same look, ten times cheaper to render.
  /// CV_16S, the texture value (-1..1) times kBakedTextureScale, centred on the origin: 16 bits
  /// resolve 1e-4 of a grey level at the default amplitude, at half the memory of floats.
  std::shared_ptr<const cv::Mat> baked;
  double baked_mm_per_texel =
      1.0;  ///< the finest texture detail is 3 mm across (texture_scale_mm / 9)
};

inline constexpr double kBakedTextureScale = 16384.0;

/// Samples the table's procedural texture onto a grid covering +-half_extent_mm around its origin;
/// outside it the renderer falls back to the procedural texture.
void bake_texture(Table& table, double half_extent_mm = 600.0, double mm_per_texel = 1.0);

/// What the optics and the sensor do to the light, in this order: lighting (gain, gradients,
/// vignetting) and blur in linear light, then the sensor's noise (read noise and shot noise, still
/// linear), then the true camera's response (its tone curve, Renderer's camera), 8-bit rounding
/// and, when jpeg_quality > 0, JPEG compression as an MJPG webcam's (4:2:0), or with yuyv_chroma
/// the chroma halved across as a YUYV webcam sends it (4:2:2). "Grey levels" of light are on
/// the linear 0..255 scale of vision::Response.
struct ImageEffects {
  double blur_sigma_px = 0.0;  ///< Gaussian blur, px
  double noise_sigma = 0.0;    ///< read noise: Gaussian, grey levels of light
  double shot_noise =
      0.0;  ///< shot noise: variance per grey level of light (sigma = sqrt(k * level))
  double exposure_drift =
      0.0;  ///< relative sigma of the gain from one frame to the next (seeded by noise_seed)
  int jpeg_quality = 0;      ///< 0: none; 1..100: JPEG-compressed at this quality
  bool yuyv_chroma = false;  ///< chroma averaged over pixel pairs along each row (after any JPEG)
  /// Defocus (thin lens): sharp at focus_mm (0: everywhere), blurred by the circle of confusion
  /// elsewhere, for the table's depth at the image centre; added to blur_sigma_px in quadrature.
  double focus_mm = 0.0;
  double f_number = 2.0;
  double focal_length_mm = 4.0;  ///< with the camera's ku, sets the pixel pitch
  double gain = 1.0;             ///< overall brightness factor
  double gradient_u = 0.0;       ///< brightness change from left to right edge, relative
  double gradient_v = 0.0;       ///< brightness change from top to bottom edge, relative
  double vignetting = 0.0;       ///< relative darkening at the image corners
  std::uint64_t noise_seed = 1;
};

struct Scene {
  Table table;
  std::vector<Patch> patches;
};

/// A chessboard with `cols` x `rows` inner corners `square_mm` apart, as OpenCV counts them: the
/// board frame has its origin at the first inner corner, x along a row of corners, y along a
/// column, z into the board. The square diagonally outside the first corner, at
/// (-square/2, -square/2), is black; a white margin of one square surrounds the squares.
/// Returns the white board (layer 0) and the black squares on it (layer 1).
std::vector<Patch> chessboard_patches(int cols, int rows, double square_mm,
                                      const geometry::Pose& world_T_board,
                                      const std::string& name = "chessboard");

/// Makes a marker patch from a spec: the whole parallelogram in `colour_bgr`, with the key (a
/// solid marker's) in the patch's key_colour_bgr.
Patch marker_patch(const vision::MarkerSpec& spec, const geometry::Pose& world_T_marker,
                   const cv::Vec3d& colour_bgr);

/// A marker as printed: marker_patch(), and for a bordered marker (spec.border_mm > 0) its content
/// on top, a hair nearer the camera: a plain ground of `paper_bgr` inside the band, the key there
/// as a disc of `colour_bgr`, and a label in `ink_bgr` (lines of words and a block of code
/// squares, laid out from the marker's name; clear of the places the key would be in the
/// marker's other orientations). A solid marker is the one patch; its key colour is
/// `key_colour_bgr`.
std::vector<Patch> marker_patches(const vision::MarkerSpec& spec,
                                  const geometry::Pose& world_T_marker, const cv::Vec3d& colour_bgr,
                                  const cv::Vec3d& key_colour_bgr,
                                  const cv::Vec3d& paper_bgr = {235, 235, 235},
                                  const cv::Vec3d& ink_bgr = {45, 45, 45});

}  // namespace parapick::sim
