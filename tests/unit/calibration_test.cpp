// Calibration against rendered truth: intrinsics from 15 chessboard views, tool_T_cam from
// simulated robot poses with corner noise, the evidence (residuals, warnings), board parsing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lib/calib/calibration.hpp"
#include "lib/geometry/hiwin_abc.hpp"
#include "tests/support/calibration_views.hpp"

namespace parapick::calib {
namespace {

using ::testing::HasSubstr;

TEST(Board, ParsesTheCommandLineForm) {
  const Chessboard b = parse_board("chessboard:9x6:25.4");
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_DOUBLE_EQ(b.square_mm, 25.4);
  for (const char* bad : {"chess:9x6:20", "chessboard:9x6", "chessboard:1x6:20",
                          "chessboard:9x6:20mm", "chessboard:9*6:20"})
    EXPECT_THROW(parse_board(bad), std::invalid_argument) << bad;
  try {
    parse_board("chessboard:9x6");
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("'chessboard:9x6' is not allowed: chessboard:COLSxROWS:SQUARE_MM"));
  }
}

TEST(Board, CornersAreFoundInTheBoardFramesOrderWhicheverWayItIsSeen) {
  const Chessboard b{9, 6, 20};
  const auto camera = testing::paper_camera();
  const sim::Renderer renderer(camera, 8);
  for (double yaw : {90.0, 270.0}) {  // the same board turned by half a turn in the image
    testing::ViewParams v;
    v.distance_mm = 350;
    v.tilt_deg = 10;
    v.yaw_deg = yaw;
    const auto world_T_board = testing::centred_board(b);
    const auto shot = renderer.render(testing::chessboard_scene(b, world_T_board),
                                      testing::view_pose(v, camera), testing::effects(2, 0.7));
    const auto corners = find_chessboard(shot.bgr, b);
    ASSERT_TRUE(corners.has_value()) << "yaw " << yaw;
    // The first corner is where the board frame's origin projects.
    const geometry::Pose cam_T_board = testing::view_pose(v, camera).inverse() * world_T_board;
    const Eigen::Vector2d origin = camera.project(cam_T_board.translation());
    EXPECT_LT((Eigen::Vector2d((*corners)[0].x, (*corners)[0].y) - origin).norm(), 0.5)
        << "yaw " << yaw;
    const geometry::Pose estimated = board_pose(*corners, b, camera);
    EXPECT_LT((estimated.translation() - cam_T_board.translation()).norm(), 0.5);
  }
}

TEST(Intrinsics, FifteenRenderedViewsRecoverTheCameraWithinTheTargets) {
  const Chessboard b{9, 6, 20};
  const auto truth = testing::paper_camera();  // distortion -0.06, 0.09
  const sim::Renderer renderer(truth, 8);
  std::vector<View> views;
  int i = 0;
  for (const auto& v : testing::calibration_views(15)) {
    const auto shot = renderer.render(testing::chessboard_scene(b, testing::centred_board(b)),
                                      testing::view_pose(v, truth),
                                      testing::effects(2, 0.7, static_cast<std::uint64_t>(++i)));
    const auto corners = find_chessboard(shot.bgr, b);
    ASSERT_TRUE(corners.has_value()) << "view " << i;
    views.push_back({"view" + std::to_string(i), *corners, {}, shot.bgr, 0.3});
  }
  const IntrinsicsResult r = calibrate_intrinsics(views, b, truth.width_px, truth.height_px);
  EXPECT_LT(std::abs(r.camera.ku / truth.ku - 1), 0.002) << r.camera.ku;
  EXPECT_LT(std::abs(r.camera.kv / truth.kv - 1), 0.002) << r.camera.kv;
  EXPECT_LT(std::abs(r.camera.u0 - truth.u0), 1.0) << r.camera.u0;
  EXPECT_LT(std::abs(r.camera.v0 - truth.v0), 1.0) << r.camera.v0;
  EXPECT_NEAR(r.camera.distortion.at(0), -0.06, 0.02);
  EXPECT_LT(r.rms_px, 0.1);
  EXPECT_EQ(r.view_rms_px.size(), 15u);
  EXPECT_GE(r.coverage, 0.75);
  EXPECT_GE(r.tilt_spread_deg, 20);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

// The tone response from the board's own edges (issue 14, item 3): ten views, noise 2, blur 0.7.
std::optional<ResponseEstimate> response_from_views(const vision::Response& truth_response,
                                                    bool jpeg = false) {
  const Chessboard b{9, 6, 20};
  auto truth = testing::paper_camera();
  truth.response = truth_response;
  const sim::Renderer renderer(truth, 8);
  std::vector<View> views;
  int i = 0;
  for (const auto& v : testing::calibration_views(10)) {
    auto fx = testing::effects(2, 0.7, static_cast<std::uint64_t>(++i) + 40);
    if (jpeg) fx.jpeg_quality = 85;
    const auto shot = renderer.render(testing::chessboard_scene(b, testing::centred_board(b)),
                                      testing::view_pose(v, truth), fx);
    const auto corners = find_chessboard(shot.bgr, b);
    if (!corners) continue;
    views.push_back({"view" + std::to_string(i), *corners, {}, shot.bgr, 0.3});
  }
  if (views.size() < 8) return std::nullopt;
  const IntrinsicsResult r = calibrate_intrinsics(views, b, truth.width_px, truth.height_px);
  if (r.response) {
    EXPECT_EQ(r.camera.response, r.response->response);
  }
  return r.response;
}

TEST(ResponseEstimate, ALinearCameraIsNamedLinear) {
  const auto e = response_from_views(vision::Response::linear());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->response, vision::Response::linear())
      << e->response.describe() << ", best gamma " << e->gamma;
  EXPECT_NEAR(e->gamma, 1.0, 0.15);
  EXPECT_GT(e->edges, 500);
}

TEST(ResponseEstimate, AnSrgbCameraIsNamedSrgbWithAndWithoutJpeg) {
  for (const bool jpeg : {false, true}) {
    const auto e = response_from_views(vision::Response::srgb(), jpeg);
    ASSERT_TRUE(e) << jpeg;
    EXPECT_EQ(e->response, vision::Response::srgb())
        << "jpeg " << jpeg << ": " << e->response.describe() << ", best gamma " << e->gamma;
    // Read as linear, the sides lay off by a visible fraction of a pixel; decoded, by almost
    // nothing.
    EXPECT_GT(std::abs(e->linear_offset_px), 0.05);
    EXPECT_LT(std::abs(e->residual_px), 0.02);
  }
}

TEST(ResponseEstimate, GammaCurvesAreMeasuredWithinPointFifteen) {
  for (const double g : {1.6, 1.8, 2.6}) {
    const auto e = response_from_views(vision::Response::power(g));
    ASSERT_TRUE(e) << g;
    EXPECT_NEAR(e->gamma, g, 0.15);
    EXPECT_EQ(e->response.kind, vision::Response::Kind::gamma)
        << g << ": " << e->response.describe();
    EXPECT_NEAR(e->response.gamma, g, 0.15);
  }
}

TEST(ResponseEstimate, ViewsWithoutImagesOrTinySquaresGiveNone) {
  EXPECT_FALSE(estimate_response({}));
  ResponseView tiny;
  tiny.image = cv::Mat(100, 100, CV_8UC1, cv::Scalar(128));
  tiny.corners = {{10, 10}, {20, 10}};
  tiny.object = {{0, 0, 0}, {20, 0, 0}};
  EXPECT_FALSE(estimate_response({tiny}));  // one edge, 10 px long
}

TEST(Intrinsics, ACharucoBoardCalibratesWithinTheTargetsToo) {
  if (!have_charuco()) GTEST_SKIP() << "this build has no OpenCV aruco module";
  const Charuco b = parse_charuco("charuco:5x7:30:22:4X4_50");
  const auto truth = testing::paper_camera();
  const sim::Renderer renderer(truth, 8);
  std::vector<View> views;
  int i = 0;
  for (auto v : testing::calibration_views(15)) {
    v.distance_mm += 60;
    const auto shot = renderer.render(testing::charuco_scene(b, testing::centred_charuco(b)),
                                      testing::view_pose(v, truth),
                                      testing::effects(2, 0.7, static_cast<std::uint64_t>(++i)));
    const auto found = find_charuco(shot.bgr, b);
    ASSERT_TRUE(found.has_value()) << "view " << i;
    views.push_back({"view" + std::to_string(i), found->corners, found->object, shot.bgr, 0.0});
  }
  const IntrinsicsResult r =
      calibrate_intrinsics(views, Chessboard{}, truth.width_px, truth.height_px);
  EXPECT_LT(std::abs(r.camera.ku / truth.ku - 1), 0.002) << r.camera.ku;
  EXPECT_LT(std::abs(r.camera.kv / truth.kv - 1), 0.002) << r.camera.kv;
  EXPECT_LT(std::abs(r.camera.u0 - truth.u0), 1.0) << r.camera.u0;
  EXPECT_LT(std::abs(r.camera.v0 - truth.v0), 1.0) << r.camera.v0;
  EXPECT_LT(r.rms_px, 0.3);
  // No response from ChArUco views (View::edge_reach): it is said, not guessed.
  EXPECT_FALSE(r.response);
  EXPECT_THAT(r.warnings, ::testing::Contains(HasSubstr("not from ChArUco views")));
}

TEST(Board, CharucoTextIsChecked) {
  if (!have_charuco()) GTEST_SKIP() << "this build has no OpenCV aruco module";
  const Charuco b = parse_charuco("charuco:5x7:30:22");
  EXPECT_EQ(b.dictionary, "4X4_50");
  EXPECT_EQ(parse_charuco("charuco:8x11:20:15:6X6_250").cols, 8);
  for (const char* bad : {"charuco:5x7:30", "charuco:5x7:30:31", "charuco:5x7:30:22:7X7_9",
                          "charuco:12x12:20:15:4X4_50"})
    EXPECT_THROW(parse_charuco(bad), std::invalid_argument) << bad;
}

TEST(Intrinsics, FewSimilarViewsAreWarnedAbout) {
  const Chessboard b{9, 6, 20};
  const auto truth = testing::paper_camera();
  const sim::Renderer renderer(truth, 4);
  std::vector<View> views;
  for (int i = 0; i < 4; ++i) {
    testing::ViewParams v;
    v.distance_mm = 400;
    v.tilt_deg = 3 + i;
    v.tilt_axis_deg = 90.0 * i;
    v.yaw_deg = 90;
    const auto shot = renderer.render(testing::chessboard_scene(b, testing::centred_board(b)),
                                      testing::view_pose(v, truth),
                                      testing::effects(2, 0.7, static_cast<std::uint64_t>(i + 1)));
    views.push_back({"v", find_chessboard(shot.bgr, b).value(), {}, shot.bgr, 0.3});
  }
  const auto r = calibrate_intrinsics(views, b, truth.width_px, truth.height_px);
  ASSERT_GE(r.warnings.size(), 3u);
  EXPECT_THAT(r.warnings[0], HasSubstr("of the image"));
  EXPECT_THAT(r.warnings[1], HasSubstr("tilt varies by only"));
  EXPECT_THAT(r.warnings[2], HasSubstr("only 4 views"));
  EXPECT_THROW(calibrate_intrinsics({views[0], views[1]}, b, 720, 1280), std::invalid_argument);
}

TEST(HandEye, TenSamplesWithHalfAPixelOfNoiseRecoverToolTCamWithinTheTargets) {
  const Chessboard b{9, 6, 20};
  const auto camera = testing::paper_camera();
  const geometry::Pose base_T_board = geometry::pose_from_xyzabc({480, -30, 0, 180, 0, 20});
  const geometry::Pose tool_T_cam =
      geometry::pose_from_xyzabc({98.5, 1.2, -111.0, 0.8, -0.6, 90.4});
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto samples = testing::hand_eye_samples(b, base_T_board, tool_T_cam, camera, 0.5, seed);
    const HandEyeResult r = calibrate_hand_eye(samples, b, camera);
    const double mm = (r.tool_T_cam.translation() - tool_T_cam.translation()).norm();
    const double deg = geometry::rad_to_deg(
        Eigen::AngleAxisd(r.tool_T_cam.rotation().transpose() * tool_T_cam.rotation()).angle());
    EXPECT_LT(mm, 0.5) << "seed " << seed << " " << r.method;
    EXPECT_LT(deg, 0.1) << "seed " << seed << " " << r.method;
    EXPECT_EQ(r.solutions.size(), 5u);
    EXPECT_EQ(r.residual_mm.size(), 10u);
    EXPECT_LT(*std::max_element(r.residual_mm.begin(), r.residual_mm.end()), 1.0);
    EXPECT_LT((r.base_T_board.translation() - base_T_board.translation()).norm(), 0.5);
  }
}

TEST(HandEye, ASymmetricBoardAndTooFewSamplesAreRefused) {
  const auto camera = testing::paper_camera();
  const Chessboard b{9, 6, 20};
  const auto samples = testing::hand_eye_samples(
      b, geometry::pose_from_xyzabc({480, 0, 0, 180, 0, 0}),
      geometry::pose_from_xyzabc({100, 0, -110, 0, 0, 90}), camera, 0.0, 1);
  EXPECT_THROW(calibrate_hand_eye({samples[0], samples[1]}, b, camera), std::invalid_argument);
  try {
    calibrate_hand_eye(samples, Chessboard{8, 6, 20}, camera);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("looks the same turned by 180 degrees"));
  }
}

}  // namespace
}  // namespace parapick::calib
