// Pinhole camera with OpenCV's lens distortion model.
//
// Frames: the camera frame {c} has x along image u (right), y along image v (down), z along the
// optical axis. Pixel coordinates follow OpenCV: the centre of pixel (column i, row j) is (i, j).
// "Raw" pixels are where things appear in the camera's image, lens distortion included;
// "undistorted" pixels are where an ideal pinhole camera with the same intrinsic matrix A would
// put them. The paper's equations (homography, eq. 3, e1..e6) use undistorted pixels.
//
// Distortion coefficients follow OpenCV's order (k1, k2, p1, p2[, k3[, k4, k5, k6]]): 0, 4, 5 or
// 8 values. Thread-safe: all members are const after construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <string>
#include <vector>

#include "lib/vision/response.hpp"

namespace parapick::vision {

struct CameraModel {
  int width_px = 720;
  int height_px = 1280;
  double ku = 985.03;              ///< focal length along u, px (paper Table 1)
  double kv = 984.62;              ///< focal length along v, px
  double gamma = 0.0;              ///< skew, px
  double u0 = 378.33;              ///< principal point u, px
  double v0 = 619.76;              ///< principal point v, px
  std::vector<double> distortion;  ///< OpenCV order; empty means none
  Response response;               ///< the tone curve of the frames it delivers (default sRGB)

  /// The intrinsic matrix A of the paper (eq. 2).
  Eigen::Matrix3d intrinsic_matrix() const;

  /// Describes what is wrong with the model (sizes, focal lengths, coefficient count), one
  /// problem per entry as "key: value ...: allowed ..."; empty when the model is usable.
  std::vector<std::string> problems() const;

  /// Projects a point given in the camera frame (mm, z > 0) to raw pixels.
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam_mm) const;

  /// Normalised image coordinates (x/z, y/z) of an ideal camera to raw pixels.
  Eigen::Vector2d distort_normalised(const Eigen::Vector2d& xy) const;
  /// The same, and the 2x2 Jacobian d(raw px)/d(xy) when `jacobian` is not null.
  Eigen::Vector2d distort_normalised(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const;

  /// Raw pixels to undistorted normalised coordinates; Newton's method to 1e-10 px, so round trips
  /// with distort_normalised hold to far below 1e-6 px for any distortion a real lens has.
  Eigen::Vector2d undistort_to_normalised(const Eigen::Vector2d& raw_px) const;
  /// The same, starting Newton's method from `guess` (normalised coordinates), e.g. the solution
  /// for a neighbouring pixel: one or two iterations instead of four.
  Eigen::Vector2d undistort_to_normalised(const Eigen::Vector2d& raw_px,
                                          const Eigen::Vector2d& guess) const;

  /// Raw pixels to undistorted pixels, and back.
  Eigen::Vector2d undistort(const Eigen::Vector2d& raw_px) const;
  Eigen::Vector2d distort(const Eigen::Vector2d& undistorted_px) const;

  bool has_distortion() const;
  bool contains(const Eigen::Vector2d& raw_px, double margin_px = 0.0) const;
};

}  // namespace parapick::vision
