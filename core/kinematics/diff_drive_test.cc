// Differential drive: wheel speeds <-> twist, arc integration, and tick odometry
// against the true arc within the bound that encoder quantization allows.
#include "core/kinematics/diff_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::kinematics {
namespace {

using geometry::Pose2;

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

void ExpectPoseNear(const Pose2& a, const Pose2& b, double tol_m, double tol_rad) {
  EXPECT_NEAR(a.x, b.x, tol_m);
  EXPECT_NEAR(a.y, b.y, tol_m);
  EXPECT_NEAR(AngleDiff(a.theta, b.theta), 0.0, tol_rad);
}

DiffDriveParams Unequal() {
  DiffDriveParams p;
  p.wheel_radius_left_m = 0.035;
  p.wheel_radius_right_m = 0.0362;
  p.baseline_m = 0.27;
  p.ticks_per_revolution = 1440;
  return p;
}

TEST(DiffDriveTest, WheelSpeedsKnownValues) {
  DiffDriveParams p;  // r = 0.035, b = 0.25
  const WheelSpeeds straight = ToWheelSpeeds(p, {0.35, 0.0});
  EXPECT_NEAR(straight.left_radps, 10.0, 1e-12);
  EXPECT_NEAR(straight.right_radps, 10.0, 1e-12);
  // Spin in place, counter-clockwise: left wheel backwards, right forwards, each
  // rim moving at omega * b / 2.
  const WheelSpeeds spin = ToWheelSpeeds(p, {0.0, 1.4});
  EXPECT_NEAR(spin.left_radps, -1.4 * 0.125 / 0.035, 1e-12);
  EXPECT_NEAR(spin.right_radps, 1.4 * 0.125 / 0.035, 1e-12);
}

TEST(DiffDriveTest, TwistRoundTripWithUnequalRadii) {
  const DiffDriveParams p = Unequal();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> v(-1.0, 1.0), w(-3.0, 3.0);
  for (int i = 0; i < 1000; ++i) {
    const Twist t{v(rng), w(rng)};
    const WheelSpeeds ws = ToWheelSpeeds(p, t);
    // Rim speeds, not angular speeds, are what must match the twist.
    EXPECT_NEAR(0.5 * (ws.left_radps * p.wheel_radius_left_m + ws.right_radps * p.wheel_radius_right_m), t.v_mps,
                1e-12);
    const Twist back = ToTwist(p, ws);
    EXPECT_NEAR(back.v_mps, t.v_mps, 1e-12);
    EXPECT_NEAR(back.omega_radps, t.omega_radps, 1e-12);
    const WheelSpeeds again = ToWheelSpeeds(p, back);
    EXPECT_NEAR(again.left_radps, ws.left_radps, 1e-10);
    EXPECT_NEAR(again.right_radps, ws.right_radps, 1e-10);
  }
  // Equal wheel angular speeds on unequal wheels drive a curve towards the smaller wheel.
  const Twist t = ToTwist(p, {10.0, 10.0});
  EXPECT_NEAR(t.omega_radps, 10.0 * (0.0362 - 0.035) / 0.27, 1e-12);
  EXPECT_GT(t.omega_radps, 0.0);
}

TEST(IntegrateArcTest, StraightAndQuarterCircle) {
  const Pose2 start(1.0, 2.0, M_PI / 2);
  ExpectPoseNear(IntegrateArc(start, 0.5, 0.0), Pose2(1.0, 2.5, M_PI / 2), 1e-12, 1e-12);
  ExpectPoseNear(IntegrateArc(start, -0.5, 0.0), Pose2(1.0, 1.5, M_PI / 2), 1e-12, 1e-12);
  // Quarter circle of radius R to the left: (R, R) in the start frame.
  const double R = 0.8;
  ExpectPoseNear(IntegrateArc(Pose2(), M_PI / 2 * R, M_PI / 2), Pose2(R, R, M_PI / 2), 1e-12, 1e-12);
  ExpectPoseNear(IntegrateArc(start, M_PI / 2 * R, M_PI / 2), start * Pose2(R, R, M_PI / 2), 1e-12, 1e-12);
  // Turning on the spot.
  ExpectPoseNear(IntegrateArc(start, 0.0, -1.0), Pose2(1.0, 2.0, M_PI / 2 - 1.0), 1e-12, 1e-12);
}

TEST(IntegrateArcTest, FullCircleReturnsToStart) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> xy(-5, 5), th(-M_PI, M_PI), radius(0.05, 3.0);
  for (int i = 0; i < 100; ++i) {
    const Pose2 start(xy(rng), xy(rng), th(rng));
    const double R = radius(rng);
    const double sign = i % 2 ? 1.0 : -1.0;  // left and right turns
    // In one piece.
    ExpectPoseNear(IntegrateArc(start, 2 * M_PI * R, sign * 2 * M_PI), start, 1e-9, 1e-12);
    // And in N pieces: rounding accumulates to ~N * 1e-16 * |pose|.
    Pose2 p = start;
    const int n = 360;
    for (int k = 0; k < n; ++k) p = IntegrateArc(p, 2 * M_PI * R / n, sign * 2 * M_PI / n);
    ExpectPoseNear(p, start, 1e-9, 1e-9);
    // Half way round: the opposite side of the circle, heading reversed.
    Pose2 half = start;
    for (int k = 0; k < n / 2; ++k) half = IntegrateArc(half, 2 * M_PI * R / n, sign * 2 * M_PI / n);
    ExpectPoseNear(half, start * Pose2(0.0, sign * 2 * R, M_PI), 1e-9, 1e-9);
  }
}

TEST(IntegrateArcTest, AccurateForTinyTurns) {
  // Lateral offset of an arc of length ds turning by dtheta: ds (1 - cos dtheta) / dtheta,
  // evaluated without cancellation as 2 ds sin^2(dtheta / 2) / dtheta. A straight step with a
  // tiny heading change (the usual odometry step) must keep it to ~ulp accuracy; 1e-6
  // relative is loose.
  for (double dth : {1e-12, 0.9e-9, 1.1e-9, 5e-9, 1e-8, 2e-8, 1e-7, 1e-6, 1e-4, 1e-2}) {
    const Pose2 p = IntegrateArc(Pose2(), 1.0, dth);
    const double y_ref = 2.0 * std::sin(dth / 2) * std::sin(dth / 2) / dth;
    EXPECT_NEAR(p.y, y_ref, 1e-6 * y_ref) << "dtheta " << dth;
    EXPECT_NEAR(p.x, std::sin(dth) / dth, 1e-12) << "dtheta " << dth;
  }
}

TEST(IntegrateWheelsTest, MatchesArcOfTheRimDistances) {
  const DiffDriveParams p = Unequal();
  const Pose2 start(0.3, -0.2, 0.4);
  // Both wheels one radian: rims travel r_l and r_r.
  const Pose2 end = IntegrateWheels(start, p, 1.0, 1.0);
  const double sl = p.wheel_radius_left_m, sr = p.wheel_radius_right_m;
  ExpectPoseNear(end, IntegrateArc(start, 0.5 * (sl + sr), (sr - sl) / p.baseline_m), 1e-15, 1e-15);
  // Opposite rotations that cancel the rim distances: pure rotation.
  const double phi = 2.0;
  const Pose2 spin = IntegrateWheels(start, p, -phi / sl, phi / sr);
  ExpectPoseNear(spin, Pose2(0.3, -0.2, 0.4 + 2 * phi / p.baseline_m), 1e-12, 1e-12);
}

// Drives the nominal robot along a constant twist for `duration_s`, feeding floor-quantized
// cumulative ticks to TickOdometry at `rate_hz`.
struct TickRun {
  Pose2 odometry;
  Pose2 truth;
};

TickRun RunTicks(const DiffDriveParams& p, const Twist& twist, double duration_s, double rate_hz) {
  const WheelSpeeds w = ToWheelSpeeds(p, twist);
  const double rad_per_tick = 2 * M_PI / p.ticks_per_revolution;
  TickOdometry odo(p);
  const int steps = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int k = 0; k <= steps; ++k) {
    const double t = k / rate_hz;
    odo.Update(static_cast<int64_t>(std::floor(w.left_radps * t / rad_per_tick)),
               static_cast<int64_t>(std::floor(w.right_radps * t / rad_per_tick)));
  }
  const double T = steps / rate_hz;
  return {odo.pose(), IntegrateArc(Pose2(), twist.v_mps * T, twist.omega_radps * T)};
}

TEST(TickOdometryTest, FirstUpdateOnlyLatches) {
  TickOdometry odo(Unequal());
  EXPECT_EQ(odo.Update(123456, -98765).ToVector(), Eigen::Vector3d::Zero());
  // Then only differences count.
  const Pose2 p = odo.Update(123456 + 1440, -98765 + 1440);
  const DiffDriveParams q = Unequal();
  ExpectPoseNear(p, IntegrateWheels(Pose2(), q, 2 * M_PI, 2 * M_PI), 1e-12, 1e-12);
}

TEST(TickOdometryTest, ResetMovesThePoseButKeepsTheTickReference) {
  const DiffDriveParams p = Unequal();
  TickOdometry odo(p);
  odo.Update(100, 100);
  odo.Reset(Pose2(5.0, 5.0, 1.0));
  EXPECT_EQ(odo.pose().x, 5.0);
  const Pose2 after = odo.Update(100 + 720, 100 + 720);
  ExpectPoseNear(after, IntegrateWheels(Pose2(5.0, 5.0, 1.0), p, M_PI, M_PI), 1e-12, 1e-12);
}

TEST(TickOdometryTest, ApproximatesTheTrueArcWithinTheQuantizationBound) {
  // Quantization bound. Each cumulative count is floor(phi / delta), delta = 2 pi / N, so
  // it is short of the true angle by less than one tick, at every sample and at the end.
  //  - Heading is a telescoping sum of (r_r dn_r - r_l dn_l) delta / b, so its error at
  //    every sample is below e_th = delta (r_l + r_r) / b.
  //  - Path length telescopes the same way: error below e_s = delta (r_l + r_r) / 2.
  //  - Position: summing the step errors by parts gives at most e_s (2 + |Theta|) from
  //    the length errors (Theta = total turn) plus L e_th from the heading errors along a
  //    path of length L.
  const DiffDriveParams p = Unequal();
  const double delta = 2 * M_PI / p.ticks_per_revolution;
  const double e_th = delta * (p.wheel_radius_left_m + p.wheel_radius_right_m) / p.baseline_m;
  const double e_s = delta * (p.wheel_radius_left_m + p.wheel_radius_right_m) / 2;
  struct Case {
    Twist twist;
    double duration_s;
    double rate_hz;
  };
  const Case cases[] = {
      {{0.3, 0.0}, 10.0, 50.0},    // straight
      {{0.3, 0.5}, 10.0, 100.0},   // left arc, 5 rad
      {{0.2, -1.1}, 8.0, 20.0},    // right arc, several loops
      {{-0.25, 0.3}, 6.0, 100.0},  // reversing
      {{0.0, 1.5}, 4.0, 50.0},     // turning in place
  };
  for (const Case& c : cases) {
    const TickRun run = RunTicks(p, c.twist, c.duration_s, c.rate_hz);
    const double L = std::abs(c.twist.v_mps) * c.duration_s;
    const double Theta = std::abs(c.twist.omega_radps) * c.duration_s;
    const double bound_m = e_s * (2 + Theta) + L * e_th;
    SCOPED_TRACE(::testing::Message() << "v " << c.twist.v_mps << " w " << c.twist.omega_radps);
    EXPECT_NEAR(AngleDiff(run.odometry.theta, run.truth.theta), 0.0, e_th);
    EXPECT_LT((run.odometry.translation() - run.truth.translation()).norm(), bound_m);
    // Not trivially close to nothing: the run did go somewhere.
    EXPECT_GT(run.truth.translation().norm() + Theta, 0.5);
  }
}

TEST(TickOdometryTest, WrongTickScaleIsCaught) {
  // The bound above is tight enough to notice a firmware using the wrong tick count.
  DiffDriveParams truth = Unequal();
  DiffDriveParams wrong = truth;
  wrong.ticks_per_revolution = 1400;
  const Twist twist{0.3, 0.0};
  const WheelSpeeds w = ToWheelSpeeds(truth, twist);
  const double rad_per_tick = 2 * M_PI / truth.ticks_per_revolution;
  TickOdometry odo(wrong);
  for (int k = 0; k <= 500; ++k) {
    const double t = k / 50.0;
    odo.Update(static_cast<int64_t>(std::floor(w.left_radps * t / rad_per_tick)),
               static_cast<int64_t>(std::floor(w.right_radps * t / rad_per_tick)));
  }
  // 3 m driven, read as 3 * 1440 / 1400 m.
  EXPECT_NEAR(odo.pose().translation().norm(), 3.0 * 1440.0 / 1400.0, 0.01);
}

}  // namespace
}  // namespace sonarfleet::kinematics
