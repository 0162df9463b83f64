// The camera's tone response, estimated from the chessboard views of a camera calibration.
//
// Why it can be: a chessboard's inner corners are saddle points, found where they are whatever the
// tone curve (it maps the two diagonals' levels monotonically, and the saddle stays put), so the
// straight side between two adjacent corners is where the black and the white square meet. In
// linear light a blurred edge's profile is a mix of its two sides whose area puts the edge exactly
// there (the detector's area rule); decoded with the wrong response the area rule puts it off to
// one side, by a fraction of the blur that grows with the error. The estimate is the response
// under which the area rule finds the sides where the corners say they are: a single gamma by
// bisection, and sRGB when it fits as well as that gamma within ±0.15.
//
// Units: pixels, 8-bit levels. Pure; thread-safe (no shared state).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "lib/vision/response.hpp"

namespace parapick::calib {

/// One view: its image and the board's corners found in it with their board-frame positions.
struct ResponseView {
  cv::Mat image;                     ///< 8-bit, grey or BGR (turned to grey)
  std::vector<cv::Point2f> corners;  ///< raw pixels
  std::vector<cv::Point3f> object;   ///< board frame, mm; the same order
  /// How far the profile reaches to each side of a square's edge, as a fraction of the square:
  /// 0.3 for a plain chessboard, less where something else is drawn near the edges (ChArUco's
  /// markers: three quarters of their white margin).
  double reach = 0.3;
};

struct ResponseEstimate {
  vision::Response response;  ///< what to configure: linear, srgb or {gamma: G}
  double gamma = 1.0;         ///< the single gamma that fits best, 1.0..3.0
  int edges = 0;              ///< edge profiles used
  /// The median edge offset (px, towards the bright side positive) the area rule leaves under
  /// the chosen response, and under the linear response: how much the estimate corrects.
  double residual_px = 0.0;
  double linear_offset_px = 0.0;
};

/// std::nullopt when the views hold fewer than 20 usable edges (squares under 16 px, profiles under
/// 3 px to each side or running out of the image, sides with under 20 levels of contrast). Throws
/// nothing.
std::optional<ResponseEstimate> estimate_response(const std::vector<ResponseView>& views);

}  // namespace parapick::calib
