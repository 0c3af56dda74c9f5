// The covering drive used by map-eval: it reaches its lattice goals in the classroom without
// collisions and records every scan and true pose at the simulator's rates.
#include "sim/engine/coverage_run.h"

#include <gtest/gtest.h>


namespace sonarfleet::sim {
namespace {

TEST(CoverageRunTest, ClassroomLatticeIsCoveredAndRecorded) {
  auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  const auto ref = ReferenceRobot(world->robots[0].start);
  ASSERT_TRUE(ref.ok()) << ref.error();
  CoverageRunOptions o;
  o.goal_spacing_m = 3.0;
  const CoverageRunResult r = RunCoverage(*world, *ref, o);
  ASSERT_GT(r.goals, 3);
  EXPECT_GE(r.goals_reached, r.goals - 1);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.distance_m, 10.0);
  // Sonar groups every 25 ms, laser at 10 Hz, ground truth at 50 Hz (one sample per step
  // boundary, so +-1 at the ends).
  EXPECT_NEAR(static_cast<double>(r.sonar.size()), r.sim_time_s / 0.025, 2.0);
  EXPECT_NEAR(static_cast<double>(r.laser.size()), r.sim_time_s * 10.0, 2.0);
  EXPECT_NEAR(static_cast<double>(r.truth.size()), r.sim_time_s * 50.0, 2.0);
  for (size_t i = 1; i < r.truth.size(); ++i) ASSERT_GT(r.truth[i].utime, r.truth[i - 1].utime);
}

}  // namespace
}  // namespace sonarfleet::sim
