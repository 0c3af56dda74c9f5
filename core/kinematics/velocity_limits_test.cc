// LimitTwist: speed clamps and acceleration limits per step.
#include "core/kinematics/velocity_limits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace sonarfleet::kinematics {
namespace {

MotionLimits Limits() {
  MotionLimits l;
  l.max_v_mps = 0.5;
  l.max_omega_radps = 2.0;
  l.max_accel_mps2 = 1.0;
  l.max_alpha_radps2 = 4.0;
  return l;
}

TEST(LimitTwistTest, ReachableTargetIsReturnedExactly) {
  const Twist out = LimitTwist(Limits(), {0.2, 0.1}, {0.25, -0.2}, 0.1);
  EXPECT_DOUBLE_EQ(out.v_mps, 0.25);
  EXPECT_DOUBLE_EQ(out.omega_radps, -0.2);
}

TEST(LimitTwistTest, RampsUpAtTheAccelerationLimitThenHoldsTheSpeedLimit) {
  const MotionLimits l = Limits();
  const double dt = 0.1;
  Twist cur;
  const Twist target{2.0, -10.0};  // beyond both speed limits
  for (int k = 1; k <= 10; ++k) {
    cur = LimitTwist(l, cur, target, dt);
    EXPECT_NEAR(cur.v_mps, std::min(0.5, k * l.max_accel_mps2 * dt), 1e-12) << "step " << k;
    EXPECT_NEAR(cur.omega_radps, -std::min(2.0, k * l.max_alpha_radps2 * dt), 1e-12) << "step " << k;
  }
  EXPECT_DOUBLE_EQ(cur.v_mps, 0.5);
  EXPECT_DOUBLE_EQ(cur.omega_radps, -2.0);
}

TEST(LimitTwistTest, BrakesAtTheAccelerationLimit) {
  const MotionLimits l = Limits();
  // Full reverse from full forward takes 2 * 0.5 / 1.0 = 1 s.
  Twist cur{0.5, 2.0};
  int steps = 0;
  while (cur.v_mps > -0.5 + 1e-12 && steps < 100) {
    const Twist next = LimitTwist(l, cur, {-0.5, -2.0}, 0.05);
    EXPECT_NEAR(cur.v_mps - next.v_mps, std::min(0.05, cur.v_mps + 0.5), 1e-12);
    cur = next;
    ++steps;
  }
  EXPECT_EQ(steps, 20);
  EXPECT_NEAR(cur.omega_radps, -2.0, 1e-12);  // 4 rad/s over 4 rad/s^2: also 1 s
}

TEST(LimitTwistTest, ZeroStepKeepsTheCurrentTwist) {
  const Twist out = LimitTwist(Limits(), {0.3, -1.0}, {0.0, 0.0}, 0.0);
  EXPECT_DOUBLE_EQ(out.v_mps, 0.3);
  EXPECT_DOUBLE_EQ(out.omega_radps, -1.0);
}

TEST(LimitTwistTest, RandomStepsRespectEveryLimit) {
  const MotionLimits l = Limits();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> v(-1.0, 1.0), w(-4.0, 4.0), dt(0.0, 0.2);
  Twist cur;
  for (int i = 0; i < 10000; ++i) {
    const Twist target{v(rng), w(rng)};
    const double step = dt(rng);
    const Twist next = LimitTwist(l, cur, target, step);
    // Acceleration limits (with rounding slack on the sum).
    ASSERT_LE(std::abs(next.v_mps - cur.v_mps), l.max_accel_mps2 * step + 1e-12);
    ASSERT_LE(std::abs(next.omega_radps - cur.omega_radps), l.max_alpha_radps2 * step + 1e-12);
    // Speed limits hold once inside them (the walk starts at rest).
    ASSERT_LE(std::abs(next.v_mps), l.max_v_mps + 1e-12);
    ASSERT_LE(std::abs(next.omega_radps), l.max_omega_radps + 1e-12);
    // Never moves away from the clamped target, never overshoots it.
    const double tv = std::clamp(target.v_mps, -l.max_v_mps, l.max_v_mps);
    ASSERT_LE(std::abs(next.v_mps - tv), std::abs(cur.v_mps - tv) + 1e-12);
    ASSERT_GE((next.v_mps - cur.v_mps) * (tv - cur.v_mps), -1e-15);
    cur = next;
  }
}

TEST(LimitTwistTest, FromBeyondTheSpeedLimitDeceleratesGradually) {
  // Limits can shrink while moving (a new config): slow down at the acceleration limit
  // instead of jumping to the new maximum.
  const Twist out = LimitTwist(Limits(), {1.0, 3.0}, {1.0, 3.0}, 0.1);
  EXPECT_NEAR(out.v_mps, 0.9, 1e-12);
  EXPECT_NEAR(out.omega_radps, 2.6, 1e-12);
}

TEST(CapForwardSpeedTest, CapsTheSpeedOnTheSameArc) {
  const Twist out = CapForwardSpeed({0.4, 0.8}, 0.1);
  EXPECT_DOUBLE_EQ(out.v_mps, 0.1);
  EXPECT_DOUBLE_EQ(out.omega_radps, 0.2) << "curvature 2 /m kept";
  EXPECT_DOUBLE_EQ(CapForwardSpeed({-0.4, 0.8}, 0.1).v_mps, -0.1) << "backing up too";
  EXPECT_DOUBLE_EQ(CapForwardSpeed({0.0, 1.5}, 0.1).omega_radps, 1.5) << "turning on the spot";
  EXPECT_DOUBLE_EQ(CapForwardSpeed({0.05, 0.3}, 0.1).omega_radps, 0.3) << "under the cap";
  EXPECT_DOUBLE_EQ(CapForwardSpeed({0.4, 0.8}, 0.0).v_mps, 0.4) << "no cap";
}

}  // namespace
}  // namespace sonarfleet::kinematics
