// Sonar avoidance with hand-made readings on the default robot (config/robots/default.yaml):
// obstacle points, the swept-path check, the stop law in a closed loop against an echo
// that comes nearer, echoes off the path, stale readings, reversing, blocked and the
// go-around choice.
#include "core/control/sonar_avoidance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "core/io/robot_model_io.h"

namespace sonarfleet::control {
namespace {

constexpr double kDtS = 0.05;  // control period
constexpr int64_t kDtUs = 50000;
constexpr double kDeg = M_PI / 180.0;

robot::RobotModel Model() {
  auto m = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/default.yaml");
  EXPECT_TRUE(m.ok()) << m.error();
  return *m;
}

// One scan at fired_utime with the listed ranges (status kValid; a negative range means
// kTooClose); the other sonars of the ring read no echo.
sensors::SonarScan Scan(int64_t fired_utime, const std::map<int, double>& ranges) {
  sensors::SonarScan s;
  s.utime = fired_utime;
  s.min_range_m = 0.02;
  s.max_range_m = 4.0;
  s.half_angle_rad = 15 * kDeg;
  for (int i = 0; i < 8; ++i) {
    sensors::SonarMeasurement m;
    m.index = i;
    m.fired_utime = fired_utime;
    auto it = ranges.find(i);
    if (it == ranges.end()) {
      m.status = sensors::SonarStatus::kNoEcho;
      m.range_m = 4.0;
    } else if (it->second < 0) {
      m.status = sensors::SonarStatus::kTooClose;
      m.range_m = 0.02;
    } else {
      m.status = sensors::SonarStatus::kValid;
      m.range_m = it->second;
    }
    s.readings.push_back(m);
  }
  return s;
}

// A request whose carrot and goal point are the same point.
AvoidanceRequest Req(const kinematics::Twist& desired, const kinematics::Twist& current,
                     const Eigen::Vector2d& goal_base) {
  return {desired, current, goal_base, goal_base, std::nullopt, {}};
}

TEST(SonarAvoidanceTest, EchoesBecomePointsOnTheConeAxisAndEdges) {
  const robot::RobotModel model = Model();
  SonarAvoidance a(SonarAvoidanceOptions{}, model);
  a.OnSonar(Scan(0, {{0, 1.0}, {2, -1.0}}));  // front 1 m, left too close
  const auto pts = a.ObstaclePoints(0);
  ASSERT_EQ(pts.size(), 6u) << "3 per echo; no-echo readings give none";
  // Front sonar at (0.15, 0) facing +x: axis point (1.15, 0), edges at +-15 deg.
  EXPECT_NEAR((pts[1] - Eigen::Vector2d(1.15, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((pts[0] - Eigen::Vector2d(0.15 + std::cos(15 * kDeg), -std::sin(15 * kDeg))).norm(), 0.0, 1e-9);
  // Too close: an obstacle at min range (0.02 m) in front of the left sonar at (0, 0.15).
  EXPECT_NEAR((pts[4] - Eigen::Vector2d(0.0, 0.17)).norm(), 0.0, 1e-9);

  SonarAvoidanceOptions axis_only;
  axis_only.points_per_cone = 1;
  SonarAvoidance b(axis_only, model);
  b.OnSonar(Scan(0, {{0, 1.0}}));
  ASSERT_EQ(b.ObstaclePoints(0).size(), 1u);

  const auto in_map = a.ObstaclePointsInMap({2.0, 1.0, M_PI / 2}, 0);
  EXPECT_NEAR((in_map[1] - Eigen::Vector2d(2.0, 2.15)).norm(), 0.0, 1e-9);
}

TEST(SonarAvoidanceTest, StaleReadingsAreDroppedAndOnlyTheLatestFewCount) {
  const SonarAvoidanceOptions o;
  SonarAvoidance a(o, Model());
  a.OnSonar(Scan(0, {{0, 0.2}}));
  EXPECT_FALSE(a.ObstaclePoints(static_cast<int64_t>(o.reading_timeout_s * 1e6)).empty());
  EXPECT_TRUE(a.ObstaclePoints(static_cast<int64_t>(o.reading_timeout_s * 1e6) + 1).empty());
  // A stale echo right in front does not slow the robot.
  const int64_t later = 200000;
  const AvoidanceResult r = a.Filter(later, Req({0.5, 0.0}, {0.5, 0.0}, {3.0, 0.0}), kDtS);
  EXPECT_EQ(r.state, AvoidanceState::kClear);
  EXPECT_DOUBLE_EQ(r.twist.v_mps, 0.5);
  // One no-echo reading (a dropout) does not erase the echo before it ...
  a.OnSonar(Scan(later, {{0, 0.2}}));
  a.OnSonar(Scan(later + kDtUs, {}));
  EXPECT_FALSE(a.ObstaclePoints(later + kDtUs).empty());
  // ... but readings_per_sonar no-echo readings do.
  a.OnSonar(Scan(later + 2 * kDtUs, {}));
  EXPECT_TRUE(a.ObstaclePoints(later + 2 * kDtUs).empty());
}

TEST(SonarAvoidanceTest, FreeDistanceAlongStraightAndCurvedArcs) {
  const robot::RobotModel model = Model();
  SonarAvoidanceOptions o;
  SonarAvoidance a(o, model);
  const double inflated = model.radius_m + o.safety_margin_m;
  // A point 1 m ahead: contact after 1 - inflated (sampled conservatively, within a step).
  const double d = a.FreeDistance({{1.0, 0.0}}, {0.3, 0.0}, 2.0);
  EXPECT_LE(d, 1.0 - inflated);
  EXPECT_GE(d, 1.0 - inflated - o.sample_step_m - 1e-9);
  // Off the swept band (|y| > inflated): never touched going straight.
  EXPECT_EQ(a.FreeDistance({{1.0, inflated + 0.01}}, {0.3, 0.0}, 2.0), HUGE_VAL);
  // Within the length only.
  EXPECT_EQ(a.FreeDistance({{1.0, 0.0}}, {0.3, 0.0}, 0.5), HUGE_VAL);
  // Behind: only when reversing.
  EXPECT_EQ(a.FreeDistance({{-0.5, 0.0}}, {0.3, 0.0}, 2.0), HUGE_VAL);
  EXPECT_LE(a.FreeDistance({{-0.5, 0.0}}, {-0.3, 0.0}, 2.0), 0.5 - inflated);
  // A point on a left turn of radius 1 m (centre (0, 1)), a quarter turn ahead at (1, 1):
  // reached after pi / 2 * 1 m less the inflated footprint's arc.
  const double on_arc = a.FreeDistance({{1.0, 1.0}}, {0.3, 0.3}, 3.0);
  EXPECT_NEAR(on_arc, M_PI / 2 - 2.0 * std::asin(inflated / 2.0), o.sample_step_m);
  EXPECT_EQ(a.FreeDistance({{1.0, 0.0}}, {0.0, 1.0}, 3.0), HUGE_VAL) << "rotation sweeps nothing";
  // Already inside the inflated footprint but beside it: moving on is allowed.
  EXPECT_EQ(a.FreeDistance({{0.0, inflated - 0.01}}, {0.3, 0.0}, 2.0), HUGE_VAL);
}

TEST(SonarAvoidanceTest, EchoesOffTheSweptPathDoNotSlowTheRobot) {
  SonarAvoidance a(SonarAvoidanceOptions{}, Model());
  // Echoes at 45 deg left 0.3 m and right 0.4 m, a wall 0.3 m to the left, something
  // behind: even the cone edges stay more than radius + margin (0.22 m) off the straight
  // path (the nearest, 45 deg left's edge at 30 deg, is 0.256 m to the side).
  a.OnSonar(Scan(0, {{1, 0.3}, {2, 0.3}, {7, 0.4}, {4, 0.3}}));
  const AvoidanceResult r = a.Filter(0, Req({0.5, 0.0}, {0.5, 0.0}, {3.0, 0.0}), kDtS);
  EXPECT_EQ(r.state, AvoidanceState::kClear);
  EXPECT_DOUBLE_EQ(r.twist.v_mps, 0.5);
  EXPECT_EQ(r.free_distance_m, HUGE_VAL);
  // The same echo on the left does lie on a left turn of radius 0.5 m: slowed.
  // (dt = 1 s so that the acceleration limits do not bend the arc in this one step.)
  const AvoidanceResult turn = a.Filter(0, Req({0.5, 1.0}, {0.5, 1.0}, {3.0, 0.0}), 1.0);
  EXPECT_EQ(turn.state, AvoidanceState::kSlowing);
  EXPECT_LT(turn.twist.v_mps, 0.5);
  EXPECT_NEAR(turn.twist.omega_radps / turn.twist.v_mps, 2.0, 1e-9) << "same arc, slower";
}

TEST(SonarAvoidanceTest, RotationInPlaceIsNeverBlocked) {
  SonarAvoidance a(SonarAvoidanceOptions{}, Model());
  a.OnSonar(Scan(0, {{0, 0.03}, {1, 0.03}, {7, 0.03}}));
  const AvoidanceResult r = a.Filter(0, Req({0.0, 1.0}, {0.0, 1.0}, {3.0, 0.0}), kDtS);
  EXPECT_EQ(r.state, AvoidanceState::kClear);
  EXPECT_DOUBLE_EQ(r.twist.omega_radps, 1.0);
}

TEST(SonarAvoidanceTest, TooCloseStopsAndReversingUsesTheRearSonar) {
  SonarAvoidance a(SonarAvoidanceOptions{}, Model());
  a.OnSonar(Scan(0, {{0, -1.0}}));
  EXPECT_EQ(a.Filter(0, Req({0.2, 0.0}, {}, {3.0, 0.0}), kDtS).state, AvoidanceState::kStopped);
  EXPECT_EQ(a.Filter(0, Req({-0.2, 0.0}, {}, {3.0, 0.0}), kDtS).state, AvoidanceState::kClear);
  SonarAvoidance b(SonarAvoidanceOptions{}, Model());
  b.OnSonar(Scan(0, {{4, 0.1}}));
  EXPECT_EQ(b.Filter(0, Req({-0.2, 0.0}, {}, {3.0, 0.0}), kDtS).state, AvoidanceState::kStopped);
  EXPECT_EQ(b.Filter(0, Req({0.2, 0.0}, {}, {3.0, 0.0}), kDtS).state, AvoidanceState::kClear);
}

// Closed loop against a wall across the path at x = wall_x: the front sonar reads the
// distance from its mount to the wall every 50 ms (20 Hz), the robot executes the filtered
// command exactly. The desired command is always full speed ahead.
struct ApproachTrace {
  double first_slow_gap_m = -1.0;  // footprint-to-wall gap when the speed was first capped
  double final_gap_m = 0.0;
  double min_gap_m = HUGE_VAL;
  bool speed_never_rose_after_slowing = true;
  double max_decel_mps2 = 0.0;
  bool stopped = false;
};

ApproachTrace ApproachWall(const SonarAvoidanceOptions& o, double wall_x, double seconds) {
  const robot::RobotModel model = Model();
  SonarAvoidance a(o, model);
  double x = 0.0;
  kinematics::Twist current{model.limits.max_v_mps, 0.0};
  ApproachTrace t;
  double prev_v = current.v_mps;
  for (int64_t utime = 0; utime < static_cast<int64_t>(seconds * 1e6); utime += kDtUs) {
    a.OnSonar(Scan(utime, {{0, wall_x - (x + 0.15)}}));
    const AvoidanceResult r =
        a.Filter(utime, Req({model.limits.max_v_mps, 0.0}, current, {wall_x + 1.0, 0.0}), kDtS);
    const double gap = wall_x - x - model.radius_m;
    if (r.state != AvoidanceState::kClear && t.first_slow_gap_m < 0) t.first_slow_gap_m = gap;
    if (t.first_slow_gap_m >= 0 && r.twist.v_mps > prev_v + 1e-12) t.speed_never_rose_after_slowing = false;
    t.max_decel_mps2 = std::max(t.max_decel_mps2, (prev_v - r.twist.v_mps) / kDtS);
    t.stopped = r.state == AvoidanceState::kStopped && r.twist.v_mps == 0.0;
    prev_v = r.twist.v_mps;
    current = r.twist;
    x += current.v_mps * kDtS;
    t.min_gap_m = std::min(t.min_gap_m, wall_x - x - model.radius_m);
  }
  t.final_gap_m = wall_x - x - model.radius_m;
  return t;
}

TEST(SonarAvoidanceTest, AnEchoComingNearerSlowsThenStopsBeforeContactWithTheDerivedMargin) {
  SonarAvoidanceOptions o;
  o.go_around = false;
  const robot::RobotModel model = Model();
  const ApproachTrace t = ApproachWall(o, 3.0, 10.0);
  ASSERT_TRUE(t.stopped);
  EXPECT_TRUE(t.speed_never_rose_after_slowing);
  EXPECT_LE(t.max_decel_mps2, model.limits.max_accel_mps2 + 1e-9);
  // The stop law binds at full speed when v tau + v^2 / (2 a) = d - d_stop, with
  // a = braking_fraction * max_accel: d = 0.1 + 0.05 + 0.25 = 0.40 m of free travel, i.e.
  // a gap of 0.45 m with the margin. The loop sees it within one period's travel.
  const double a_brake = o.braking_fraction * model.limits.max_accel_mps2;
  const double v = model.limits.max_v_mps;
  const double slow_free_m = o.stop_distance_m + v * o.latency_s + v * v / (2.0 * a_brake);
  EXPECT_NEAR(t.first_slow_gap_m, slow_free_m + o.safety_margin_m, v * kDtS + o.sample_step_m);
  // It stops with d_stop of free travel left, i.e. a gap of stop distance + margin: near
  // the stop the law allows about (d - d_stop) / tau, so each period closes at most half
  // of the remaining slack (dt / tau = 1/2) and never crosses it. It gives up when the
  // allowed speed drops below min_creep_v_mps, i.e. with the slack that speed needs
  // (v tau + v^2 / (2 a)) left, plus up to one sample step of conservative sampling.
  const double expected_gap = o.stop_distance_m + o.safety_margin_m;
  const double creep = o.min_creep_v_mps;
  const double creep_slack_m = creep * o.latency_s + creep * creep / (2.0 * a_brake);
  EXPECT_GE(t.min_gap_m, expected_gap - 1e-9);
  EXPECT_LE(t.final_gap_m, expected_gap + creep_slack_m + o.sample_step_m);
}

TEST(SonarAvoidanceTest, TheStopLawIsAppliedWithSlackForAStaleEchoAtFullSpeed) {
  // Readings at 20 Hz are up to 50 ms old, and the robot may have moved 2.5 cm since: the
  // latency term covers it, so even with the echo fired one period before the command the
  // robot stops short of contact.
  SonarAvoidanceOptions o;
  o.go_around = false;
  const robot::RobotModel model = Model();
  SonarAvoidance a(o, model);
  double x = 0.0;
  kinematics::Twist current{model.limits.max_v_mps, 0.0};
  const double wall_x = 2.0;
  double min_gap = HUGE_VAL;
  for (int64_t utime = 0; utime < 8000000; utime += kDtUs) {
    // The echo was measured one period earlier, before the last move.
    const double x_then = x - current.v_mps * kDtS;
    a.OnSonar(Scan(utime - kDtUs, {{0, wall_x - (x_then + 0.15)}}));
    const AvoidanceResult r = a.Filter(utime, Req({model.limits.max_v_mps, 0.0}, current, {3.0, 0.0}), kDtS);
    current = r.twist;
    x += current.v_mps * kDtS;
    min_gap = std::min(min_gap, wall_x - x - model.radius_m);
  }
  EXPECT_GT(min_gap, o.stop_distance_m);
}

TEST(SonarAvoidanceTest, BlockedAfterTheBlockedTimeThenGoesAroundAwayFromTheObstacle) {
  const robot::RobotModel model = Model();
  const SonarAvoidanceOptions o;
  SonarAvoidance a(o, model);
  // Something stands 0.1 m ahead, a little to the right: front and front-right echo.
  int64_t utime = 0;
  AvoidanceResult r;
  kinematics::Twist current;
  for (; utime < static_cast<int64_t>(o.blocked_time_s * 1e6); utime += kDtUs) {
    a.OnSonar(Scan(utime, {{0, 0.12}, {7, 0.12}}));
    r = a.Filter(utime, Req({0.3, 0.0}, current, {3.0, 0.0}), kDtS);
    current = r.twist;
    EXPECT_EQ(r.state, AvoidanceState::kStopped);
    EXPECT_FALSE(r.blocked) << "not before blocked_time_s";
    EXPECT_EQ(r.twist.v_mps, 0.0);
  }
  a.OnSonar(Scan(utime, {{0, 0.12}, {7, 0.12}}));
  r = a.Filter(utime, Req({0.3, 0.0}, current, {3.0, 0.0}), kDtS);
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.state, AvoidanceState::kGoingAround);
  EXPECT_GT(r.twist.omega_radps, 0.0) << "turns left, away from the echo on the right";
  EXPECT_GE(r.twist.v_mps, 0.0);

  // With going around disabled it stays stopped and reports blocked (the caller replans).
  SonarAvoidanceOptions no_go;
  no_go.go_around = false;
  SonarAvoidance b(no_go, model);
  for (utime = 0; utime <= static_cast<int64_t>(o.blocked_time_s * 1e6); utime += kDtUs) {
    b.OnSonar(Scan(utime, {{0, 0.12}, {7, 0.12}}));
    r = b.Filter(utime, Req({0.3, 0.0}, {}, {3.0, 0.0}), kDtS);
  }
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.state, AvoidanceState::kStopped);
  EXPECT_EQ(r.twist.v_mps, 0.0);
}

TEST(SonarAvoidanceTest, AGoAroundRemembersAnEchoThatFallsBetweenTheCones) {
  // Blocked by an echo 0.1 m ahead, then the robot turns 60 deg left on the spot: the
  // obstacle is now at -60 deg, between the front-right cone (-30..-60) edge and the
  // right one (-75..-105), and the critical angle hides it: no sonar reports it.
  const SonarAvoidanceOptions o;
  const robot::RobotModel model = Model();
  auto run = [&](bool with_pose) {
    SonarAvoidance a(o, model);
    AvoidanceResult r;
    int64_t utime = 0;
    auto request = [&](const geometry::Pose2& pose, const Eigen::Vector2d& goal_base) {
      AvoidanceRequest q{{0.3, 0.0}, {}, goal_base, goal_base, std::nullopt, {}};
      if (with_pose) q.pose = pose;
      return q;
    };
    for (; utime <= static_cast<int64_t>(o.blocked_time_s * 1e6); utime += kDtUs) {
      a.OnSonar(Scan(utime, {{0, 0.12}}));
      r = a.Filter(utime, request({}, {3.0, 0.0}), kDtS);
    }
    EXPECT_EQ(r.state, AvoidanceState::kGoingAround);
    // Turned 60 deg left; the goal (3, 0) is now at -60 deg in the base frame.
    const geometry::Pose2 turned(0.0, 0.0, M_PI / 3);
    const Eigen::Vector2d goal_base = turned.Inverse() * Eigen::Vector2d(3.0, 0.0);
    for (int k = 0; k < 3; ++k, utime += kDtUs) {
      a.OnSonar(Scan(utime, {}));
      r = a.Filter(
          utime, {{0.3, 0.0}, {}, goal_base, goal_base, with_pose ? std::optional(turned) : std::nullopt, {}},
          kDtS);
    }
    return r;
  };
  // Remembered: the straight line to the goal passes the obstacle, so it keeps going round.
  const AvoidanceResult remembered = run(true);
  EXPECT_EQ(remembered.state, AvoidanceState::kGoingAround);
  EXPECT_TRUE(remembered.blocked);
  // Without a pose there is no memory: everything looks clear and it hands back at once.
  const AvoidanceResult forgotten = run(false);
  EXPECT_EQ(forgotten.state, AvoidanceState::kClear);
  EXPECT_FALSE(forgotten.blocked);
}

TEST(SonarAvoidanceTest, AnotherRobotWhereItSaysItIsStopsTheRobotTheSonarsDoNotHearIt) {
  // Driving at 0.4 m/s toward a robot standing 0.6 m ahead and a little to the right,
  // which the sonars do not hear (its round body off their axes): with its outline the
  // robot slows and stops before contact; without it, it drives on.
  const robot::RobotModel model = Model();
  const SonarAvoidanceOptions o;
  auto run = [&](bool known) {
    SonarAvoidance a(o, model);
    geometry::Pose2 pose;  // map frame = start pose
    const Eigen::Vector2d other(0.6, -0.12);
    kinematics::Twist current{0.4, 0.0};
    double closest = HUGE_VAL;
    for (int64_t utime = 0; utime <= 3000000; utime += kDtUs) {
      a.OnSonar(Scan(utime, {}));
      AvoidanceRequest req = Req({0.4, 0.0}, current, pose.Inverse() * Eigen::Vector2d(3.0, 0.0));
      if (known) req.known_points_base = RobotOutlineNear(other, model.radius_m, pose, model.radius_m, 1.5);
      current = a.Filter(utime, req, kDtS).twist;
      pose = pose * geometry::Pose2(current.v_mps * kDtS, 0.0, 0.0);
      closest = std::min(closest, (pose.translation() - other).norm() - 2.0 * model.radius_m);
    }
    return closest;
  };
  EXPECT_GT(run(true), 0.0) << "stopped before touching";
  EXPECT_LT(run(false), 0.0) << "without the outline it drives into the other robot";
}

TEST(SonarAvoidanceTest, AGoAroundKeepsClearOfTheMapsObstacles) {
  // Blocked by an echo dead ahead, with a wall the sonars miss (say, thin chair legs in
  // the map) 0.3 m to the right: the go-around turns left (without the wall both sides
  // are alike and it would turn right, the first candidate).
  const SonarAvoidanceOptions o;
  SonarAvoidance a(o, Model());
  std::vector<Eigen::Vector2d> wall;
  for (double x = -0.5; x <= 1.0; x += 0.05) wall.emplace_back(x, -0.3);
  AvoidanceResult r;
  kinematics::Twist current;
  for (int64_t utime = 0; utime <= static_cast<int64_t>((o.blocked_time_s + 1.0) * 1e6); utime += kDtUs) {
    a.OnSonar(Scan(utime, {{0, 0.12}}));
    r = a.Filter(utime, {{0.3, 0.0}, current, {3.0, 0.0}, {3.0, 0.0}, std::nullopt, wall}, kDtS);
    current = r.twist;
    if (r.state == AvoidanceState::kGoingAround) {
      EXPECT_GE(r.twist.omega_radps, 0.0);
    }
  }
  EXPECT_EQ(r.state, AvoidanceState::kGoingAround);
  EXPECT_GT(r.twist.omega_radps, 0.0);
}

TEST(SonarAvoidanceTest, BoxedInItTurnsOnTheSpotOnceRoundThenStopsBlocked) {
  const SonarAvoidanceOptions o;
  SonarAvoidance a(o, Model());
  AvoidanceResult r;
  kinematics::Twist current;
  double turned_rad = 0.0;
  for (int64_t utime = 0; utime <= 12000000; utime += kDtUs) {
    a.OnSonar(Scan(utime,
                   {{0, 0.08}, {1, 0.08}, {2, 0.08}, {3, 0.08}, {4, 0.08}, {5, 0.08}, {6, 0.08}, {7, 0.08}}));
    r = a.Filter(utime, Req({0.3, 0.0}, current, {3.0, 0.0}), kDtS);
    EXPECT_EQ(r.twist.v_mps, 0.0) << "never translates";
    turned_rad += std::abs(r.twist.omega_radps) * kDtS;
    current = r.twist;
  }
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.state, AvoidanceState::kStopped);
  EXPECT_EQ(r.twist.omega_radps, 0.0);
  // One full look round (plus the braking of the last turn), not more.
  EXPECT_GE(turned_rad, o.go_around_max_rotation_rad);
  EXPECT_LT(turned_rad, o.go_around_max_rotation_rad + 0.5);
}

TEST(SonarAvoidanceTest, APassingObstacleDoesNotReportBlocked) {
  // A person crosses in front for half a second, less than blocked_time_s.
  const SonarAvoidanceOptions o;
  SonarAvoidance a(o, Model());
  AvoidanceResult r;
  bool ever_blocked = false, stopped = false;
  for (int64_t utime = 0; utime <= 3000000; utime += kDtUs) {
    const bool present = utime >= 500000 && utime < 1000000;
    a.OnSonar(present ? Scan(utime, {{0, 0.1}}) : Scan(utime, {}));
    r = a.Filter(utime, Req({0.3, 0.0}, {}, {3.0, 0.0}), kDtS);
    ever_blocked = ever_blocked || r.blocked;
    stopped = stopped || r.state == AvoidanceState::kStopped;
  }
  EXPECT_TRUE(stopped);
  EXPECT_FALSE(ever_blocked);
  EXPECT_EQ(r.state, AvoidanceState::kClear);
}

TEST(SonarAvoidanceTest, OutputRespectsTheLimits) {
  const robot::RobotModel model = Model();
  SonarAvoidance a(SonarAvoidanceOptions{}, model);
  a.OnSonar(Scan(0, {}));
  const AvoidanceResult r = a.Filter(0, Req({2.0, 5.0}, {0.0, 0.0}, {3.0, 0.0}), kDtS);
  EXPECT_NEAR(r.twist.v_mps, model.limits.max_accel_mps2 * kDtS, 1e-12);
  EXPECT_NEAR(r.twist.omega_radps, model.limits.max_alpha_radps2 * kDtS, 1e-12);
}

TEST(SonarAvoidanceTest, UnknownSonarIndicesAreCountedAndIgnored) {
  SonarAvoidance a(SonarAvoidanceOptions{}, Model());
  sensors::SonarScan s = Scan(0, {{0, 0.5}});
  s.readings.push_back({42, 0.3, sensors::SonarStatus::kValid, 0});
  a.OnSonar(s);
  EXPECT_EQ(a.num_rejected_readings(), 1);
  EXPECT_EQ(a.ObstaclePoints(0).size(), 3u);
}

// An echo seen ahead and then lost (a desk leg falling into the gap between the cones)
// still slows the robot when it remembers echoes; without the trail it is forgotten.
TEST(SonarAvoidanceTrail, RemembersAnEchoThatFallsBetweenTheCones) {
  SonarAvoidance a({}, Model());
  const kinematics::Twist cruise{0.3, 0.0};
  AvoidanceRequest req = Req(cruise, cruise, {1.0, 0.0});
  req.pose = geometry::Pose2(2.0, 1.0, 0.3);
  req.remember_echoes = true;
  a.OnSonar(Scan(0, {{0, 0.25}}));
  EXPECT_EQ(a.Filter(10000, req, kDtS).state, AvoidanceState::kSlowing);
  // The same leg, no longer seen: the sonars read nothing from then on.
  for (int64_t t = 1; t <= 4; ++t) a.OnSonar(Scan(t * kDtUs, {}));
  const AvoidanceResult remembered = a.Filter(4 * kDtUs + 10000, req, kDtS);
  EXPECT_NE(remembered.state, AvoidanceState::kClear);
  EXPECT_LT(remembered.free_distance_m, 0.25);
  req.remember_echoes = false;
  EXPECT_EQ(a.Filter(4 * kDtUs + 20000, req, kDtS).state, AvoidanceState::kClear);
}

// The front sonar echoing well beyond a remembered point clears it (it moved away), and
// a remembered point expires after echo_trail_s.
TEST(SonarAvoidanceTrail, ClearsWhatIsSeenBeyondAndForgetsOldEchoes) {
  SonarAvoidanceOptions o;
  o.echo_trail_s = 1.0;
  for (const bool clear_by_echo : {true, false}) {
    SonarAvoidance a(o, Model());
    const kinematics::Twist cruise{0.3, 0.0};
    AvoidanceRequest req = Req(cruise, cruise, {1.0, 0.0});
    req.pose = geometry::Pose2();
    req.remember_echoes = true;
    a.OnSonar(Scan(0, {{0, 0.25}}));
    ASSERT_NE(a.Filter(10000, req, kDtS).state, AvoidanceState::kClear);
    const int64_t later = clear_by_echo ? 2 * kDtUs : 1100000;
    a.OnSonar(Scan(later - kDtUs, clear_by_echo ? std::map<int, double>{{0, 3.0}} : std::map<int, double>{}));
    a.OnSonar(Scan(later, clear_by_echo ? std::map<int, double>{{0, 3.0}} : std::map<int, double>{}));
    // Forgetting takes time spent moving: here a small turn (the echo stays ahead).
    if (!clear_by_echo) req.pose = geometry::Pose2(0.0, 0.0, 0.05);
    EXPECT_EQ(a.Filter(later + 10000, req, kDtS).state, AvoidanceState::kClear) << clear_by_echo;
  }
}

// A robot held in front of an echo that now falls between the cones (a desk corner seen
// once in passing) does not forget it while it stands there: it used to, and then drove
// into the corner.
TEST(SonarAvoidanceTrail, AStandingRobotDoesNotForget) {
  SonarAvoidanceOptions o;
  o.echo_trail_s = 1.0;
  o.go_around = false;
  SonarAvoidance a(o, Model());
  const kinematics::Twist cruise{0.3, 0.0};
  AvoidanceRequest req = Req(cruise, {}, {1.0, 0.0});
  req.pose = geometry::Pose2();
  req.remember_echoes = true;
  a.OnSonar(Scan(0, {{0, 0.12}}));
  ASSERT_EQ(a.Filter(10000, req, kDtS).state, AvoidanceState::kStopped);
  for (int64_t t = 60000; t <= 5000000; t += kDtUs) {
    a.OnSonar(Scan(t, {}));  // no echo from the other sonars, and none from this one
    ASSERT_EQ(a.Filter(t + 10000, req, kDtS).state, AvoidanceState::kStopped) << "t = " << t * 1e-6 << " s";
  }
}

}  // namespace
}  // namespace sonarfleet::control
