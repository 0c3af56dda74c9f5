// The reactive wander behaviour: slowing for and turning away from close echoes,
// steering off side walls, backing up when stuck, and determinism for a seed.
#include "core/control/wander.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace sonarfleet::control {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kStepUs = 100000;  // 10 Hz control

// The default ring: sonar i at i * 45 deg (0 front, 2 left, 4 back, 6 right).
std::vector<robot::SonarMount> Ring() {
  std::vector<robot::SonarMount> mounts;
  for (int i = 0; i < 8; ++i) {
    robot::SonarMount m;
    m.index = i;
    m.pose = geometry::Pose2(0.15 * std::cos(i * 45 * kDeg), 0.15 * std::sin(i * 45 * kDeg),
                             geometry::NormalizeAngle(i * 45 * kDeg));
    m.group = i % 2;
    mounts.push_back(m);
  }
  return mounts;
}

// A scan with the given ranges by sonar index; sonars not listed read "no echo".
sensors::SonarScan Scan(const std::map<int, double>& ranges) {
  sensors::SonarScan s;
  s.min_range_m = 0.02;
  s.max_range_m = 4.0;
  s.half_angle_rad = 15 * kDeg;
  for (int i = 0; i < 8; ++i) {
    sensors::SonarMeasurement m;
    m.index = i;
    auto it = ranges.find(i);
    if (it == ranges.end()) {
      m.status = sensors::SonarStatus::kNoEcho;
      m.range_m = 4.0;
    } else {
      m.status = sensors::SonarStatus::kValid;
      m.range_m = it->second;
    }
    s.readings.push_back(m);
  }
  return s;
}

sensors::OdometryMeasurement Odom(double x, double y = 0.0) {
  sensors::OdometryMeasurement o;
  o.pose = geometry::Pose2(x, y, 0.0);
  return o;
}

TEST(WanderTest, CruisesWhenTheWayIsClear) {
  const WanderOptions opt;
  Wander w(opt, Ring(), 1);
  w.OnSonar(Scan({}));
  const kinematics::Twist cmd = w.Command(0);
  EXPECT_DOUBLE_EQ(cmd.v_mps, opt.cruise_v_mps);
  EXPECT_LE(std::abs(cmd.omega_radps), opt.wander_omega_radps);
}

TEST(WanderTest, TurnsInPlaceTowardsTheSideWithMoreSpace) {
  const WanderOptions opt;
  // Front sonar at 0.3 m (< stop distance 0.45). Left sonars (45, 90, 135 deg) far,
  // right ones (-45, -90, -135 deg) at 1 m: turn left (counter-clockwise, omega > 0).
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(Scan({{0, 0.3}, {1, 3.0}, {2, 3.0}, {3, 3.0}, {5, 1.0}, {6, 1.0}, {7, 1.0}}));
    const kinematics::Twist cmd = w.Command(0);
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_DOUBLE_EQ(cmd.omega_radps, opt.turn_omega_radps);
  }
  // Mirrored: turn right.
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(Scan({{0, 0.3}, {1, 1.0}, {2, 1.0}, {3, 1.0}, {5, 3.0}, {6, 3.0}, {7, 3.0}}));
    const kinematics::Twist cmd = w.Command(0);
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_DOUBLE_EQ(cmd.omega_radps, -opt.turn_omega_radps);
  }
  // A close echo on a front-diagonal sonar (45 deg is inside the +-50 deg front sector)
  // also stops forward motion; the left side is then the closer one: turn right.
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(Scan({{1, 0.4}}));
    const kinematics::Twist cmd = w.Command(0);
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_DOUBLE_EQ(cmd.omega_radps, -opt.turn_omega_radps);
  }
  // Too close counts as close, whatever its range field says.
  {
    Wander w(opt, Ring(), 1);
    sensors::SonarScan s = Scan({{6, 1.0}});
    s.readings[0].status = sensors::SonarStatus::kTooClose;
    s.readings[0].range_m = 3.0;
    w.OnSonar(s);
    EXPECT_EQ(w.Command(0).v_mps, 0.0);
  }
}

// In a 1 m aisle between desks, off its middle: the diagonals hear the desks 0.4 m off, the
// sides 0.3 m off, nothing ahead. Guarded by the map's obstacles (map_guarded) it drives on,
// slowed and steered off the closer side; unguarded it turns on the spot as before.
TEST(WanderTest, InAnAisleTheDiagonalsStopItOnlyWhenTheMapGuardsIt) {
  const WanderOptions opt;
  const sensors::SonarScan aisle = Scan({{1, 0.40}, {2, 0.30}, {3, 0.45}, {5, 0.60}, {6, 0.50}, {7, 0.62}});
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(aisle);
    const kinematics::Twist cmd = w.Command(0, /*map_guarded=*/true);
    EXPECT_GT(cmd.v_mps, 0.0);
    EXPECT_LT(cmd.v_mps, opt.cruise_v_mps);
    EXPECT_LT(cmd.omega_radps, 0.0);  // away from the left desk
  }
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(aisle);
    const kinematics::Twist cmd = w.Command(0);
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_NE(cmd.omega_radps, 0.0);
  }
  // Guarded, a diagonal closer than diagonal_stop_distance_m still turns it on the spot.
  {
    Wander w(opt, Ring(), 1);
    w.OnSonar(Scan({{1, 0.30}}));
    const kinematics::Twist cmd = w.Command(0, true);
    EXPECT_EQ(cmd.v_mps, 0.0);
    EXPECT_DOUBLE_EQ(cmd.omega_radps, -opt.turn_omega_radps);
  }
}

TEST(WanderTest, TurnDirectionIsLatchedUntilTheFrontClears) {
  const WanderOptions opt;
  Wander w(opt, Ring(), 1);
  w.OnSonar(Scan({{0, 0.3}, {2, 3.0}, {6, 1.0}}));
  EXPECT_GT(w.Command(0).omega_radps, 0.0);
  // The sides swap while still blocked: keep turning the same way (no dithering).
  w.OnSonar(Scan({{0, 0.3}, {2, 1.0}, {6, 3.0}}));
  EXPECT_GT(w.Command(kStepUs).omega_radps, 0.0);
  // Front clears, then blocks again with more space on the right: now turn right.
  w.OnSonar(Scan({{2, 1.0}, {6, 3.0}}));
  EXPECT_GT(w.Command(2 * kStepUs).v_mps, 0.0);
  w.OnSonar(Scan({{0, 0.3}, {2, 1.0}, {6, 3.0}}));
  EXPECT_LT(w.Command(3 * kStepUs).omega_radps, 0.0);
}

TEST(WanderTest, SlowsDownLinearlyBetweenSlowAndStopDistance) {
  const WanderOptions opt;  // stop 0.45, slow 1.0
  for (double front : {0.5, 0.7, 0.9, 1.2}) {
    Wander w(opt, Ring(), 1);
    w.OnSonar(Scan({{0, front}}));
    const double frac = std::clamp((front - 0.45) / (1.0 - 0.45), 0.3, 1.0);
    EXPECT_NEAR(w.Command(0).v_mps, opt.cruise_v_mps * frac, 1e-12) << "front " << front;
  }
}

TEST(WanderTest, SteersAwayFromACloseSideWall) {
  const WanderOptions opt;  // side distance 0.35
  // Same seed, same time: the random curvature is the same, so the difference between
  // the two commands is exactly the side term, 0.6 * turn_omega.
  Wander clear(opt, Ring(), 7), left_wall(opt, Ring(), 7), right_wall(opt, Ring(), 7);
  clear.OnSonar(Scan({}));
  left_wall.OnSonar(Scan({{2, 0.3}}));
  right_wall.OnSonar(Scan({{6, 0.3}}));
  const double base = clear.Command(0).omega_radps;
  EXPECT_NEAR(left_wall.Command(0).omega_radps - base, -0.6 * opt.turn_omega_radps, 1e-12);
  EXPECT_NEAR(right_wall.Command(0).omega_radps - base, 0.6 * opt.turn_omega_radps, 1e-12);
  // A wall behind the robot is no side wall.
  Wander back_wall(opt, Ring(), 7);
  back_wall.OnSonar(Scan({{4, 0.2}}));
  EXPECT_NEAR(back_wall.Command(0).omega_radps, base, 1e-12);
}

TEST(WanderTest, BacksUpWhenForwardCommandsMakeNoProgress) {
  const WanderOptions opt;  // stuck after 1.5 s, back up for 1.2 s
  Wander w(opt, Ring(), 3);
  w.OnSonar(Scan({}));
  w.OnOdometry(Odom(0.0));  // the odometry never moves: wheels blocked
  int64_t backup_start = -1, backup_end = -1;
  for (int k = 0; k <= 40 && backup_end < 0; ++k) {
    const int64_t t = k * kStepUs;
    const kinematics::Twist cmd = w.Command(t);
    if (cmd.v_mps < 0) {
      if (backup_start < 0) backup_start = t;
      EXPECT_DOUBLE_EQ(cmd.v_mps, -0.5 * opt.cruise_v_mps);
      EXPECT_DOUBLE_EQ(std::abs(cmd.omega_radps), opt.turn_omega_radps);
    } else if (backup_start < 0) {
      EXPECT_DOUBLE_EQ(cmd.v_mps, opt.cruise_v_mps) << "t " << t;
    } else {
      backup_end = t;
    }
  }
  // The first forward command was at t = 0; the first call more than 1.5 s later is t = 1.6 s.
  EXPECT_EQ(backup_start, 1600000);
  // Backing up lasts backup_time_s: forward again from 1.6 + 1.2 = 2.8 s.
  EXPECT_EQ(backup_end, 2800000);
}

// An agent ticks on the wall clock until the simulator's clock comes, far smaller: a
// back-up begun on the wall clock would last until that wall-clock time. After
// RestartClock the first command on the new clock is forward again.
TEST(WanderTest, ABackUpBegunOnAnotherClockEndsWhenTheClockRestarts) {
  const WanderOptions opt;
  Wander w(opt, Ring(), 3);
  w.OnSonar(Scan({}));
  w.OnOdometry(Odom(0.0));  // no simulator yet: the wheels never move
  const int64_t wall = 1'700'000'000'000'000;
  kinematics::Twist cmd;
  for (int k = 0; k <= 20; ++k) cmd = w.Command(wall + k * kStepUs);
  ASSERT_LT(cmd.v_mps, 0.0) << "backing up on the wall clock";
  Wander stale = w;
  EXPECT_LT(stale.Command(100000).v_mps, 0.0) << "without the restart: still backing up at sim time 0.1 s";
  w.RestartClock();
  EXPECT_DOUBLE_EQ(w.Command(100000).v_mps, opt.cruise_v_mps);
}

TEST(WanderTest, TurningInPlaceWithRotatingOdometryIsNotStuck) {
  // Blocked in front for 10 s while the odometry shows the turn happening.
  const WanderOptions opt;
  Wander w(opt, Ring(), 3);
  w.OnSonar(Scan({{0, 0.3}, {2, 3.0}, {6, 1.0}}));  // more space on the left
  for (int k = 0; k <= 100; ++k) {
    sensors::OdometryMeasurement o;
    o.pose = geometry::Pose2(0.0, 0.0, geometry::NormalizeAngle(0.12 * k));
    w.OnOdometry(o);
    const kinematics::Twist cmd = w.Command(k * kStepUs);
    EXPECT_EQ(cmd.v_mps, 0.0) << "step " << k;
    EXPECT_DOUBLE_EQ(cmd.omega_radps, opt.turn_omega_radps) << "step " << k;
  }
}

TEST(WanderTest, NoBackingUpWhileTheOdometryMoves) {
  const WanderOptions opt;
  Wander w(opt, Ring(), 3);
  w.OnSonar(Scan({}));
  for (int k = 0; k <= 200; ++k) {
    w.OnOdometry(Odom(0.03 * k));  // 0.3 m/s
    EXPECT_GT(w.Command(k * kStepUs).v_mps, 0.0) << "step " << k;
  }
}

TEST(WanderTest, CreepingSlowerThanTheProgressThresholdCountsAsStuck) {
  // 2 cm per second: under 5 cm in 1.5 s.
  const WanderOptions opt;
  Wander w(opt, Ring(), 3);
  w.OnSonar(Scan({}));
  bool backed_up = false;
  for (int k = 0; k <= 30; ++k) {
    w.OnOdometry(Odom(0.002 * k));
    backed_up |= w.Command(k * kStepUs).v_mps < 0;
  }
  EXPECT_TRUE(backed_up);
}

TEST(WanderTest, DeterministicForASeed) {
  const WanderOptions opt;
  Wander a(opt, Ring(), 42), b(opt, Ring(), 42), c(opt, Ring(), 43);
  bool differs = false;
  for (int k = 0; k < 300; ++k) {
    // Some obstacles and a stall in the middle so every branch draws from the RNG.
    const sensors::SonarScan s = (k / 40) % 2 ? Scan({{0, 0.3}, {2, 1.0}}) : Scan({{6, 0.3}});
    const sensors::OdometryMeasurement o = Odom(k < 150 ? 0.02 * k : 3.0);
    for (Wander* w : {&a, &b, &c}) {
      w->OnSonar(s);
      w->OnOdometry(o);
    }
    const int64_t t = k * kStepUs;
    const kinematics::Twist ta = a.Command(t), tb = b.Command(t), tc = c.Command(t);
    ASSERT_EQ(ta.v_mps, tb.v_mps) << "step " << k;
    ASSERT_EQ(ta.omega_radps, tb.omega_radps) << "step " << k;
    differs |= ta.omega_radps != tc.omega_radps;
  }
  EXPECT_TRUE(differs);
}

// Open floor for 60 s, the commands integrated as the robot would drive them: how far it
// got from its start, per metre driven.
double Straightness(const WanderOptions& opt, uint64_t seed) {
  Wander w(opt, Ring(), seed);
  geometry::Pose2 pose;
  double driven_m = 0.0;
  for (int64_t t = 0; t < 60000000; t += kStepUs) {
    w.OnSonar(Scan({}));
    sensors::OdometryMeasurement o;
    o.pose = pose;
    w.OnOdometry(o);
    const kinematics::Twist cmd = w.Command(t);
    pose = kinematics::IntegrateArc(pose, cmd.v_mps * kStepUs * 1e-6, cmd.omega_radps * kStepUs * 1e-6);
    driven_m += std::abs(cmd.v_mps) * kStepUs * 1e-6;
  }
  return pose.translation().norm() / driven_m;
}

// Heading hold drives straighter legs than the random curvature.
TEST(WanderTest, HeadingHoldDrivesStraightLegs) {
  WanderOptions hold;
  hold.heading_hold_gain = 1.0;
  double held = 0.0, curved = 0.0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    held += Straightness(hold, seed) / 10;
    curved += Straightness(WanderOptions{}, seed) / 10;
  }
  EXPECT_GT(held, 0.85);  // 0.91 when written
  EXPECT_GT(held - curved, 0.1) << curved;  // 0.74
}

// After wall_follow_after_s of wandering it follows a wall for wall_follow_s: away from it
// when too close, toward its side when the wall ends (round a corner, out through a door),
// turning away on the spot when the front is blocked; then it wanders again.
TEST(WanderTest, FollowsAWallForAWhileThenWandersAgain) {
  WanderOptions opt;
  opt.wall_follow_after_s = 1.0;
  opt.wall_follow_s = 2.0;
  Wander w(opt, Ring(), 3);
  w.OnOdometry(Odom(0.0));
  int64_t t = 0;
  for (; !w.following_wall() && t < 5000000; t += kStepUs) w.Command(t);
  ASSERT_TRUE(w.following_wall());
  EXPECT_NEAR(t * 1e-6, 1.1, 0.11);
  const int s = w.wall_side();
  const int side_sonar = s > 0 ? 2 : 6, diag_sonar = s > 0 ? 1 : 7;
  w.OnSonar(Scan({{side_sonar, 0.15}, {diag_sonar, 0.3}}));  // 0.3 m from the centre: too close
  kinematics::Twist cmd = w.Command(t);
  EXPECT_GT(cmd.v_mps, 0.0);
  EXPECT_LT(s * cmd.omega_radps, 0.0) << "turns away from the wall";
  w.OnSonar(Scan({{side_sonar, 0.30}, {diag_sonar, 0.48}}));  // 0.45 m: on track
  EXPECT_NEAR(w.Command(t += kStepUs).omega_radps, 0.0, 0.1);
  w.OnSonar(Scan({}));  // the wall ended
  EXPECT_GT(s * w.Command(t += kStepUs).omega_radps, 0.0) << "turns toward where the wall was";
  w.OnSonar(Scan({{0, 0.2}}));  // blocked ahead
  cmd = w.Command(t += kStepUs);
  EXPECT_EQ(cmd.v_mps, 0.0);
  EXPECT_EQ(s * cmd.omega_radps, -opt.turn_omega_radps);
  w.OnSonar(Scan({}));
  for (int k = 0; k < 25; ++k) w.Command(t += kStepUs);
  EXPECT_FALSE(w.following_wall());
}

}  // namespace
}  // namespace sonarfleet::control
