#include "lib/vision/camera_model.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

namespace parapick::vision {

Eigen::Matrix3d CameraModel::intrinsic_matrix() const {
  Eigen::Matrix3d a;
  a << ku, gamma, u0, 0.0, kv, v0, 0.0, 0.0, 1.0;
  return a;
}

std::vector<std::string> CameraModel::problems() const {
  std::vector<std::string> out;
  auto add = [&out](const std::string& s) { out.push_back(s); };
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (width_px < 16 || width_px > 20000)
    add("image_size_px[0]: " + std::to_string(width_px) + " is not allowed: 16 to 20000");
  if (height_px < 16 || height_px > 20000)
    add("image_size_px[1]: " + std::to_string(height_px) + " is not allowed: 16 to 20000");
  if (!(ku > 1.0 && ku < 1e6)) add("intrinsics.ku: " + num(ku) + " is not allowed: 1 to 1e6 px");
  if (!(kv > 1.0 && kv < 1e6)) add("intrinsics.kv: " + num(kv) + " is not allowed: 1 to 1e6 px");
  if (!std::isfinite(gamma) || std::abs(gamma) > 0.1 * std::abs(ku))
    add("intrinsics.gamma: " + num(gamma) + " is not allowed: |gamma| <= 0.1 * ku");
  if (!std::isfinite(u0) || u0 < 0 || u0 > width_px)
    add("intrinsics.u0: " + num(u0) + " is not allowed: inside the image, 0 to width");
  if (!std::isfinite(v0) || v0 < 0 || v0 > height_px)
    add("intrinsics.v0: " + num(v0) + " is not allowed: inside the image, 0 to height");
  const auto n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    add("distortion: " + std::to_string(n) +
        " coefficients is not allowed: 0, 4, 5 or 8 (k1 k2 p1 p2 [k3 [k4 k5 k6]])");
  for (double d : distortion)
    if (!std::isfinite(d) || std::abs(d) > 100.0) {
      add("distortion: coefficient " + num(d) + " is not allowed: finite, |k| <= 100");
      break;
    }
  if (response.kind == Response::Kind::gamma && !(response.gamma >= 1.0 && response.gamma <= 3.0))
    add("response.gamma: " + num(response.gamma) + " is not allowed: 1.0 to 3.0");
  return out;
}

bool CameraModel::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector2d CameraModel::distort_normalised(const Eigen::Vector2d& xy) const {
  return distort_normalised(xy, nullptr);
}

Eigen::Vector2d CameraModel::distort_normalised(const Eigen::Vector2d& xy,
                                                Eigen::Matrix2d* jacobian) const {
  const double x = xy.x();
  const double y = xy.y();
  double xd = x;
  double yd = y;
  Eigen::Matrix2d jd = Eigen::Matrix2d::Identity();  // d(xd, yd) / d(x, y)
  if (has_distortion()) {
    auto k = [this](std::size_t i) { return i < distortion.size() ? distortion[i] : 0.0; };
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double num = 1.0 + k(0) * r2 + k(1) * r4 + k(4) * r6;
    const double den = 1.0 + k(5) * r2 + k(6) * r4 + k(7) * r6;
    const double radial = num / den;
    xd = x * radial + 2.0 * k(2) * x * y + k(3) * (r2 + 2.0 * x * x);
    yd = y * radial + k(2) * (r2 + 2.0 * y * y) + 2.0 * k(3) * x * y;
    if (jacobian) {
      const double dnum = k(0) + 2.0 * k(1) * r2 + 3.0 * k(4) * r4;  // d num / d r2
      const double dden = k(5) + 2.0 * k(6) * r2 + 3.0 * k(7) * r4;
      const double drad = (dnum * den - num * dden) / (den * den);  // d radial / d r2
      jd(0, 0) = radial + x * drad * 2 * x + 2 * k(2) * y + k(3) * 6 * x;
      jd(0, 1) = x * drad * 2 * y + 2 * k(2) * x + k(3) * 2 * y;
      jd(1, 0) = y * drad * 2 * x + k(2) * 2 * x + 2 * k(3) * y;
      jd(1, 1) = radial + y * drad * 2 * y + k(2) * 6 * y + 2 * k(3) * x;
    }
  }
  if (jacobian) {
    Eigen::Matrix2d a;
    a << ku, gamma, 0.0, kv;
    *jacobian = a * jd;
  }
  return {ku * xd + gamma * yd + u0, kv * yd + v0};
}

Eigen::Vector2d CameraModel::undistort_to_normalised(const Eigen::Vector2d& raw_px) const {
  // Invert the intrinsic matrix exactly; the lens moves points by a few percent at most, so the
  // distorted point itself is a good start for Newton's method.
  const double yd = (raw_px.y() - v0) / kv;
  const double xd = (raw_px.x() - u0 - gamma * yd) / ku;
  return undistort_to_normalised(raw_px, Eigen::Vector2d(xd, yd));
}

Eigen::Vector2d CameraModel::undistort_to_normalised(const Eigen::Vector2d& raw_px,
                                                     const Eigen::Vector2d& guess) const {
  Eigen::Vector2d xy = guess;
  if (!has_distortion()) {
    const double y = (raw_px.y() - v0) / kv;
    return {(raw_px.x() - u0 - gamma * y) / ku, y};
  }
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix2d j;
    const Eigen::Vector2d r = distort_normalised(xy, &j) - raw_px;
    if (r.squaredNorm() < 1e-20) break;
    xy -= j.inverse() * r;
  }
  return xy;
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& raw_px) const {
  if (!has_distortion()) return raw_px;
  const Eigen::Vector2d n = undistort_to_normalised(raw_px);
  return {ku * n.x() + gamma * n.y() + u0, kv * n.y() + v0};
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& undistorted_px) const {
  if (!has_distortion()) return undistorted_px;
  const double y = (undistorted_px.y() - v0) / kv;
  const double x = (undistorted_px.x() - u0 - gamma * y) / ku;
  return distort_normalised({x, y});
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p) const {
  return distort_normalised({p.x() / p.z(), p.y() / p.z()});
}

bool CameraModel::contains(const Eigen::Vector2d& px, double margin_px) const {
  return px.x() >= -0.5 + margin_px && px.y() >= -0.5 + margin_px &&
         px.x() <= width_px - 0.5 - margin_px && px.y() <= height_px - 0.5 - margin_px;
}

}  // namespace parapick::vision
