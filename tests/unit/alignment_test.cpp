// The alignment control, without images: the state machine's transitions on chosen errors, and
// the paper's laws on exactly projected corners.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "lib/control/alignment.hpp"
#include "tests/support/views.hpp"
#include "tests/support/vocabulary_checks.hpp"

namespace parapick::control {
namespace {

using geometry::deg_to_rad;
using geometry::Pose;

Observation with_errors(double e1, double e2, double e3, double e4, double e5 = 0, double e6 = 0) {
  Observation o;
  o.errors = {e1, e2, e3, e4, e5, e6};
  // A square centred on the principal point: sum u_i v_i alternating > 0, so K3 = -K.
  const auto cam = testing::paper_camera(false);
  o.corners_undistorted_px = {
      Eigen::Vector2d(cam.u0 - 100, cam.v0 - 100), Eigen::Vector2d(cam.u0 + 100, cam.v0 - 100),
      Eigen::Vector2d(cam.u0 + 100, cam.v0 + 100), Eigen::Vector2d(cam.u0 - 100, cam.v0 + 100)};
  o.cam_T_marker = o.cam_T_marker_paper = geometry::make_pose(geometry::rot_z(0.1), {10, -5, 260});
  return o;
}

AlignmentConfig paper_config() {
  AlignmentConfig c;
  c.strategy = Strategy::paper;
  return c;
}

TEST(PaperStateMachine, StartsWithTheCoarseMoveOfEquation7) {
  Alignment a(paper_config(), {0.0, 200.0}, testing::paper_camera(false));
  const Observation o = with_errors(50, 40, 10, 10);
  const Decision d = a.next(o);
  ASSERT_EQ(d.kind, Decision::Kind::move);
  EXPECT_EQ(d.state, AlignState::coarse);
  EXPECT_TRUE(
      d.cam_T_camnext.isApprox(o.cam_T_marker_paper * cam_T_goal({0.0, 200.0}).inverse(), 1e-12));
  EXPECT_EQ(a.state(), AlignState::fine_translate);
  EXPECT_EQ(a.moves_coarse(), 1);
}

TEST(PaperStateMachine, Step21TranslatesWhileOffCentre) {
  Alignment a(paper_config(), {0.0, 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  const Decision d = a.next(with_errors(8, -3, 10, 10));
  ASSERT_EQ(d.kind, Decision::Kind::move);
  EXPECT_EQ(d.state, AlignState::fine_translate);
  EXPECT_TRUE(d.cam_T_camnext.linear().isIdentity(1e-12));
  EXPECT_NEAR(d.cam_T_camnext.translation().x(), 0.2463 * 8, 1e-12);  // eq. 9, K1 = 0.2463 mm/px
  EXPECT_NEAR(d.cam_T_camnext.translation().y(), 0.2463 * -3, 1e-12);
  EXPECT_EQ(d.cam_T_camnext.translation().z(), 0.0);
}

TEST(PaperStateMachine, Step21GoesToStep22WhenCentredButTilted) {
  // The printed Step 2.1 would go to Step 3 here; the intended logic rotates (DESIGN.md).
  Alignment a(paper_config(), {0.0, 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  const Decision d = a.next(with_errors(1, -2, 5, -3));
  ASSERT_EQ(d.kind, Decision::Kind::move);
  EXPECT_EQ(d.state, AlignState::fine_rotate);
  EXPECT_EQ(a.state(), AlignState::fine_rotate);
  // K3 = -sgn(S) K with S > 0 for this square: K3 = -0.3175 deg/px, K4 = +0.3175.
  const Pose expected = geometry::make_pose(
      geometry::rot_x(deg_to_rad(-0.3175 * 5)) * geometry::rot_y(deg_to_rad(0.3175 * -3)),
      Eigen::Vector3d::Zero());
  EXPECT_TRUE(d.cam_T_camnext.isApprox(expected, 1e-12));
}

TEST(PaperStateMachine, Step22RepeatsThenReturnsTo21) {
  Alignment a(paper_config(), {0.0, 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  a.next(with_errors(1, 1, 5, 5));  // -> 2.2
  EXPECT_EQ(a.next(with_errors(1, 1, 3, 0)).state,
            AlignState::fine_rotate);                     // still tilted: 2.2 again
  const Decision back = a.next(with_errors(9, 0, 1, 1));  // level but off-centre: back to 2.1
  EXPECT_EQ(back.state, AlignState::fine_translate);
  EXPECT_EQ(a.state(), AlignState::fine_translate);
  EXPECT_EQ(a.moves_fine(), 3);
}

TEST(PaperStateMachine, Step3WhenCentredAndLevel) {
  Alignment a(paper_config(), {deg_to_rad(0), 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  const Decision d = a.next(with_errors(3.9, -3.9, 1.9, -1.9, deg_to_rad(2.0), 1.5));
  ASSERT_EQ(d.kind, Decision::Kind::aligned);
  // Step 3's correction: Rz(K5 e5) and dz = K6 e6, applied to the goal.
  const Pose expected =
      geometry::make_pose(geometry::rot_z(deg_to_rad(2.0)), {0, 0, 1.5}) * cam_T_goal({0.0, 200.0});
  EXPECT_TRUE(d.cam_T_marker.isApprox(expected, 1e-12));
  EXPECT_EQ(a.state(), AlignState::aligned);
  EXPECT_EQ(a.next(with_errors(0, 0, 0, 0)).kind, Decision::Kind::failed);  // finished is finished
}

TEST(PaperStateMachine, GivesUpAfterMaxMoves) {
  AlignmentConfig c = paper_config();
  c.max_moves = 3;
  Alignment a(c, {0.0, 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  a.next(with_errors(9, 0, 0, 0));
  a.next(with_errors(9, 0, 0, 0));
  const Decision d = a.next(with_errors(9, 0, 0, 0));
  EXPECT_EQ(d.kind, Decision::Kind::failed);
  EXPECT_NE(d.reason.find("not converged in 3 moves"), std::string::npos);
}

TEST(FastStateMachine, CoarseThenPoseCorrectionsUntilWithinTolerance) {
  AlignmentConfig c;
  Alignment a(c, {0.0, 250.0}, testing::paper_camera(false));
  Observation o = with_errors(0, 0, 0, 0);
  EXPECT_EQ(a.next(o).state, AlignState::coarse);
  o.cam_T_marker = geometry::make_pose(geometry::rot_x(deg_to_rad(0.5)), {0.3, 0, 250.2});
  const Decision d = a.next(o);
  ASSERT_EQ(d.kind, Decision::Kind::move);
  EXPECT_EQ(d.state, AlignState::fine_pose);
  EXPECT_TRUE(d.cam_T_camnext.isApprox(o.cam_T_marker * cam_T_goal({0.0, 250.0}).inverse(), 1e-12));
  o.cam_T_marker = geometry::make_pose(geometry::rot_x(deg_to_rad(0.05)), {0.03, -0.02, 250.05});
  const Decision done = a.next(o);
  ASSERT_EQ(done.kind, Decision::Kind::aligned);
  EXPECT_TRUE(done.cam_T_marker.isApprox(o.cam_T_marker, 1e-12));
  EXPECT_EQ(a.moves(), 2);
}

// The coarse move aims at the goal turned by coarse_turn_deg (the look after it then sees no side
// within a few tenths of a degree of the pixel grid); the second move turns back. Not with a
// learned correction, nor for paper.
TEST(FastStateMachine, TheCoarseMoveAimsAtTheGoalTurnedAndTheNextMoveTurnsBack) {
  const vision::AlignmentGoal g{0.0, 250.0};
  AlignmentConfig c;
  c.coarse_turn_deg = 0.75;
  Alignment a(c, g, testing::paper_camera(false));
  Observation o = with_errors(0, 0, 0, 0);
  const Decision coarse = a.next(o);
  ASSERT_EQ(coarse.kind, Decision::Kind::move);
  const Pose aim = cam_T_goal(g) *
                   geometry::make_pose(geometry::rot_z(deg_to_rad(0.75)), Eigen::Vector3d::Zero());
  EXPECT_TRUE(a.coarse_goal().isApprox(aim, 1e-12));
  EXPECT_TRUE((coarse.cam_T_camnext.inverse() * o.cam_T_marker).isApprox(aim, 1e-12));
  // Seen where it aimed: 0.75 degrees of yaw is far outside the tolerances, so it moves to the
  // goal.
  o.cam_T_marker = aim;
  const Decision back = a.next(o);
  ASSERT_EQ(back.kind, Decision::Kind::move);
  EXPECT_TRUE((back.cam_T_camnext.inverse() * o.cam_T_marker).isApprox(cam_T_goal(g), 1e-12));
  ASSERT_TRUE(a.first_residual());
  EXPECT_TRUE(a.first_residual()->isApprox(Pose::Identity(), 1e-12));  // against the aim
  // With a learned correction, or turn 0: eq. 7 as is.
  c.first_move_correction = [](const Pose&) { return std::optional<Pose>(); };
  EXPECT_TRUE(
      Alignment(c, g, testing::paper_camera(false)).coarse_goal().isApprox(cam_T_goal(g), 1e-12));
  c.first_move_correction = nullptr;
  c.coarse_turn_deg = 0.0;
  EXPECT_TRUE(
      Alignment(c, g, testing::paper_camera(false)).coarse_goal().isApprox(cam_T_goal(g), 1e-12));
}

// The marker at the goal's 250 mm, centred, tilted by `deg` about x.
Pose tilted_at_goal(double deg) {
  return geometry::make_pose(geometry::rot_x(deg_to_rad(deg)), {0.0, 0.0, 250.0});
}

// fast, after its coarse move, with a second look of `frames` frames near the tolerances.
Alignment fast_after_coarse(int frames) {
  AlignmentConfig c;
  c.frames_near_tolerance = frames;
  Alignment a(c, {0.0, 250.0}, testing::paper_camera(false));
  a.next(with_errors(0, 0, 0, 0));
  return a;
}

// A learned correction (learned_correction.hpp): the coarse move aims from the look as refined,
// at the goal itself, and is commanded times what the correction makes of that move; the
// alignment keeps what it saw, what it applied and what it commanded, to learn from.
TEST(FastStateMachine, ALearnedCorrectionRefinesTheLookAndIsAppliedToTheCoarseMove) {
  const vision::AlignmentGoal g{0.0, 250.0};
  AlignmentConfig c;
  c.coarse_turn_deg = 0.75;
  const Pose refined_by = geometry::make_pose(geometry::rot_x(deg_to_rad(0.1)), {0, 0, 0});
  const Pose l = geometry::make_pose(geometry::rot_z(deg_to_rad(0.2)), {0.3, -0.1, 0.05});
  Pose asked_for = Pose::Identity();
  c.refine_look = [&](const Pose& seen) { return Pose(seen * refined_by); };
  c.first_move_correction = [&](const Pose& move) {
    asked_for = move;
    return std::optional<Pose>(l);
  };
  Alignment a(c, g, testing::paper_camera(false));
  EXPECT_FALSE(a.applied_correction());
  EXPECT_FALSE(a.coarse_command());
  Observation o = with_errors(0, 0, 0, 0);
  const Decision coarse = a.next(o);
  ASSERT_EQ(coarse.kind, Decision::Kind::move);
  const Pose eq7 = (o.cam_T_marker * refined_by) * cam_T_goal(g).inverse();
  EXPECT_TRUE(asked_for.isApprox(eq7, 1e-12)) << "aimed from the refined look, at the goal";
  EXPECT_TRUE(coarse.cam_T_camnext.isApprox(eq7 * l, 1e-12));
  ASSERT_TRUE(a.applied_correction() && a.coarse_command() && a.first_look());
  EXPECT_TRUE(a.applied_correction()->isApprox(l, 1e-12));
  EXPECT_TRUE(a.coarse_command()->isApprox(coarse.cam_T_camnext, 1e-12));
  EXPECT_TRUE(a.first_look()->isApprox(o.cam_T_marker, 1e-12)) << "as measured, not as refined";
  // A correction that has nothing to say: eq. 7 as is, and nothing recorded as applied.
  c.first_move_correction = [](const Pose&) { return std::optional<Pose>(); };
  c.refine_look = nullptr;
  Alignment b(c, g, testing::paper_camera(false));
  const Decision plain = b.next(o);
  EXPECT_TRUE(plain.cam_T_camnext.isApprox(o.cam_T_marker * cam_T_goal(g).inverse(), 1e-12));
  EXPECT_FALSE(b.applied_correction());
}

// A residual just outside the tolerances (0.1 degrees of tilt against 0.08) is about one look's
// noise: the stop is looked at again with frames_near_tolerance frames, once, and decided on
// that average; the second look costs no move.
TEST(FastStateMachine, LooksAgainWithMoreFramesWhenJustOutsideTolerance) {
  Alignment a = fast_after_coarse(9);
  Observation o = with_errors(0, 0, 0, 0);
  o.frames = 3;
  o.cam_T_marker = tilted_at_goal(0.1);
  const Decision again = a.next(o);
  ASSERT_EQ(again.kind, Decision::Kind::look_again);
  EXPECT_EQ(again.frames, 9);
  EXPECT_EQ(a.moves(), 1);
  // The larger average shows the residual within the tolerances: aligned, in one move.
  o.frames = 9;
  o.cam_T_marker = tilted_at_goal(0.04);
  ASSERT_EQ(a.next(o).kind, Decision::Kind::aligned);
  EXPECT_EQ(a.moves(), 1);
}

TEST(FastStateMachine, SecondLookStillOutsideMovesAndAsksAgainOnlyAtTheNextStop) {
  Alignment a = fast_after_coarse(9);
  Observation o = with_errors(0, 0, 0, 0);
  o.cam_T_marker = tilted_at_goal(0.12);
  ASSERT_EQ(a.next(o).kind, Decision::Kind::look_again);
  // Short of frames (the marker lost in some): asked once per stop, so it moves now.
  o.frames = 5;
  const Decision moved = a.next(o);
  ASSERT_EQ(moved.kind, Decision::Kind::move);
  EXPECT_EQ(moved.state, AlignState::fine_pose);
  EXPECT_EQ(a.moves(), 2);
  o.frames = 3;
  EXPECT_EQ(a.next(o).kind, Decision::Kind::look_again);  // a new stop
}

TEST(FastStateMachine, FarOutsideToleranceOrWithoutTheSettingMovesAtOnce) {
  Observation o = with_errors(0, 0, 0, 0);
  Alignment far = fast_after_coarse(9);
  o.cam_T_marker = tilted_at_goal(0.5);  // 6 times the tolerance
  EXPECT_EQ(far.next(o).kind, Decision::Kind::move);
  Alignment off = fast_after_coarse(0);
  o.cam_T_marker = tilted_at_goal(0.1);
  EXPECT_EQ(off.next(o).kind, Decision::Kind::move);
  // paper never looks again, whatever the setting.
  AlignmentConfig p = paper_config();
  p.frames_near_tolerance = 9;
  Alignment paper(p, {0.0, 200.0}, testing::paper_camera(false));
  paper.next(with_errors(50, 40, 10, 10));
  EXPECT_EQ(paper.next(with_errors(4.5, 0, 0, 0)).kind, Decision::Kind::move);
}

// --- The paper's laws on exact projections -------------------------------------------------

vision::Corners project(const vision::MarkerSpec& spec, const Pose& cam_T_marker,
                        const vision::CameraModel& cam) {
  vision::Corners c;
  for (int i = 0; i < 4; ++i)
    c[i] = (cam.intrinsic_matrix() *
            (cam_T_marker * Eigen::Vector3d(spec.corners_mm[i].x(), spec.corners_mm[i].y(), 0)))
               .hnormalized();
  return c;
}

// Runs Steps 2.1/2.2 on exact corners; returns the final max(|e3|, |e4|) after `steps` moves.
// `rule_angle_rad` is the turn of the axes the K3 rule works in (the goal's, as the controller
// does; 0 for the raw image axes).
double run_fine(Pose cam_T_marker, double k_sign, int steps, int* moves_used = nullptr,
                double goal_angle_rad = 0.0, std::optional<double> rule_angle_rad = std::nullopt) {
  const double rule_angle = rule_angle_rad.value_or(goal_angle_rad);
  const auto cam = testing::paper_camera(false);
  const auto spec = testing::rectangle_spec();
  const vision::AlignmentGoal goal{goal_angle_rad, 250.0};
  PaperGains g;
  int used = 0;
  double tilt = 0;
  for (int i = 0; i < steps; ++i) {
    const auto c = project(spec, cam_T_marker, cam);
    const auto e = vision::image_errors(c, spec, cam, goal);
    tilt = std::max(std::abs(e.e3), std::abs(e.e4));
    Pose move;
    if (std::max(std::abs(e.e1), std::abs(e.e2)) > 4.0) {
      move = translate_law(e, g);
    } else if (tilt > 2.0) {
      RotationGains r = rotation_gains(c, cam, g.k_deg_per_px, rule_angle);
      r.k3 *= k_sign;
      r.k4 *= k_sign;
      move = rotate_law(e, r, rule_angle);
    } else {
      break;
    }
    ++used;
    cam_T_marker = move.inverse() * cam_T_marker;  // the camera moved by `move` in its own frame
  }
  if (moves_used) *moves_used = used;
  return tilt;
}

class K3Rule : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(K3Rule, DrivesE3AndE4ToZeroFromBothSigns) {
  const auto [yaw_deg, tilt_x_deg, tilt_y_deg] = GetParam();
  // Centred, at 250 mm, tilted; a yaw of 90 degrees flips the sign of sum(u v) and so of K3.
  const Pose start = geometry::make_pose(geometry::rot_z(deg_to_rad(yaw_deg)) *
                                             geometry::rot_x(deg_to_rad(tilt_x_deg)) *
                                             geometry::rot_y(deg_to_rad(tilt_y_deg)),
                                         {0, 0, 250});
  const auto cam = testing::paper_camera(false);
  const auto c0 = project(testing::rectangle_spec(), start, cam);
  const double s = rotation_gains(c0, cam, 1.0).k3;
  EXPECT_NE(s, 0.0);
  int moves = 0;
  EXPECT_LE(run_fine(start, +1.0, 60, &moves), 2.0)
      << "K3 = " << s << " after " << moves << " moves";
  // With the sign the other way round it does not converge: the rule is what makes it stable.
  EXPECT_GT(run_fine(start, -1.0, 60), 2.0);
}

INSTANTIATE_TEST_SUITE_P(SignsAndTilts, K3Rule,
                         ::testing::Values(std::tuple{0.0, 4.0, 0.0}, std::tuple{0.0, -4.0, 0.0},
                                           std::tuple{0.0, 0.0, 4.0}, std::tuple{0.0, 0.0, -4.0},
                                           std::tuple{90.0, 4.0, 0.0}, std::tuple{90.0, -4.0, 0.0},
                                           std::tuple{90.0, 0.0, 4.0},
                                           std::tuple{90.0, 3.0, -3.0}));

TEST(K3Rule, SignFollowsTheAlternatingSum) {
  const auto cam = testing::paper_camera(false);
  const auto spec = testing::rectangle_spec();
  const auto upright =
      project(spec, geometry::make_pose(Eigen::Matrix3d::Identity(), {0, 0, 250}), cam);
  const auto turned =
      project(spec, geometry::make_pose(geometry::rot_z(deg_to_rad(90)), {0, 0, 250}), cam);
  EXPECT_DOUBLE_EQ(rotation_gains(upright, cam, 0.3175).k3, -0.3175);  // Table 2's sign
  EXPECT_DOUBLE_EQ(rotation_gains(upright, cam, 0.3175).k4, 0.3175);
  EXPECT_DOUBLE_EQ(rotation_gains(turned, cam, 0.3175).k3, 0.3175);
  EXPECT_DOUBLE_EQ(rotation_gains(turned, cam, 0.3175).k4, -0.3175);
}

// The rule in the goal's turned axes: the same law at every goal angle. Centred at the goal's
// turn, tilted 4 degrees about four directions.
class TurnedK3Rule : public ::testing::TestWithParam<double> {};

TEST_P(TurnedK3Rule, ConvergesAtTheGoalAngleFromTiltsAboutFourAxes) {
  const double goal_deg = GetParam();
  const auto cam = testing::paper_camera(false);
  for (const double axis_deg : {0.0, 45.0, 90.0, 160.0}) {
    const Eigen::Vector3d axis(std::cos(deg_to_rad(axis_deg)), std::sin(deg_to_rad(axis_deg)), 0.0);
    const Pose start =
        geometry::make_pose(Eigen::AngleAxisd(deg_to_rad(4.0), axis).toRotationMatrix() *
                                geometry::rot_z(deg_to_rad(goal_deg)),
                            {0, 0, 250});
    const auto c0 = project(testing::rectangle_spec(), start, cam);
    const RotationGains r = rotation_gains(c0, cam, 1.0, deg_to_rad(goal_deg), 1.0);
    EXPECT_TRUE(r.decided()) << "sum " << r.sum_px2 << " margin " << r.margin_px2;
    int moves = 0;
    EXPECT_LE(run_fine(start, +1.0, 60, &moves, deg_to_rad(goal_deg)), 2.0)
        << "goal " << goal_deg << ", tilt axis " << axis_deg << ": " << moves << " moves";
    EXPECT_LE(moves, 12) << "goal " << goal_deg << ", tilt axis " << axis_deg;
  }
}

INSTANTIATE_TEST_SUITE_P(GoalAngles, TurnedK3Rule,
                         ::testing::Values(0.0, 30.0, 45.0, 60.0, 90.0, 135.0, -60.0));

TEST(TurnedK3Rule, InTheRawImageAxesARectangleAt45DegreesDoesNotConverge) {
  // What the rule did before it was turned: the sign sum of the rectangle at 45 degrees is zero
  // but for the tilt, so the sign is the tilt's, not the law's.
  const auto cam = testing::paper_camera(false);
  const Pose start = geometry::make_pose(
      geometry::rot_x(deg_to_rad(4.0)) * geometry::rot_z(deg_to_rad(45.0)), {0, 0, 250});
  EXPECT_GT(run_fine(start, +1.0, 60, nullptr, deg_to_rad(45.0), 0.0), 2.0);
  EXPECT_LE(run_fine(start, +1.0, 60, nullptr, deg_to_rad(45.0)), 2.0);
}

TEST(TurnedK3Rule, ATurnAtTheGoalAngleTurnsTheCommandAboutTheOpticalAxis) {
  // e3 alone in the turned axes is the same command as at 0 degrees, turned by the goal angle.
  vision::ImageErrors e;
  const double theta = deg_to_rad(30.0);
  e.e3 = 10.0 * std::cos(theta);
  e.e4 = 10.0 * std::sin(theta);
  const RotationGains g{-0.3, 0.3, 1.0, 0.0};
  const Pose turned = rotate_law(e, g, theta);
  // Rx(K3 e3') = Rx(-3 deg) about the turned x axis (cos, sin, 0): rotation vector -3 deg along it.
  const Eigen::Vector3d expected = -3.0 * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0.0);
  const Eigen::AngleAxisd aa(turned.linear());
  EXPECT_TRUE((geometry::rad_to_deg(aa.angle()) * aa.axis()).isApprox(expected, 1e-9));
  EXPECT_TRUE(turned.translation().isZero());
}

TEST(PaperStateMachine, AnUndecidedK3SignIsNotConvergedNotANullMove) {
  // A square seen turned 45 degrees from the goal's 0: the sign sum is zero in the goal's axes.
  const auto cam = testing::paper_camera(false);
  Alignment a(paper_config(), {0.0, 250.0}, cam);
  a.next(with_errors(50, 40, 10, 10));  // coarse
  Observation o = with_errors(1, 1, 6, 0);
  o.corners_undistorted_px = {
      Eigen::Vector2d(cam.u0, cam.v0 - 140), Eigen::Vector2d(cam.u0 + 140, cam.v0),
      Eigen::Vector2d(cam.u0, cam.v0 + 140), Eigen::Vector2d(cam.u0 - 140, cam.v0)};
  const Decision d = a.next(o);
  ASSERT_EQ(d.kind, Decision::Kind::failed);
  EXPECT_EQ(d.state, AlignState::fine_rotate);
  EXPECT_NE(d.reason.find("cannot tell the turn's sign"), std::string::npos) << d.reason;
  EXPECT_EQ(a.moves(), 1);
  EXPECT_EQ(a.state(), AlignState::failed);
}

TEST(PaperStateMachine, MovesAreCountedAsTranslationsAndRotations) {
  Alignment a(paper_config(), {0.0, 200.0}, testing::paper_camera(false));
  a.next(with_errors(50, 40, 10, 10));
  a.next(with_errors(8, 0, 0, 0));
  a.next(with_errors(1, 1, 5, 0));
  a.next(with_errors(1, 1, 4, 0));
  a.next(with_errors(6, 1, 0, 0));
  EXPECT_EQ(a.moves_coarse(), 1);
  EXPECT_EQ(a.moves_translate(), 2);
  EXPECT_EQ(a.moves_rotate(), 2);
  EXPECT_EQ(a.moves_fine(), 4);
}

TEST(TranslateLaw, DepthNormalisedGainsTurnPixelsIntoMillimetresAtTheEq3Depth) {
  const auto cam = testing::paper_camera(false);
  vision::ImageErrors e;
  e.e1 = 10;
  e.e2 = -20;
  PaperGains g;
  const Pose mm = translate_law(e, g, 300.0, &cam);
  EXPECT_NEAR(mm.translation().x(), 2.463, 1e-12);  // mm_per_px: the depth does not matter
  g.units = GainUnits::depth_normalised;
  const Pose dn = translate_law(e, g, 300.0, &cam);
  EXPECT_NEAR(dn.translation().x(), 0.2463 * 10 * 300 / cam.ku, 1e-12);
  EXPECT_NEAR(dn.translation().y(), 0.2463 * -20 * 300 / cam.kv, 1e-12);
  EXPECT_EQ(dn.translation().z(), 0.0);
  // The state machine uses Z = e6 + the goal's depth.
  AlignmentConfig c = paper_config();
  c.gains.units = GainUnits::depth_normalised;
  Alignment a(c, {0.0, 200.0}, cam);
  a.next(with_errors(50, 40, 10, 10));
  const Decision d = a.next(with_errors(8, 0, 0, 0, 0, 50));
  EXPECT_NEAR(d.cam_T_camnext.translation().x(), 0.2463 * 8 * 250 / cam.ku, 1e-12);
  // No depth from eq. 3 (a degenerate area): a named failure, not a null move.
  const Decision none = a.next(with_errors(8, 0, 0, 0, 0, -200));
  EXPECT_EQ(none.kind, Decision::Kind::failed);
  EXPECT_NE(none.reason.find("eq. 3 gives no depth"), std::string::npos) << none.reason;
  EXPECT_THROW(translate_law(e, g, 0.0, &cam), std::invalid_argument);
  EXPECT_THROW(translate_law(e, g, 300.0, nullptr), std::invalid_argument);
}

TEST(CoarseMove, BringsTheMarkerToTheGoalExactly) {
  const Pose cam_T_marker =
      geometry::make_pose(geometry::rot_x(0.3) * geometry::rot_z(-0.7), {40, -60, 470});
  const Pose goal = cam_T_goal({deg_to_rad(15), 200});
  const Pose move = coarse_move(cam_T_marker, goal);
  // After the camera moves by `move`, the marker is seen at the goal.
  EXPECT_TRUE((move.inverse() * cam_T_marker).isApprox(goal, 1e-12));
}

TEST(Residual, MeasuresLateralDepthTiltAndYaw) {
  const Pose goal = cam_T_goal({0.0, 200});
  const Pose m = geometry::make_pose(
      geometry::rot_z(deg_to_rad(3)) * geometry::rot_x(deg_to_rad(0.5)), {0.3, -0.4, 201});
  const PoseResidual r = residual(m, goal, 2 * std::numbers::pi);
  EXPECT_NEAR(r.lateral_mm, 0.5, 1e-12);
  EXPECT_NEAR(r.depth_mm, 1.0, 1e-12);
  EXPECT_NEAR(r.tilt_deg, 0.5, 1e-9);
  EXPECT_NEAR(r.yaw_deg, 3.0, 1e-3);
  EXPECT_NEAR(residual(geometry::make_pose(geometry::rot_z(deg_to_rad(93)), {0, 0, 200}), goal,
                       deg_to_rad(90))
                  .yaw_deg,
              3.0, 1e-9);
}

TEST(AlignState, EachStepIsLoggedUnderItsOwnNameAndAnUnknownNameIsNone) {
  using S = AlignState;
  testing::expect_wire_strings(kAlignStates,
                               {{S::coarse, "coarse"},
                                {S::fine_translate, "fine_translate"},
                                {S::fine_rotate, "fine_rotate"},
                                {S::fine_pose, "fine_pose"},
                                {S::aligned, "aligned"},
                                {S::failed, "failed"}},
                               align_state_from_string);
}

}  // namespace
}  // namespace parapick::control
