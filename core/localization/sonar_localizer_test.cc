#include "core/localization/sonar_localizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/test_grids.h"
#include "core/common/testing/test_robots.h"

namespace sonarfleet::localization {
namespace {

grid::OccupancyGrid Room(bool with_box) { return testing_support::TwinRoom(with_box); }

struct Drive {
  bool ever_localized = false;
  geometry::Pose2 truth;
  MclEstimate last;
  AuditCounts audits;
};

// Drives back and forth along y = 1.03 between x = 1.52 and 4.52 (12 m), the readings
// being what the range table predicts at the true pose; odometry is exact.
Drive DriveBackAndForth(bool with_box, bool audit) {
  const robot::RobotModel model = testing_support::EightSonarRing();
  auto table = std::make_shared<const SonarRangeTable>(Room(with_box), model.sonar.model);
  SonarLocalizerOptions o;
  o.audit = audit;
  o.mcl.initial_particles = 30000;
  SonarLocalizer localizer(table, model, o, 7);
  Drive d;
  int64_t utime = 0;
  for (int leg = 0; leg < 4; ++leg) {
    const double dir = leg % 2 == 0 ? 1.0 : -1.0;
    for (int k = 0; k <= 60; ++k) {
      const double x = dir > 0 ? 1.52 + 0.05 * k : 4.52 - 0.05 * k;
      d.truth = {x, 1.03, dir > 0 ? 0.0 : M_PI};
      utime += 200000;
      sensors::OdometryMeasurement odom;
      odom.utime = utime;
      odom.pose = d.truth;
      localizer.OnOdometry(odom);
      sensors::SonarScan scan;
      scan.utime = utime;
      for (const auto& m : model.sonar.mounts) {
        const geometry::Pose2 s = d.truth * m.pose;
        const uint8_t code = table->Lookup(static_cast<float>(s.x), static_cast<float>(s.y), table->HeadingBin(s.theta));
        sensors::SonarMeasurement r;
        r.index = m.index;
        r.status = code <= SonarRangeTable::kMaxRangeCode ? sensors::SonarStatus::kValid : sensors::SonarStatus::kNoEcho;
        r.range_m = r.status == sensors::SonarStatus::kValid ? table->CodeToRange(code) : 0.0;
        scan.readings.push_back(r);
      }
      localizer.OnSonar(scan);
      localizer.Update(utime);
      d.ever_localized |= localizer.estimate().state == MclState::kLocalized;
    }
  }
  d.last = localizer.estimate();
  d.audits = localizer.audit_counts();
  return d;
}

TEST(SonarLocalizerAudit, WithoutTheAuditTheFilterIsLocalizedInARoomWithATwinPlace) {
  // The premise of the next test: the filter alone commits to one of the two places.
  EXPECT_TRUE(DriveBackAndForth(false, false).ever_localized);
}

TEST(SonarLocalizerAudit, NeverLocalizedWhereTheMapHasATwinPlace) {
  const Drive d = DriveBackAndForth(false, true);
  EXPECT_FALSE(d.ever_localized);
  EXPECT_GE(d.audits.rejected, 1);
  EXPECT_EQ(d.audits.confirmed, 0);
}

TEST(SonarLocalizerAudit, LocalizedAtTheTruthOnceTheMapTellsThePlacesApart) {
  const Drive d = DriveBackAndForth(true, true);
  ASSERT_EQ(d.last.state, MclState::kLocalized);
  EXPECT_NEAR(d.last.pose.x, d.truth.x, 0.2);
  EXPECT_NEAR(d.last.pose.y, d.truth.y, 0.2);
  EXPECT_GE(d.audits.confirmed, 1);
}

}  // namespace
}  // namespace sonarfleet::localization
