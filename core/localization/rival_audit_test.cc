#include "core/localization/rival_audit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/test_grids.h"

namespace sonarfleet::localization {
namespace {

// 8 sonars on a 15 cm ring, every 45 deg.
std::vector<AuditMount> Ring() {
  std::vector<AuditMount> m;
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    m.push_back({i, {0.15 * std::cos(a), 0.15 * std::sin(a), a}});
  }
  return m;
}

sensors::SonarModelOptions Sonar() {
  sensors::SonarModelOptions o;
  o.critical_angle_rad = 25.0 * M_PI / 180.0;
  return o;
}

grid::OccupancyGrid Room(bool with_box) { return testing_support::TwinRoom(with_box); }

// Readings the table itself predicts at `pose` (a sensor that sees exactly the map).
std::vector<std::pair<int, double>> Readings(const SonarRangeTable& table, const geometry::Pose2& pose) {
  std::vector<std::pair<int, double>> out;
  for (const AuditMount& m : Ring()) {
    const geometry::Pose2 s = pose * m.pose;
    const uint8_t code = table.Lookup(static_cast<float>(s.x), static_cast<float>(s.y), table.HeadingBin(s.theta));
    out.emplace_back(m.index, code <= SonarRangeTable::kMaxRangeCode ? table.CodeToRange(code) : -1.0);
  }
  return out;
}

// Drives from (1.52, 1.03) to (4.02, 1.03) facing +x (off the table's cell edges, so the
// twin's lookups round the same way); odometry is the truth in an arbitrary fixed frame
// (the audit must only use relative motion).
RivalAudit DriveAlong(const SonarRangeTable& table, geometry::Pose2* end) {
  RivalAudit audit(RivalAuditOptions{}, Ring());
  const geometry::Pose2 odom_frame{-7.0, 3.0, 1.0};
  for (double x = 1.52; x <= 4.02 + 1e-9; x += 0.05) {
    const geometry::Pose2 truth{x, 1.03, 0.0};
    audit.AddScan(odom_frame * truth, Readings(table, truth));
    *end = truth;
  }
  return audit;
}

TEST(RivalAudit, FindsTheHalfTurnTwinOfASymmetricRoomAsGoodAsTheTruth) {
  const SonarRangeTable table(Room(false), Sonar());
  const SonarLikelihood likelihood(table);
  geometry::Pose2 truth;
  const RivalAudit audit = DriveAlong(table, &truth);
  EXPECT_NEAR(audit.history_m(), 2.5, 0.06);
  const RivalAuditResult r = audit.Audit(truth, table, likelihood);
  ASSERT_TRUE(r.valid);
  ASSERT_TRUE(r.rival.has_value());
  EXPECT_NEAR(r.estimate.x, truth.x, 0.15);
  EXPECT_NEAR(r.estimate.y, truth.y, 0.15);
  // The twin: (6 - x, 4 - y), turned by pi.
  EXPECT_NEAR(r.rival->x, 6.0 - truth.x, 0.2);
  EXPECT_NEAR(r.rival->y, 4.0 - truth.y, 0.2);
  EXPECT_NEAR(std::abs(geometry::NormalizeAngle(r.rival->theta - M_PI)), 0.0, 0.1);
  // Nothing tells them apart but the table's quantization (the twin's sensors fall at other
  // places inside their cells): a few log-likelihood units, against about 100 once the
  // readings saw the box (the tests below).
  EXPECT_NEAR(r.margin(), 0.0, 10.0) << "the twin fits as well: nothing tells them apart";
}

TEST(RivalAudit, TheTruthWinsClearlyOnceTheReadingsSawWhatBreaksTheSymmetry) {
  const SonarRangeTable table(Room(true), Sonar());
  const SonarLikelihood likelihood(table);
  geometry::Pose2 truth;
  const RivalAudit audit = DriveAlong(table, &truth);
  const RivalAuditResult r = audit.Audit(truth, table, likelihood);
  ASSERT_TRUE(r.valid);
  EXPECT_LT(r.margin(), -50.0);
}

TEST(RivalAudit, AtTheWrongTwinTheRivalIsTheTruthAndFitsClearlyBetter) {
  const SonarRangeTable table(Room(true), Sonar());
  const SonarLikelihood likelihood(table);
  geometry::Pose2 truth;
  const RivalAudit audit = DriveAlong(table, &truth);
  const geometry::Pose2 twin{6.0 - truth.x, 4.0 - truth.y, M_PI};
  const RivalAuditResult r = audit.Audit(twin, table, likelihood);
  ASSERT_TRUE(r.valid && r.rival.has_value());
  EXPECT_GT(r.margin(), 50.0);
  EXPECT_NEAR(r.rival->x, truth.x, 0.2);
  EXPECT_NEAR(r.rival->y, truth.y, 0.2);
  EXPECT_NEAR(geometry::NormalizeAngle(r.rival->theta - truth.theta), 0.0, 0.1);
}

TEST(RivalAudit, KeepsOnlyTheLastHistoryAndNothingAfterClear) {
  const SonarRangeTable table(Room(false), Sonar());
  const SonarLikelihood likelihood(table);
  RivalAuditOptions o;
  o.history_m = 1.0;
  o.min_history_readings = 0;  // by travel only (the readings' floor: below)
  RivalAudit audit(o, Ring());
  for (double x = 1.0; x <= 4.0 + 1e-9; x += 0.05) audit.AddScan({x, 1.0, 0.0}, Readings(table, {x, 1.0, 0.0}));
  EXPECT_LE(audit.history_m(), 1.0 + 1e-9);
  EXPECT_GE(audit.history_m(), 0.85);
  EXPECT_LE(audit.scans(), 11);
  audit.Clear();
  EXPECT_EQ(audit.scans(), 0);
  EXPECT_FALSE(audit.Audit({2.0, 1.0, 0.0}, table, likelihood).valid);
}

TEST(RivalAudit, SparseScansKeepEnoughReadingsToJudge) {
  // One scan of 8 readings per ~0.45 m of travel (a keyframed log): 3 m holds only 7 scans.
  const SonarRangeTable table(Room(true), Sonar());
  const SonarLikelihood likelihood(table);
  RivalAuditOptions o;
  o.min_history_readings = 96;
  RivalAudit audit(o, Ring());
  RivalAuditOptions by_travel = o;
  by_travel.min_history_readings = 0;
  RivalAudit short_audit(by_travel, Ring());
  geometry::Pose2 pose;
  for (int k = 0; k < 20; ++k) {
    pose = {1.0 + 0.15 * (k % 20), 1.0 + 0.5 * ((k / 5) % 2), 1.5 * k};  // 0.45 m of travel a scan (turning)
    audit.AddScan(pose, Readings(table, pose));
    short_audit.AddScan(pose, Readings(table, pose));
  }
  EXPECT_EQ(audit.scans(), 12);  // 96 readings, however far back they go
  EXPECT_GT(audit.history_m(), o.history_m);
  EXPECT_LT(short_audit.scans(), 12);
  EXPECT_EQ(audit.Audit(pose, table, likelihood).readings, 96);
  // A suspicion's copy keeps only the readings since the misfit: no floor there.
  EXPECT_LT(audit.Since(0.5).scans(), 12);
}

}  // namespace
}  // namespace sonarfleet::localization
