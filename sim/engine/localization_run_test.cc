#include "sim/engine/localization_run.h"

#include <gtest/gtest.h>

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
  int converged = 0, recovered = 0;
  for (uint64_t seed : {1, 2, 3}) {
    LocalizationRunOptions o;
    o.seed = seed;
    const LocalizationRunResult r = RunLocalization(*world, table, o);
    SCOPED_TRACE("seed " + std::to_string(seed));
    converged += r.converged;
    recovered += r.kidnap_recovered;
    if (!r.converged) continue;
    EXPECT_LT(r.travel_to_converge_m, 15.0);
    // The accuracy floors after convergence.
    EXPECT_LT(r.rmse_m, 0.10);
    EXPECT_LT(r.rmse_deg, 3.0 * 1.5);
    EXPECT_LE(r.false_localized_before_kidnap, r.updates_before_kidnap / 50);
  }
  EXPECT_EQ(converged, 3);
  EXPECT_GE(recovered, 2);
}

}  // namespace
}  // namespace sonarfleet::sim
