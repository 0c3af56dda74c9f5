#include "sim/engine/localization_run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace sonarfleet::sim {
namespace {

// Closed loop in the simulated classroom: the simulator's sonar model against the
// filter's table model, real odometry errors (slip, encoder quantization, the robots'
// true parameters differ from the nominal ones). Figures over many runs come from
// scripts/eval localize-sim; here a few seeds must converge, be accurate and recover
// from a kidnapping.
TEST(LocalizationRun, ClassroomGlobalLocalizationAndKidnapping) {
  auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
  ASSERT_TRUE(world.ok()) << world.error();
  auto table = std::make_shared<const localization::SonarRangeTable>(SonarGroundTruthMap(*world),
                                                                     world->robots[0].nominal.sonar.model);
  int converged = 0, recovered = 0, runs = 0;
  double sum_sq_m = 0, sum_sq_deg = 0;
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    LocalizationRunOptions o;
    o.seed = seed;
    const LocalizationRunResult r = RunLocalization(*world, table, o);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ++runs;
    converged += r.converged;
    recovered += r.kidnap_recovered;
    if (!r.converged) continue;
    EXPECT_LT(r.travel_to_converge_m, 15.0);
    EXPECT_LE(r.false_localized_before_kidnap, r.updates_before_kidnap / 50);
    sum_sq_m += r.rmse_m * r.rmse_m;
    sum_sq_deg += r.rmse_deg * r.rmse_deg;
  }
  EXPECT_EQ(converged, runs);
  EXPECT_GE(recovered, runs - 1);
  // The floors (0.10 m, 3 deg) are over 20 runs (scripts/eval localize-sim); over
  // these 5 the sampling spread of a run's RMSE (about +-40 % here) gets a 20 % margin.
  EXPECT_LT(std::sqrt(sum_sq_m / std::max(1, converged)), 0.12);
  EXPECT_LT(std::sqrt(sum_sq_deg / std::max(1, converged)), 3.6);
}

}  // namespace
}  // namespace sonarfleet::sim
