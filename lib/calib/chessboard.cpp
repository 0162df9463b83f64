#include "lib/calib/chessboard.hpp"

#include <fmt/format.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace parapick::calib {

std::vector<cv::Point3f> Chessboard::object_points() const {
  std::vector<cv::Point3f> p;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i)
      p.emplace_back(static_cast<float>(i * square_mm), static_cast<float>(j * square_mm), 0.0f);
  return p;
}

Chessboard parse_board(const std::string& text) {
  Chessboard b;
  char x = 0, colon = 0;
  char tail = 0;
  const std::string prefix = "chessboard:";
  const auto bad = [&] {
    return std::invalid_argument(fmt::format(
        "--board '{}' is not allowed: chessboard:COLSxROWS:SQUARE_MM, inner corners 2 to 40 each, square 1 to 200 mm, "
        "e.g. chessboard:9x6:20",
        text));
  };
  if (text.rfind(prefix, 0) != 0) throw bad();
  if (std::sscanf(text.c_str() + prefix.size(), "%d%c%d%c%lf%c", &b.cols, &x, &b.rows, &colon, &b.square_mm, &tail) != 5 ||
      (x != 'x' && x != 'X') || colon != ':' || b.cols < 2 || b.cols > 40 || b.rows < 2 || b.rows > 40 || b.square_mm < 1 ||
      b.square_mm > 200)
    throw bad();
  return b;
}

cv::Mat camera_matrix(const vision::CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.ku, c.gamma, c.u0, 0, c.kv, c.v0, 0, 0, 1);
}

std::optional<std::vector<cv::Point2f>> find_chessboard(const cv::Mat& bgr, const Chessboard& board) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  const cv::Size size(board.cols, board.rows);
  if (!cv::findChessboardCorners(grey, size, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  // The refinement window: a third of the smallest spacing between neighbouring corners, so it
  // never reaches the next corner.
  double spacing = 1e9;
  for (int j = 0; j < board.rows; ++j)
    for (int i = 0; i + 1 < board.cols; ++i)
      spacing = std::min(spacing, static_cast<double>(cv::norm(corners[j * board.cols + i + 1] - corners[j * board.cols + i])));
  const int win = std::clamp(static_cast<int>(spacing / 3), 2, 11);
  cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 60, 0.001));

  // Orientation: OpenCV may start at either end. The square outside the first corner is black.
  const auto board_pts = board.object_points();
  std::vector<cv::Point2f> planar;
  for (const auto& p : board_pts) planar.emplace_back(p.x, p.y);
  auto mean_at = [&](const std::vector<cv::Point2f>& img, cv::Point2f board_xy) {
    const cv::Mat h = cv::findHomography(planar, img);
    std::vector<cv::Point2f> in{board_xy}, out;
    cv::perspectiveTransform(in, out, h);
    const cv::Point p(cvRound(out[0].x), cvRound(out[0].y));
    if (p.x < 1 || p.y < 1 || p.x >= grey.cols - 1 || p.y >= grey.rows - 1) return 128.0;
    return cv::mean(grey(cv::Rect(p.x - 1, p.y - 1, 3, 3)))[0];
  };
  const float h = static_cast<float>(board.square_mm / 2);
  const double outside_first = mean_at(corners, {-h, -h});
  const double beside_first = mean_at(corners, {h, -h});
  if (outside_first > beside_first) std::reverse(corners.begin(), corners.end());
  return corners;
}

geometry::Pose board_pose(const std::vector<cv::Point2f>& corners_px, const Chessboard& board, const vision::CameraModel& camera) {
  cv::Mat rvec, tvec;
  cv::solvePnP(board.object_points(), corners_px, camera_matrix(camera), cv::Mat(camera.distortion), rvec, tvec, false,
               cv::SOLVEPNP_ITERATIVE);
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  geometry::Pose p = geometry::Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = r.at<double>(i, j);
    p.translation()(i) = tvec.at<double>(i);
  }
  return p;
}

}  // namespace parapick::calib
