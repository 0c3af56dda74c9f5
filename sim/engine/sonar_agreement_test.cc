#include "sim/engine/sonar_agreement.h"

#include <gtest/gtest.h>

namespace sonarfleet::sim {
namespace {

struct Classroom {
  World world;
  std::shared_ptr<const localization::SonarRangeTable> table;
};

const Classroom& TheClassroom() {
  static const Classroom* c = [] {
    auto world = LoadWorld(ResolveWorldPath("classroom"), {DefaultRobotsDir()});
    EXPECT_TRUE(world) << world.error();
    auto* out = new Classroom{*world, nullptr};
    out->table = std::make_shared<const localization::SonarRangeTable>(SonarGroundTruthMap(out->world),
                                                                       out->world.robots[0].nominal.sonar.model);
    return out;
  }();
  return *c;
}

SonarAgreementOptions Options(double fragile_weight) {
  SonarAgreementOptions o;
  o.poses = 2000;
  o.seed = 7;
  o.patch_m = 1.0;
  o.patch_min_readings = 100;
  o.mcl.evidence_fragile_weight = fragile_weight;
  return o;
}

// At the true pose the evidence kidnapping detector's per-reading log-likelihood ratio
// must drift down everywhere in the classroom, the desk aisles included, while 1 m off it
// drifts up. Counting fragile expected echoes (desk-top corners, posts: fewer than 3 rays)
// is what made correct robots lost among the desks (docs/sonar-posts.md).
TEST(SonarAgreementTest, EvidenceIsNegativeAtTheTruePoseEverywhereOnceFragileEchoesAreLeftOut) {
  const Classroom& c = TheClassroom();
  const SonarAgreementResult fixed = MeasureSonarAgreement(c.world, c.table, Options(0.0));
  const SonarAgreementResult counted = MeasureSonarAgreement(c.world, c.table, Options(1.0));
  ASSERT_EQ(fixed.poses, 2000);
  ASSERT_GT(fixed.poses_near_posts, 400);
  ASSERT_GT(fixed.patches, 40);
  // Agreeing readings count -0.2: at 91 % agreeing and little else the drift is below -0.1.
  EXPECT_LT(fixed.near_posts.EvidencePerReading(), -0.1);
  EXPECT_LT(fixed.all.EvidencePerReading(), -0.12);
  EXPECT_EQ(fixed.patches_not_negative, 0) << "worst " << fixed.worst_patch_evidence << " at " << fixed.worst_patch_x
                                           << ", " << fixed.worst_patch_y;
  // 1 m off, a quarter of the readings are longer (+1.6 each): clearly positive.
  EXPECT_GT(fixed.wrong_place.EvidencePerReading(), 0.3);
  // Counted, the fragile echoes halve the margin near the desks and leave patches >= 0.
  EXPECT_GT(counted.near_posts.EvidencePerReading(), fixed.near_posts.EvidencePerReading() + 0.05);
  EXPECT_GT(counted.patches_not_negative, 0);
  // The simulator's readings are the same in both (same seed): only the judgement differs.
  EXPECT_EQ(counted.all.agree, fixed.all.agree);
  // Desk legs sit inside the desk tops, whose edges the cone meets first: posts are rarely
  // the nearest echo in this world.
  EXPECT_LT(fixed.by_target[static_cast<int>(ConeTarget::kPost)].readings, fixed.all.readings / 100);
}

}  // namespace
}  // namespace sonarfleet::sim
