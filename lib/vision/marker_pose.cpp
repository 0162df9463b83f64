#include "lib/vision/marker_pose.hpp"

#include <Eigen/Dense>
#include <Eigen/LU>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

namespace parapick::vision {

using geometry::Pose;

namespace {

// Hartley normalisation: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d normaliser(const Corners& pts) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : pts) c += p;
  c /= 4.0;
  double d = 0.0;
  for (const auto& p : pts) d += (p - c).norm();
  const double s = std::sqrt(2.0) / std::max(d / 4.0, 1e-12);
  Eigen::Matrix3d t;
  t << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return t;
}

}  // namespace

std::string_view to_string(PoseMethod m) {
  switch (m) {
    case PoseMethod::paper:
      return "paper";
    case PoseMethod::svd:
      return "svd";
    case PoseMethod::ippe:
      return "ippe";
  }
  return "?";
}

Eigen::Matrix3d homography_from_corners(const Corners& marker_mm, const Corners& image_px) {
  const Eigen::Matrix3d tm = normaliser(marker_mm);
  const Eigen::Matrix3d ti = normaliser(image_px);
  // With h33 = 1 the four correspondences give eight linear equations in the other eight entries.
  // After normalisation h33 cannot vanish for a view of a marker in front of the camera.
  Eigen::Matrix<double, 8, 8> a = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> rhs;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d x = tm * marker_mm[i].homogeneous();
    const Eigen::Vector3d u = ti * image_px[i].homogeneous();
    a.row(2 * i) << x.x(), x.y(), 1, 0, 0, 0, -u.x() * x.x(), -u.x() * x.y();
    a.row(2 * i + 1) << 0, 0, 0, x.x(), x.y(), 1, -u.y() * x.x(), -u.y() * x.y();
    rhs(2 * i) = u.x();
    rhs(2 * i + 1) = u.y();
  }
  const Eigen::Matrix<double, 8, 1> h = a.fullPivLu().solve(rhs);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  Eigen::Matrix3d hom = ti.inverse() * hn * tm;
  return hom / hom(2, 2);
}

double shape_residual(const Eigen::Matrix3d& homography, const Eigen::Matrix3d& intrinsic) {
  const Eigen::Matrix3d b = intrinsic.inverse() * homography;
  const Eigen::Vector3d b1 = b.col(0);
  const Eigen::Vector3d b2 = b.col(1);
  const double n1 = b1.norm();
  const double n2 = b2.norm();
  if (n1 < 1e-15 || n2 < 1e-15) return 1e9;
  return std::max(std::abs(n1 / n2 - 1.0), std::abs(b1.dot(b2) / (n1 * n2)));
}

double image_area_px2(const Corners& px) {
  double a = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& p = px[i];
    const auto& q = px[(i + 1) % 4];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2.0;
}

double reprojection_rms_px(const Corners& undistorted_px, const MarkerSpec& spec,
                           const CameraModel& camera) {
  const geometry::Pose cam_T_marker = estimate_pose(undistorted_px, spec, camera, PoseMethod::ippe);
  const Eigen::Matrix3d a = camera.intrinsic_matrix();
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p =
        a * (cam_T_marker * Eigen::Vector3d(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0.0));
    sum += (p.hnormalized() - undistorted_px[i]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

double depth_from_area_mm(const Corners& undistorted_px, const MarkerSpec& spec,
                          const CameraModel& camera) {
  const double s_uv = image_area_px2(undistorted_px);
  if (!(s_uv > 0.0)) return 0.0;
  return std::sqrt(camera.ku * camera.kv * spec.area_mm2() / s_uv);
}

Pose estimate_pose(const Corners& undistorted_px, const MarkerSpec& spec, const CameraModel& camera,
                   PoseMethod method) {
  const Eigen::Matrix3d a = camera.intrinsic_matrix();
  if (method == PoseMethod::ippe) {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (int i = 0; i < 4; ++i) {
      obj.emplace_back(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0.0);
      img.emplace_back(undistorted_px[i].x(), undistorted_px[i].y());
    }
    const cv::Matx33d k(a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1);
    cv::Vec3d rvec;
    cv::Vec3d tvec;
    cv::solvePnP(obj, img, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
    cv::solvePnPRefineLM(obj, img, k, cv::noArray(), rvec, tvec);
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    Eigen::Matrix3d re;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) re(i, j) = r(i, j);
    return geometry::make_pose(re, {tvec[0], tvec[1], tvec[2]});
  }

  const Eigen::Matrix3d h = homography_from_corners(spec.corners_mm, undistorted_px);
  const Eigen::Matrix3d b = a.inverse() * h;
  const Eigen::Vector3d b1 = b.col(0);
  const Eigen::Vector3d b2 = b.col(1);
  // Scale and sign: the paper normalises the first column; the sign makes t_z > 0 (marker in
  // front).
  double scale = method == PoseMethod::paper ? 1.0 / b1.norm() : 2.0 / (b1.norm() + b2.norm());
  if (b(2, 2) < 0) scale = -scale;
  const Eigen::Vector3d r1b = scale * b1;
  const Eigen::Vector3d r2b = scale * b2;
  const Eigen::Vector3d t = scale * b.col(2);
  Eigen::Matrix3d r;
  if (method == PoseMethod::paper) {
    const Eigen::Vector3d r3 = r1b.cross(r2b).normalized();
    const Eigen::Vector3d r1 = r2b.cross(r3).normalized();
    const Eigen::Vector3d r2 = r3.cross(r1);
    r.col(0) = r1;
    r.col(1) = r2;
    r.col(2) = r3;
  } else {
    Eigen::Matrix3d m;
    m.col(0) = r1b;
    m.col(1) = r2b;
    m.col(2) = r1b.cross(r2b);
    r = geometry::nearest_rotation(m);
  }
  return geometry::make_pose(r, t);
}

ImageErrors image_errors(const Corners& c, const MarkerSpec& spec, const CameraModel& camera,
                         const AlignmentGoal& goal) {
  ImageErrors e;
  e.e1 = (c[0].x() + c[1].x() + c[2].x() + c[3].x()) / 4.0 - camera.u0;
  e.e2 = (c[0].y() + c[1].y() + c[2].y() + c[3].y()) / 4.0 - camera.v0;
  e.e3 = c[0].x() - c[1].x() + c[2].x() - c[3].x();
  e.e4 = c[0].y() - c[1].y() + c[2].y() - c[3].y();
  e.e5 = geometry::wrap_angle(std::atan2(c[1].y() - c[0].y(), c[1].x() - c[0].x()) - goal.angle_rad,
                              spec.symmetry_rad());
  e.e6 = depth_from_area_mm(c, spec, camera) - goal.depth_mm;
  return e;
}

}  // namespace parapick::vision
