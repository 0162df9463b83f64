#include "lib/calib/chessboard.hpp"

#include <fmt/format.h>

#ifdef PARAPICK_HAVE_ARUCO
#include <opencv2/aruco/charuco.hpp>
#endif
#include <map>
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
    return std::invalid_argument(
        fmt::format("--board '{}' is not allowed: chessboard:COLSxROWS:SQUARE_MM, inner corners 2 "
                    "to 40 each, square 1 to 200 mm, "
                    "e.g. chessboard:9x6:20",
                    text));
  };
  if (text.rfind(prefix, 0) != 0) throw bad();
  if (std::sscanf(text.c_str() + prefix.size(), "%d%c%d%c%lf%c", &b.cols, &x, &b.rows, &colon,
                  &b.square_mm, &tail) != 5 ||
      (x != 'x' && x != 'X') || colon != ':' || b.cols < 2 || b.cols > 40 || b.rows < 2 ||
      b.rows > 40 || b.square_mm < 1 || b.square_mm > 200)
    throw bad();
  return b;
}

cv::Mat camera_matrix(const vision::CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.ku, c.gamma, c.u0, 0, c.kv, c.v0, 0, 0, 1);
}

std::optional<std::vector<cv::Point2f>> find_chessboard(const cv::Mat& bgr,
                                                        const Chessboard& board) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  const cv::Size size(board.cols, board.rows);
  if (!cv::findChessboardCorners(grey, size, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  // The refinement window: a third of the smallest spacing between neighbouring corners, so it
  // never reaches the next corner.
  double spacing = 1e9;
  for (int j = 0; j < board.rows; ++j)
    for (int i = 0; i + 1 < board.cols; ++i)
      spacing = std::min(spacing, static_cast<double>(cv::norm(corners[j * board.cols + i + 1] -
                                                               corners[j * board.cols + i])));
  const int win = std::clamp(static_cast<int>(spacing / 3), 2, 11);
  cv::cornerSubPix(grey, corners, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 60, 0.001));

  // Orientation: OpenCV may start at either end. The square outside the first corner is black.
  const auto board_pts = board.object_points();
  std::vector<cv::Point2f> planar;
  planar.reserve(board_pts.size());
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

geometry::Pose board_pose(const std::vector<cv::Point2f>& corners_px, const Chessboard& board,
                          const vision::CameraModel& camera) {
  cv::Mat rvec, tvec;
  cv::solvePnP(board.object_points(), corners_px, camera_matrix(camera), cv::Mat(camera.distortion),
               rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  geometry::Pose p = geometry::Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = r.at<double>(i, j);
    p.translation()(i) = tvec.at<double>(i);
  }
  return p;
}

namespace {

#ifdef PARAPICK_HAVE_ARUCO
const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME> kDictionaries = {
    {"4X4_50", cv::aruco::DICT_4X4_50}, {"4X4_100", cv::aruco::DICT_4X4_100},
    {"5X5_50", cv::aruco::DICT_5X5_50}, {"5X5_100", cv::aruco::DICT_5X5_100},
    {"6X6_50", cv::aruco::DICT_6X6_50}, {"6X6_250", cv::aruco::DICT_6X6_250}};

cv::Ptr<cv::aruco::CharucoBoard> make_board(const Charuco& b) {
  return cv::aruco::CharucoBoard::create(
      b.cols, b.rows, static_cast<float>(b.square_mm), static_cast<float>(b.marker_mm),
      cv::aruco::getPredefinedDictionary(kDictionaries.at(b.dictionary)));
}
#endif

}  // namespace

bool have_charuco() {
#ifdef PARAPICK_HAVE_ARUCO
  return true;
#else
  return false;
#endif
}

Charuco parse_charuco(const std::string& text) {
  const auto bad = [&](const std::string& extra = "") {
    return std::invalid_argument(fmt::format(
        "--board '{}' is not allowed: charuco:COLSxROWS:SQUARE_MM:MARKER_MM[:DICT], squares "
        "3 to 40 each, the marker smaller than the square, DICT one of 4X4_50 4X4_100 "
        "5X5_50 5X5_100 6X6_50 6X6_250, e.g. charuco:5x7:30:22:4X4_50{}",
        text, extra));
  };
  if (!have_charuco())
    throw std::invalid_argument(
        "ChArUco boards need OpenCV's contrib aruco module (Debian: libopencv-contrib-dev), which "
        "this "
        "build does not have; use a chessboard");
  Charuco b;
  const std::string prefix = "charuco:";
  if (text.rfind(prefix, 0) != 0) throw bad();
  char x = 0, c1 = 0, c2 = 0;
  int used = 0;
  if (std::sscanf(text.c_str() + prefix.size(), "%d%c%d%c%lf%c%lf%n", &b.cols, &x, &b.rows, &c1,
                  &b.square_mm, &c2, &b.marker_mm, &used) != 7 ||
      (x != 'x' && x != 'X') || c1 != ':' || c2 != ':')
    throw bad();
  const std::string rest = text.substr(prefix.size() + static_cast<std::size_t>(used));
  if (!rest.empty()) {
    if (rest[0] != ':') throw bad();
    b.dictionary = rest.substr(1);
  }
  if (b.cols < 3 || b.rows < 3 || b.cols > 40 || b.rows > 40 || b.square_mm < 2 ||
      b.square_mm > 200 || b.marker_mm <= 0 || b.marker_mm >= b.square_mm)
    throw bad();
#ifdef PARAPICK_HAVE_ARUCO
  if (!kDictionaries.count(b.dictionary)) throw bad();
  if ((b.cols * b.rows) / 2 >
      cv::aruco::getPredefinedDictionary(kDictionaries.at(b.dictionary))->bytesList.rows)
    throw bad(fmt::format(" (dictionary {} has too few markers for {}x{} squares)", b.dictionary,
                          b.cols, b.rows));
#endif
  return b;
}

std::optional<CharucoView> find_charuco(const cv::Mat& bgr, const Charuco& b) {
#ifdef PARAPICK_HAVE_ARUCO
  const auto board = make_board(b);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(grey, board->dictionary, marker_corners, marker_ids, params);
  if (marker_ids.size() < 2) return std::nullopt;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board, corners, ids);
  if (corners.size() < 6) return std::nullopt;
  CharucoView v;
  v.corners = corners;
  for (int id : ids) v.object.push_back(board->chessboardCorners[static_cast<std::size_t>(id)]);
  return v;
#else
  (void)bgr;
  (void)b;
  return std::nullopt;
#endif
}

std::vector<BoardRect> charuco_drawing(const Charuco& b) {
  std::vector<BoardRect> out;
#ifdef PARAPICK_HAVE_ARUCO
  const auto board = make_board(b);
  const double s = b.square_mm;
  // A square with a marker is white; the others black (OpenCV's layout: square (0, 0) is black).
  std::vector<bool> has_marker(static_cast<std::size_t>(b.cols * b.rows), false);
  for (const auto& m : board->objPoints) {
    const int cx = static_cast<int>((m[0].x + m[2].x) / 2 / s),
              cy = static_cast<int>((m[0].y + m[2].y) / 2 / s);
    has_marker[static_cast<std::size_t>(cy) * b.cols + cx] = true;
  }
  for (int y = 0; y < b.rows; ++y)
    for (int x = 0; x < b.cols; ++x)
      if (!has_marker[static_cast<std::size_t>(y) * b.cols + x])
        out.push_back({x * s, y * s, (x + 1) * s, (y + 1) * s, true});
  const int n = board->dictionary->markerSize;
  for (std::size_t i = 0; i < board->objPoints.size(); ++i) {
    const auto& m = board->objPoints[i];
    const double x0 = m[0].x, y0 = m[0].y, cell = (m[2].x - m[0].x) / (n + 2);
    out.push_back({x0, y0, m[2].x, m[2].y, true});  // the black field with its one-cell border
    const cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(
        board->dictionary->bytesList.rowRange(board->ids[i], board->ids[i] + 1), n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (bits.at<unsigned char>(r, c))
          out.push_back({x0 + (c + 1) * cell, y0 + (r + 1) * cell, x0 + (c + 2) * cell,
                         y0 + (r + 2) * cell, false});
  }
#else
  (void)b;
#endif
  return out;
}

}  // namespace parapick::calib
