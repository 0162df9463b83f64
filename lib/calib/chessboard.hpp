// Chessboard calibration targets: the board's description, its corners found in an image with a
// consistent orientation, and its pose. Pure (OpenCV calib3d), thread-safe.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lib/geometry/pose.hpp"
#include "lib/vision/camera_model.hpp"

namespace parapick::calib {

/// A chessboard with cols x rows inner corners (as OpenCV counts them) square_mm apart. Board
/// frame: origin at the first inner corner, x along a row, y along a column, z into the board; the
/// square diagonally outside the first corner is black (lib/sim chessboard_patches draws exactly
/// this).
struct Chessboard {
  int cols = 9;
  int rows = 6;
  double square_mm = 20.0;
  /// The corners in the board frame (mm, z = 0), row by row.
  std::vector<cv::Point3f> object_points() const;
};

/// Parses "chessboard:COLSxROWS:SQUARE_MM" (e.g. chessboard:9x6:20). Throws std::invalid_argument
/// with a message naming the text and what is allowed.
Chessboard parse_board(const std::string& text);

/// A ChArUco board (OpenCV contrib's aruco): cols x rows squares (not inner corners), ArUco markers
/// of marker_mm in the white squares, from a predefined dictionary. Its inner corners are found
/// even when part of the board is out of view, which suits the image corners calibration needs.
struct Charuco {
  int cols = 5, rows = 7;
  double square_mm = 30, marker_mm = 22;
  std::string dictionary = "4X4_50";
};

/// Whether this build has OpenCV's aruco module (ChArUco support).
bool have_charuco();

/// Parses "charuco:COLSxROWS:SQUARE_MM:MARKER_MM[:DICT]" (e.g. charuco:5x7:30:22:4X4_50). Throws
/// std::invalid_argument naming the text and what is allowed, or when the build has no aruco.
Charuco parse_charuco(const std::string& text);

/// The inner corners found (raw pixels) with their board-frame positions; std::nullopt when fewer
/// than 6 are found. Board frame as OpenCV's CharucoBoard: origin at the board's outer corner.
struct CharucoView {
  std::vector<cv::Point2f> corners;
  std::vector<cv::Point3f> object;
};
std::optional<CharucoView> find_charuco(const cv::Mat& bgr, const Charuco& board);

/// The board's drawing as flat black and white rectangles in the board frame (mm), for rendering:
/// {x0, y0, x1, y1, black}. Squares first, then each marker's black field and its white cells.
struct BoardRect {
  double x0, y0, x1, y1;
  bool black;
};
std::vector<BoardRect> charuco_drawing(const Charuco& board);

/// The inner corners in raw (distorted) pixels, row by row from the board frame's origin, refined
/// to sub-pixel; std::nullopt when the whole board is not found. The 180-degree ambiguity of a
/// chessboard is resolved by the black square at the first corner.
std::optional<std::vector<cv::Point2f>> find_chessboard(const cv::Mat& bgr,
                                                        const Chessboard& board);

/// cam_T_board from corners (raw pixels) through the camera model (iterative PnP).
geometry::Pose board_pose(const std::vector<cv::Point2f>& corners_px, const Chessboard& board,
                          const vision::CameraModel& camera);

cv::Mat camera_matrix(const vision::CameraModel& camera);

}  // namespace parapick::calib
