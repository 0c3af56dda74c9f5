// Regulated pure pursuit on hand-made paths with an ideal unicycle plant (the twist
// commanded is the twist executed over the control period): convergence from an offset,
// curves within the limits, curvature and approach regulation, rotation in place, the
// goal heading, off-path detection and the progress measure.
#include "core/control/path_follower.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace sonarfleet::control {
namespace {

constexpr double kDtS = 0.05;  // 20 Hz control, the simulator's lockstep tick
constexpr double kEps = 1e-9;

kinematics::MotionLimits Limits() { return {}; }  // 0.5 m/s, 2 rad/s, 1 m/s^2, 4 rad/s^2 (default robot)

std::vector<geometry::Pose2> Straight(double x0, double x1, double step = 0.25) {
  std::vector<geometry::Pose2> path;
  for (double x = x0; x <= x1 + 1e-9; x += step) path.emplace_back(x, 0.0, 0.0);
  return path;
}

// Counter-clockwise arc of the circle of radius r centred at (0, r), from the origin,
// as a polyline with 2.5 deg steps (chord sag r (1 - cos 1.25 deg) = 0.24 mm per m of r).
std::vector<geometry::Pose2> Arc(double r, double angle_rad) {
  std::vector<geometry::Pose2> path;
  const int n = static_cast<int>(std::ceil(angle_rad / (2.5 * M_PI / 180.0)));
  for (int i = 0; i <= n; ++i) {
    const double a = angle_rad * i / n;
    path.emplace_back(r * std::sin(a), r * (1.0 - std::cos(a)), a);
  }
  return path;
}

struct Trace {
  std::vector<geometry::Pose2> poses;
  std::vector<FollowResult> results;
};

// Drives the ideal plant until arrival (or max_s) and records every step.
Trace Drive(PathFollower& follower, geometry::Pose2 pose, double max_s, kinematics::Twist current = {}) {
  Trace t;
  for (int k = 0; k < static_cast<int>(max_s / kDtS); ++k) {
    const FollowResult r = follower.Compute(pose, current, kDtS);
    t.poses.push_back(pose);
    t.results.push_back(r);
    current = r.twist;
    pose = kinematics::IntegrateArc(pose, current.v_mps * kDtS, current.omega_radps * kDtS);
    if (r.status == FollowStatus::kArrived && std::abs(current.v_mps) < kEps &&
        std::abs(current.omega_radps) < kEps)
      break;
  }
  t.poses.push_back(pose);
  return t;
}

void ExpectWithinLimits(const Trace& t, const kinematics::MotionLimits& l) {
  kinematics::Twist prev;
  for (const FollowResult& r : t.results) {
    EXPECT_LE(std::abs(r.twist.v_mps), l.max_v_mps + kEps);
    EXPECT_LE(std::abs(r.twist.omega_radps), l.max_omega_radps + kEps);
    EXPECT_LE(std::abs(r.twist.v_mps - prev.v_mps), l.max_accel_mps2 * kDtS + kEps);
    EXPECT_LE(std::abs(r.twist.omega_radps - prev.omega_radps), l.max_alpha_radps2 * kDtS + kEps);
    prev = r.twist;
  }
}

// After arrival the robot brakes from at most min_approach_v: it may roll on by the
// travel of one period plus the braking distance v^2 / (2 a).
double ArrivalSlackM(const PathFollowerOptions& o, const kinematics::MotionLimits& l) {
  const double v = o.min_approach_v_mps;
  return v * kDtS + v * v / (2.0 * l.max_accel_mps2);
}

TEST(PathFollowerTest, StraightPathFromAnOffsetStartConvergesAndArrives) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath(Straight(0.0, 6.0)));
  const Trace t = Drive(f, {0.0, 0.4, 0.0}, 40.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  ExpectWithinLimits(t, Limits());
  double overshoot_m = 0.0;
  for (size_t k = 0; k < t.poses.size(); ++k) {
    overshoot_m = std::max(overshoot_m, -t.poses[k].y);
    // Pure pursuit closes a lateral offset on a length scale of the lookahead (<= 0.9 m):
    // by 3 lookaheads past the start it is within 2 cm and stays there.
    if (t.poses[k].x > 3.0 * o.max_lookahead_m) {
      EXPECT_LT(std::abs(t.poses[k].y), 0.02) << "x " << t.poses[k].x;
    }
  }
  // Linearised, pure pursuit is a second-order system with damping 1/sqrt(2) whatever the
  // lookahead (y'' + (2 v / L) y' + (2 v^2 / L^2) y = 0): 4.3 % overshoot from a parallel
  // start; the steeper approach after turning in place allows up to 10 %.
  EXPECT_LT(overshoot_m, 0.1 * 0.4);
  const geometry::Pose2& end = t.poses.back();
  EXPECT_LE(std::hypot(end.x - 6.0, end.y), o.xy_goal_tolerance_m + ArrivalSlackM(o, Limits()));
}

TEST(PathFollowerTest, CurveIsFollowedWithinTheLimitsAndWithoutSteadyStateError) {
  // Radius 1.5 m > regulated_min_radius: no curvature regulation, v = cruise.
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath(Arc(1.5, M_PI)));
  const Trace t = Drive(f, {0.0, 0.0, 0.0}, 40.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  ExpectWithinLimits(t, Limits());
  // On a circle the pursuit arc through the robot and a carrot on the circle is the
  // circle itself (zero steady-state error); what remains is the ramp-up (omega lags v
  // by at most a few periods) and the polyline's chord sag, both well under 2 cm.
  for (size_t k = 0; k < t.poses.size(); ++k) {
    const double radial_error_m = std::abs(std::hypot(t.poses[k].x, t.poses[k].y - 1.5) - 1.5);
    EXPECT_LT(radial_error_m, 0.02) << "step " << k;
  }
  // Cruise speed is reached on this curve (no regulation binds).
  double v_max = 0.0;
  for (const auto& r : t.results) v_max = std::max(v_max, r.twist.v_mps);
  EXPECT_NEAR(v_max, o.desired_v_mps, 1e-9);
}

TEST(PathFollowerTest, TightCurveIsSlowedByCurvatureRegulation) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  const double r = 0.45;  // half the regulation radius: v should be about half the cruise speed
  ASSERT_TRUE(f.SetPath(Arc(r, 1.5 * M_PI)));
  const Trace t = Drive(f, {0.0, 0.0, 0.0}, 60.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  ExpectWithinLimits(t, Limits());
  // Halfway round the robot is on the circle: curvature ~ 1 / r, so RPP gives
  // v = cruise * r / r_min (the pursuit arc's radius differs from r by the lookahead's
  // chord effect only, a few per cent).
  const size_t mid = t.results.size() / 2;
  const double expected = o.desired_v_mps * r / o.regulated_min_radius_m;
  EXPECT_NEAR(t.results[mid].twist.v_mps, expected, 0.1 * expected);
  for (size_t k = 0; k < t.poses.size(); ++k)
    EXPECT_LT(std::abs(std::hypot(t.poses[k].x, t.poses[k].y - r) - r), 0.03) << "step " << k;
}

TEST(PathFollowerTest, LimitsHoldOnAZigZagWithSharpCornersFromAMovingStart) {
  PathFollowerOptions o;
  o.desired_v_mps = 1.0;  // asks for more than the robot can do: clamped to max_v
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath({{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {4, 0, 0}, {4, 3, 0}}));
  const Trace t = Drive(f, {0.0, -0.1, 0.0}, 80.0, {0.5, -2.0});
  // The first step starts from (0.5, -2.0): limits apply from there on.
  kinematics::Twist prev{0.5, -2.0};
  for (const FollowResult& r : t.results) {
    EXPECT_LE(std::abs(r.twist.v_mps), Limits().max_v_mps + kEps);
    EXPECT_LE(std::abs(r.twist.omega_radps), Limits().max_omega_radps + kEps);
    EXPECT_LE(std::abs(r.twist.v_mps - prev.v_mps), Limits().max_accel_mps2 * kDtS + kEps);
    EXPECT_LE(std::abs(r.twist.omega_radps - prev.omega_radps), Limits().max_alpha_radps2 * kDtS + kEps);
    prev = r.twist;
  }
  EXPECT_EQ(t.results.back().status, FollowStatus::kArrived);
}

TEST(PathFollowerTest, RotatesInPlaceWhenThePathIsBehind) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath(Straight(0.0, 3.0)));
  const Trace t = Drive(f, {0.0, 0.0, M_PI}, 30.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  // While the carrot's bearing exceeds the rotate-in-place angle, the robot only turns.
  bool turned = false;
  for (size_t k = 0; k < t.results.size(); ++k) {
    const double heading_error = std::abs(geometry::NormalizeAngle(t.poses[k].theta));
    if (heading_error > o.rotate_in_place_angle_rad + 0.1) {
      EXPECT_LE(t.results[k].twist.v_mps, kEps) << "step " << k;
      turned = true;
    }
  }
  EXPECT_TRUE(turned);
  // It never backs away from the path either: the footprint stays within a few cm of x = 0
  // while turning.
  for (const auto& p : t.poses) EXPECT_GT(p.x, -0.01);
}

TEST(PathFollowerTest, TurnsToTheGoalHeadingWhenAToleranceIsGiven) {
  PathFollowerOptions o;
  o.yaw_goal_tolerance_rad = 0.05;
  PathFollower f(o, Limits());
  auto path = Straight(0.0, 2.0);
  path.back().theta = M_PI / 2;
  ASSERT_TRUE(f.SetPath(path));
  const Trace t = Drive(f, {0.0, 0.0, 0.0}, 30.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  bool rotated = false;
  for (const auto& r : t.results) rotated = rotated || r.status == FollowStatus::kRotatingToGoalHeading;
  EXPECT_TRUE(rotated);
  // The turn is commanded at omega <= sqrt(alpha |error|) (a stop at alpha / 2), so from
  // the tolerance it brakes within half of it: the final error is below the tolerance.
  EXPECT_LT(std::abs(geometry::NormalizeAngle(t.poses.back().theta - M_PI / 2)), *o.yaw_goal_tolerance_rad);
  ExpectWithinLimits(t, Limits());
}

TEST(PathFollowerTest, IgnoresTheGoalHeadingWithoutATolerance) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  auto path = Straight(0.0, 2.0);
  path.back().theta = M_PI / 2;
  ASSERT_TRUE(f.SetPath(path));
  const Trace t = Drive(f, {0.0, 0.0, 0.0}, 30.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  EXPECT_LT(std::abs(t.poses.back().theta), 0.05);
}

TEST(PathFollowerTest, ReportsOffPathBeyondTheCrossTrackLimit) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath(Straight(0.0, 5.0)));
  const FollowResult near = f.Compute({1.0, o.max_cross_track_error_m - 0.05, 0.0}, {}, kDtS);
  EXPECT_EQ(near.status, FollowStatus::kFollowing);
  const FollowResult far = f.Compute({1.0, o.max_cross_track_error_m + 0.05, 0.0}, {}, kDtS);
  EXPECT_EQ(far.status, FollowStatus::kOffPath);
  EXPECT_NEAR(far.cross_track_error_m, o.max_cross_track_error_m + 0.05, 1e-9);
  EXPECT_LT(far.twist.omega_radps, 0.0) << "still steers back toward the path";
}

TEST(PathFollowerTest, DistanceRemainingIsTheArcLengthAheadAndDecreases) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath({{0, 0, 0}, {3, 0, 0}, {3, 4, 0}}));
  EXPECT_DOUBLE_EQ(f.path_length_m(), 7.0);
  const FollowResult first = f.Compute({1.0, 0.1, 0.0}, {}, kDtS);
  EXPECT_NEAR(first.distance_remaining_m, 6.0, 1e-9);
  EXPECT_NEAR(first.cross_track_error_m, 0.1, 1e-9);
  const Trace t = Drive(f, {1.0, 0.1, 0.0}, 60.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  // The projection moves forward; it may step back by no more than the plant moves in
  // a period (the corner is cut, so the projection can lag briefly).
  for (size_t k = 1; k < t.results.size(); ++k)
    EXPECT_LE(t.results[k].distance_remaining_m,
              t.results[k - 1].distance_remaining_m + Limits().max_v_mps * kDtS + kEps);
  EXPECT_LT(t.results.back().distance_remaining_m, o.xy_goal_tolerance_m);
}

TEST(PathFollowerTest, ProjectionDoesNotJumpToANearbyLaterPartOfThePath) {
  // A hairpin: out along y = 0, back along y = 0.3. Starting on the first leg, the
  // robot is 0.3 m from the return leg, which lies 8 m further along the path.
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath({{0, 0, 0}, {4, 0, 0}, {4, 0.3, 0}, {0, 0.3, 0}}));
  f.Compute({0.5, 0.0, 0.0}, {}, kDtS);
  const FollowResult r = f.Compute({1.0, 0.16, 0.0}, {}, kDtS);  // nearer to the return leg
  EXPECT_NEAR(r.distance_remaining_m, 8.3 - 1.0, 1e-9);
  EXPECT_GT(r.lookahead_map.x(), 1.0) << "pursues the outbound leg";
}

TEST(PathFollowerTest, PointAlongPathAndProgressPoint) {
  PathFollowerOptions o;
  o.progress_point_distance_m = 1.5;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath({{0, 0, 0}, {1, 0, 0}, {1, 2, 0}}));
  const FollowResult r = f.Compute({0.5, 0.0, 0.0}, {}, kDtS);
  EXPECT_NEAR((r.progress_point_map - Eigen::Vector2d(1.0, 1.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((f.PointAlongPath(10.0) - Eigen::Vector2d(1.0, 2.0)).norm(), 0.0, 1e-9);
}

TEST(PathFollowerTest, RejectsEmptyOrNonFinitePathsAndBrakesWithoutOne) {
  PathFollower f(PathFollowerOptions{}, Limits());
  EXPECT_FALSE(f.SetPath({}));
  EXPECT_FALSE(f.SetPath({{0, 0, 0}, {NAN, 0, 0}}));
  EXPECT_FALSE(f.has_path());
  const FollowResult r = f.Compute({0, 0, 0}, {0.4, 1.0}, kDtS);
  EXPECT_EQ(r.status, FollowStatus::kNoPath);
  EXPECT_NEAR(r.twist.v_mps, 0.4 - Limits().max_accel_mps2 * kDtS, 1e-12);
  EXPECT_NEAR(r.twist.omega_radps, 1.0 - Limits().max_alpha_radps2 * kDtS, 1e-12);
}

TEST(PathFollowerTest, SinglePoseGoalIsReached) {
  const PathFollowerOptions o;
  PathFollower f(o, Limits());
  ASSERT_TRUE(f.SetPath({{1.5, 1.0, 0.0}}));
  const Trace t = Drive(f, {0.0, 0.0, 0.0}, 30.0);
  ASSERT_EQ(t.results.back().status, FollowStatus::kArrived);
  EXPECT_LE(std::hypot(t.poses.back().x - 1.5, t.poses.back().y - 1.0),
            o.xy_goal_tolerance_m + ArrivalSlackM(o, Limits()));
}

}  // namespace
}  // namespace sonarfleet::control
