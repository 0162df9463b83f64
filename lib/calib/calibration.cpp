#include "lib/calib/calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

namespace parapick::calib {

namespace {

double rotation_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return geometry::rad_to_deg(geometry::rotation_angle_between(a, b));
}

cv::Mat to_cv(const Eigen::Matrix3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = r(i, j);
  return m;
}
cv::Mat to_cv(const Eigen::Vector3d& t) {
  return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
}

geometry::Pose from_cv(const cv::Mat& r, const cv::Mat& t) {
  geometry::Pose p = geometry::Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = r.at<double>(i, j);
    p.translation()(i) = t.at<double>(i);
  }
  return p;
}

/// The mean of poses: positions averaged, rotations by the normalised quaternion sum.
geometry::Pose mean_pose(const std::vector<geometry::Pose>& poses) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond q0(poses.front().rotation());
  for (const auto& p : poses) {
    t += p.translation();
    Eigen::Quaterniond qi(p.rotation());
    if (qi.dot(q0) < 0) qi.coeffs() = -qi.coeffs();
    q += qi.coeffs();
  }
  geometry::Pose m = geometry::Pose::Identity();
  m.translation() = t / static_cast<double>(poses.size());
  m.linear() = Eigen::Quaterniond(q.normalized()).toRotationMatrix();
  return m;
}

/// Minimises the reprojection error of every corner of every sample over tool_T_cam and
/// base_T_board together (Levenberg-Marquardt, numeric Jacobian, 12 parameters). The closed-form
/// solvers split rotation from translation and weigh samples equally, so with pixel noise they
/// land a millimetre or more off; this is the maximum-likelihood answer under Gaussian corner
/// noise.
void refine(const std::vector<HandEyeSample>& samples, const std::vector<cv::Point3f>& object,
            const vision::CameraModel& camera, geometry::Pose& tool_T_cam,
            geometry::Pose& base_T_board) {
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  auto apply = [](const geometry::Pose& p, const Eigen::Matrix<double, 6, 1>& d) {
    geometry::Pose q = p;
    const Eigen::Vector3d w = d.head<3>();
    if (w.norm() > 0)
      q.linear() = p.rotation() * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    q.translation() += d.tail<3>();
    return q;
  };
  auto residuals = [&](const geometry::Pose& tc, const geometry::Pose& bb) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(2 * samples.size() * object.size()));
    Eigen::Index k = 0;
    for (const auto& s : samples) {
      const geometry::Pose cam_T_board = (s.base_T_tool * tc).inverse() * bb;
      for (std::size_t c = 0; c < object.size(); ++c) {
        const Eigen::Vector2d px =
            camera.project(cam_T_board * Eigen::Vector3d(object[c].x, object[c].y, object[c].z));
        r(k++) = px.x() - s.corners[c].x;
        r(k++) = px.y() - s.corners[c].y;
      }
    }
    return r;
  };
  double lambda = 1e-3;
  Eigen::VectorXd r = residuals(tool_T_cam, base_T_board);
  for (int iter = 0; iter < 50; ++iter) {
    Eigen::MatrixXd j(r.size(), 12);
    for (int p = 0; p < 12; ++p) {
      Vec12 d = Vec12::Zero();
      const double h = p % 6 < 3 ? 1e-6 : 1e-4;  // radians, mm
      d(p) = h;
      j.col(p) =
          (residuals(apply(tool_T_cam, d.head<6>()), apply(base_T_board, d.tail<6>())) - r) / h;
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Vec12 g = j.transpose() * r;
    Eigen::MatrixXd a = jtj;
    a.diagonal() *= 1 + lambda;
    const Vec12 step = -a.ldlt().solve(g);
    const geometry::Pose tc = apply(tool_T_cam, step.head<6>()),
                         bb = apply(base_T_board, step.tail<6>());
    const Eigen::VectorXd r2 = residuals(tc, bb);
    if (r2.squaredNorm() < r.squaredNorm()) {
      tool_T_cam = tc;
      base_T_board = bb;
      const bool done = r.squaredNorm() - r2.squaredNorm() < 1e-12 * r.squaredNorm();
      r = r2;
      lambda = std::max(lambda / 10, 1e-9);
      if (done) break;
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
}

}  // namespace

IntrinsicsResult calibrate_intrinsics(const std::vector<View>& views, const Chessboard& board,
                                      int width_px, int height_px) {
  if (views.size() < 3)
    throw std::invalid_argument(
        fmt::format("{} views with the board found: at least 3 are needed, 10 or more recommended",
                    views.size()));
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const auto& v : views) {
    object.push_back(v.object.empty() ? board.object_points() : v.object);
    image.push_back(v.corners);
  }
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  const cv::Size size(width_px, height_px);
  IntrinsicsResult r;
  r.rms_px = cv::calibrateCamera(
      object, image, size, k, dist, rvecs, tvecs, 0,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  r.camera.width_px = width_px;
  r.camera.height_px = height_px;
  r.camera.ku = k.at<double>(0, 0);
  r.camera.kv = k.at<double>(1, 1);
  r.camera.gamma = k.at<double>(0, 1);
  r.camera.u0 = k.at<double>(0, 2);
  r.camera.v0 = k.at<double>(1, 2);
  r.camera.distortion.assign(dist.begin<double>(), dist.end<double>());

  // Evidence: per-view residuals, coverage of the image, variety of tilt.
  std::vector<bool> cells(16, false);
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object[i], rvecs[i], tvecs[i], k, dist, projected);
    double sum = 0;
    for (std::size_t c = 0; c < projected.size(); ++c) {
      const cv::Point2f d = projected[c] - image[i][c];
      sum += d.dot(d);
      const int col = std::clamp(static_cast<int>(image[i][c].x * 4 / width_px), 0, 3);
      const int row = std::clamp(static_cast<int>(image[i][c].y * 4 / height_px), 0, 3);
      cells[row * 4 + col] = true;
    }
    r.view_rms_px.push_back(std::sqrt(sum / projected.size()));
    cv::Mat rot;
    cv::Rodrigues(rvecs[i], rot);
    normals.emplace_back(rot.at<double>(0, 2), rot.at<double>(1, 2), rot.at<double>(2, 2));
  }
  std::vector<ResponseView> shots;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (!views[i].image.empty() && views[i].edge_reach > 0)
      shots.push_back({views[i].image, image[i], object[i], views[i].edge_reach});
  r.response = estimate_response(shots);
  if (r.response) r.camera.response = r.response->response;
  r.coverage = std::count(cells.begin(), cells.end(), true) / 16.0;
  for (std::size_t a = 0; a < normals.size(); ++a)
    for (std::size_t b = a + 1; b < normals.size(); ++b)
      r.tilt_spread_deg = std::max(
          r.tilt_spread_deg,
          geometry::rad_to_deg(std::acos(std::clamp(normals[a].dot(normals[b]), -1.0, 1.0))));

  if (r.coverage < 0.75)
    r.warnings.push_back(fmt::format(
        "the corners cover {:.0f} % of the image (4 x 4 cells): add views with the board near "
        "the edges and corners, where the distortion is largest",
        100 * r.coverage));
  if (r.tilt_spread_deg < 20)
    r.warnings.push_back(fmt::format(
        "the board's tilt varies by only {:.1f} degrees between views: tilt it 20 to 40 degrees "
        "in different directions, or the focal length is poorly determined",
        r.tilt_spread_deg));
  if (views.size() < 10)
    r.warnings.push_back(fmt::format("only {} views: 10 or more are recommended", views.size()));
  for (std::size_t i = 0; i < views.size(); ++i)
    if (r.view_rms_px[i] > 3 * r.rms_px && r.view_rms_px[i] > 0.3)
      r.warnings.push_back(fmt::format(
          "view {} fits badly ({:.3f} px against {:.3f} px overall): blurred, or the board moved",
          views[i].name, r.view_rms_px[i], r.rms_px));
  if (!r.response &&
      std::any_of(views.begin(), views.end(), [](const View& v) { return !v.image.empty(); }))
    r.warnings.push_back(
        shots.empty()
            ? "the tone response is estimated from a plain chessboard only, not from ChArUco "
              "views: camera.response is left as the cell file has it"
            : "the tone response could not be estimated (fewer than 20 sides of squares with "
              "contrast, 16 px long and clear of the board's drawing for 3 px on each side): "
              "camera.response is left as the cell file has it");
  return r;
}

HandEyeResult calibrate_hand_eye(const std::vector<HandEyeSample>& samples, const Chessboard& board,
                                 const vision::CameraModel& camera) {
  if (samples.size() < 3)
    throw std::invalid_argument(
        fmt::format("{} samples: at least 3 are needed, 10 or more recommended", samples.size()));
  if ((board.cols + board.rows) % 2 == 0)
    throw std::invalid_argument(fmt::format(
        "a {}x{} board looks the same turned by 180 degrees, so its pose is ambiguous: use "
        "one with an odd number of inner corners in total, e.g. 9x6",
        board.cols, board.rows));
  std::vector<cv::Mat> r_g2b, t_g2b, r_t2c, t_t2c;
  std::vector<geometry::Pose> cam_T_board;
  for (const auto& s : samples) {
    r_g2b.push_back(to_cv(Eigen::Matrix3d(s.base_T_tool.rotation())));
    t_g2b.push_back(to_cv(Eigen::Vector3d(s.base_T_tool.translation())));
    cam_T_board.push_back(board_pose(s.corners, board, camera));
    r_t2c.push_back(to_cv(Eigen::Matrix3d(cam_T_board.back().rotation())));
    t_t2c.push_back(to_cv(Eigen::Vector3d(cam_T_board.back().translation())));
  }
  const std::pair<cv::HandEyeCalibrationMethod, const char*> methods[] = {
      {cv::CALIB_HAND_EYE_TSAI, "Tsai"},
      {cv::CALIB_HAND_EYE_PARK, "Park"},
      {cv::CALIB_HAND_EYE_HORAUD, "Horaud"},
      {cv::CALIB_HAND_EYE_ANDREFF, "Andreff"},
      {cv::CALIB_HAND_EYE_DANIILIDIS, "Daniilidis"}};
  HandEyeResult result;
  double best = 1e18;
  for (const auto& [method, name] : methods) {
    cv::Mat r, t;
    cv::calibrateHandEye(r_g2b, t_g2b, r_t2c, t_t2c, r, t, method);
    HandEyeSolution sol{name, from_cv(r, t)};
    // The score: how tightly the fixed board lands in one place through every sample.
    std::vector<geometry::Pose> boards;
    for (std::size_t i = 0; i < samples.size(); ++i)
      boards.push_back(samples[i].base_T_tool * sol.tool_T_cam * cam_T_board[i]);
    const geometry::Pose m = mean_pose(boards);
    double score = 0;
    for (const auto& b : boards) score += (b.translation() - m.translation()).squaredNorm();
    result.solutions.push_back(sol);
    if (std::isfinite(score) && score < best) {
      best = score;
      result.tool_T_cam = sol.tool_T_cam;
      result.method = name;
    }
  }
  // Refine the best closed-form answer on the pixels themselves.
  {
    std::vector<geometry::Pose> boards;
    for (std::size_t i = 0; i < samples.size(); ++i)
      boards.push_back(samples[i].base_T_tool * result.tool_T_cam * cam_T_board[i]);
    geometry::Pose base_T_board = mean_pose(boards);
    geometry::Pose tool_T_cam = result.tool_T_cam;
    refine(samples, board.object_points(), camera, tool_T_cam, base_T_board);
    result.tool_T_cam = tool_T_cam;
    result.method = "reprojection (from " + result.method + ")";
  }
  for (const auto& s : result.solutions) {
    result.disagreement_mm =
        std::max(result.disagreement_mm,
                 (s.tool_T_cam.translation() - result.tool_T_cam.translation()).norm());
    result.disagreement_deg =
        std::max(result.disagreement_deg,
                 rotation_deg(s.tool_T_cam.rotation(), result.tool_T_cam.rotation()));
  }
  std::vector<geometry::Pose> boards;
  for (std::size_t i = 0; i < samples.size(); ++i)
    boards.push_back(samples[i].base_T_tool * result.tool_T_cam * cam_T_board[i]);
  result.base_T_board = mean_pose(boards);
  for (const auto& b : boards) {
    result.residual_mm.push_back((b.translation() - result.base_T_board.translation()).norm());
    result.residual_deg.push_back(rotation_deg(b.rotation(), result.base_T_board.rotation()));
  }
  if (samples.size() < 10)
    result.warnings.push_back(
        fmt::format("only {} samples: 10 or more are recommended", samples.size()));
  if (result.disagreement_mm > 1.0 || result.disagreement_deg > 0.5)
    result.warnings.push_back(fmt::format(
        "the solvers disagree by up to {:.2f} mm and {:.2f} degrees: add samples with larger "
        "rotations about different axes",
        result.disagreement_mm, result.disagreement_deg));
  // Rotation variety: the largest angle between two samples' tool orientations.
  double spread = 0;
  for (std::size_t a = 0; a < samples.size(); ++a)
    for (std::size_t b = a + 1; b < samples.size(); ++b)
      spread = std::max(spread, rotation_deg(samples[a].base_T_tool.rotation(),
                                             samples[b].base_T_tool.rotation()));
  if (spread < 15)
    result.warnings.push_back(fmt::format(
        "the tool turns by at most {:.1f} degrees between samples: rotate it 15 to 40 degrees "
        "about different axes",
        spread));
  return result;
}

}  // namespace parapick::calib
