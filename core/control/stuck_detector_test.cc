// The stuck detector on hand-made odometry: no progress under a moving command for the
// window -> stuck; progress, idle commands and rotation in place are not; the recovery
// hint backs up against the push and turns.
#include "core/control/stuck_detector.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sonarfleet::control {
namespace {

constexpr int64_t kDtUs = 50000;  // 20 Hz
constexpr double kDtS = 0.05;

TEST(StuckDetectorTest, CommandedForwardWithoutMotionIsStuckAfterTheWindow) {
  const StuckDetectorOptions o;
  StuckDetector d(o);
  const geometry::Pose2 wall(1.0, 2.0, 0.3);
  int64_t first_stuck = -1;
  for (int64_t utime = 0; utime <= 3000000; utime += kDtUs) {
    if (d.Update(utime, {0.3, 0.0}, wall) && first_stuck < 0) first_stuck = utime;
  }
  ASSERT_GE(first_stuck, 0);
  // Exactly one window after the first commanded step (the window is counted in whole
  // control periods).
  EXPECT_EQ(first_stuck, static_cast<int64_t>(o.window_s * 1e6));
}

TEST(StuckDetectorTest, MovingSlowlyButSteadilyIsNotStuck) {
  const StuckDetectorOptions o;
  StuckDetector d(o);
  // 0.04 m/s: min_translation (0.05 m) is covered every 1.25 s, within the 2 s window.
  geometry::Pose2 p;
  for (int64_t utime = 0; utime <= 10000000; utime += kDtUs) {
    EXPECT_FALSE(d.Update(utime, {0.04, 0.0}, p)) << utime;
    p.x += 0.04 * kDtS;
  }
}

TEST(StuckDetectorTest, CreepingSlowerThanTheThresholdsAllowIsStuck) {
  const StuckDetectorOptions o;
  StuckDetector d(o);
  // Told 0.3 m/s, moving 0.01 m/s (wheels slipping on a chair leg): 0.02 m per window.
  geometry::Pose2 p;
  bool stuck = false;
  for (int64_t utime = 0; utime <= 3000000; utime += kDtUs) {
    stuck = d.Update(utime, {0.3, 0.0}, p);
    p.x += 0.01 * kDtS;
  }
  EXPECT_TRUE(stuck);
}

TEST(StuckDetectorTest, RotationCountsAsProgressAndIdleCommandsRestartTheWindow) {
  const StuckDetectorOptions o;
  StuckDetector d(o);
  geometry::Pose2 p;
  for (int64_t utime = 0; utime <= 5000000; utime += kDtUs) {
    EXPECT_FALSE(d.Update(utime, {0.0, 1.0}, p));
    p.theta = geometry::NormalizeAngle(p.theta + 1.0 * kDtS);
  }
  // Standing still on purpose for longer than the window is not stuck.
  StuckDetector idle(o);
  for (int64_t utime = 0; utime <= 5000000; utime += kDtUs)
    EXPECT_FALSE(idle.Update(utime, {0.01, 0.05}, {}));
  // An idle command in between restarts the window.
  StuckDetector gap(o);
  for (int64_t utime = 0; utime <= 5000000; utime += kDtUs) {
    const bool pause = (utime / 1000000) % 2 == 1;  // 1 s on, 1 s off
    EXPECT_FALSE(gap.Update(utime, pause ? kinematics::Twist{} : kinematics::Twist{0.3, 0.0}, {}));
  }
}

TEST(StuckDetectorTest, ProgressClearsStuck) {
  const StuckDetectorOptions o;
  StuckDetector d(o);
  int64_t utime = 0;
  for (; utime <= 2500000; utime += kDtUs) d.Update(utime, {0.3, 0.0}, {});
  ASSERT_TRUE(d.stuck());
  EXPECT_GE(d.seconds_without_progress(), o.window_s);
  // Backing up moves the robot: no longer stuck.
  EXPECT_FALSE(d.Update(utime, {-0.1, 0.0}, {-o.min_translation_m, 0.0, 0.0}));
}

TEST(StuckDetectorTest, HintBacksUpAgainstThePushThenTurns) {
  StuckDetectorOptions o;
  StuckDetector forward(o);
  for (int64_t utime = 0; utime <= 2500000; utime += kDtUs) forward.Update(utime, {0.3, -0.2}, {});
  ASSERT_TRUE(forward.stuck());
  const RecoveryHint h = forward.Hint();
  EXPECT_LT(h.backup.v_mps, 0.0);
  EXPECT_LT(h.rotate.omega_radps, 0.0) << "keeps turning the way it was turning";
  EXPECT_NEAR(std::abs(h.backup.v_mps) * h.backup_duration_s, o.backup_distance_m, 1e-12);
  EXPECT_NEAR(std::abs(h.rotate.omega_radps) * h.rotate_duration_s, o.rotate_angle_rad, 1e-12);
  EXPECT_DOUBLE_EQ(h.CommandAt(0.0).v_mps, h.backup.v_mps);
  EXPECT_DOUBLE_EQ(h.CommandAt(h.backup_duration_s + 1e-3).omega_radps, h.rotate.omega_radps);
  EXPECT_DOUBLE_EQ(h.CommandAt(h.duration_s() + 1e-3).v_mps, 0.0);
  EXPECT_DOUBLE_EQ(h.CommandAt(h.duration_s() + 1e-3).omega_radps, 0.0);

  StuckDetector backward(o);
  for (int64_t utime = 0; utime <= 2500000; utime += kDtUs) backward.Update(utime, {-0.2, 0.0}, {});
  ASSERT_TRUE(backward.stuck());
  EXPECT_GT(backward.Hint().backup.v_mps, 0.0) << "stuck reversing: recover forward";
  EXPECT_GT(backward.Hint().rotate.omega_radps, 0.0);
}

}  // namespace
}  // namespace sonarfleet::control
