#include "core/localization/sonar_range_table.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/testing/test_grids.h"
#include "core/localization/sonar_likelihood.h"

namespace sonarfleet::localization {
namespace {

// A 6 x 4 m room at 5 cm with 10 cm walls (inner faces at x = 0.1 / 5.9, y = 0.1 / 3.9).
grid::OccupancyGrid Room() { return testing_support::WalledRoom(120, 80); }

sensors::SonarModelOptions Sonar() {
  sensors::SonarModelOptions o;
  o.critical_angle_rad = 25.0 * M_PI / 180.0;
  return o;
}

TEST(SonarRangeTable, FacingWallGivesItsDistanceWithinTheTableQuantization) {
  const SonarRangeTable table(Room(), Sonar());
  // Table cell centres are 10 cm apart; the sensor may sit anywhere in its cell, so the
  // stored range is the one from the cell centre (within half a cell of the truth at
  // the query point), plus half a map cell for the wall surface and the 2 cm code step.
  const double tol = 0.05 + 0.025 + 0.02;
  struct Case {
    double x, y, theta, expected;
  } cases[] = {{3.05, 2.05, 0.0, 5.9 - 3.05}, {3.05, 2.05, M_PI, 3.05 - 0.1},
               {3.05, 2.05, M_PI / 2, 3.9 - 2.05}, {1.05, 1.05, -M_PI / 2, 1.05 - 0.1}};
  for (const auto& c : cases) {
    const uint8_t code = table.Lookup(static_cast<float>(c.x), static_cast<float>(c.y), table.HeadingBin(c.theta));
    ASSERT_LE(code, SonarRangeTable::kMaxRangeCode) << c.theta;
    EXPECT_NEAR(table.CodeToRange(code), c.expected, tol) << c.theta;
  }
}

TEST(SonarRangeTable, ConeSeesTheNearestFacingSurfaceNotTheAxisEndPoint) {
  // Pointing 40 deg off the x wall's normal from near the corner: the axis hits the wall
  // at 40 deg incidence (beyond 25 deg), but the cone's edge ray (25 deg off) faces it.
  const SonarRangeTable table(Room(), Sonar());
  const double x = 5.0, y = 2.0, theta = 40.0 * M_PI / 180.0;
  const uint8_t code = table.Lookup(static_cast<float>(x), static_cast<float>(y), table.HeadingBin(theta));
  ASSERT_LE(code, SonarRangeTable::kMaxRangeCode);
  // The nearest facing ray is the cone's edge at 25 deg: range (5.9 - 5.05) / cos(25 deg) for
  // the cell centre x = 5.05.
  EXPECT_NEAR(table.CodeToRange(code), (5.9 - 5.05) / std::cos(25.0 * M_PI / 180.0), 0.1);
}

TEST(SonarRangeTable, GrazingAndEmptyCones) {
  const SonarRangeTable table(Room(), Sonar());
  // Along the wall, 15 cm from it: every ray hits it at > 40 deg incidence or nothing.
  const uint8_t code = table.Lookup(3.05f, 0.25f, table.HeadingBin(0.0));
  EXPECT_TRUE(code == SonarRangeTable::kGrazingOnly || code <= SonarRangeTable::kMaxRangeCode);
  // Outside the map and inside walls: nothing.
  EXPECT_EQ(table.Lookup(-1.f, 1.f, 0), SonarRangeTable::kNothing);
  EXPECT_EQ(table.Lookup(0.02f, 1.f, 0), SonarRangeTable::kNothing);
}

TEST(SonarRangeTable, RobotCellsKeepTheRadiusFromWalls) {
  const SonarRangeTable table(Room(), Sonar());
  const auto& g = table.geometry();
  ASSERT_FALSE(table.robot_cells().empty());
  for (int c : table.robot_cells()) {
    const Eigen::Vector2d p = g.CellCenter(c % g.width, c / g.width);
    const double clearance = std::min({p.x() - 0.1, 5.9 - p.x(), p.y() - 0.1, 3.9 - p.y()});
    EXPECT_GE(clearance, table.options().robot_radius_m - 0.05) << p.transpose();
  }
}

TEST(SonarLikelihood, RowsAreProbabilityDistributions) {
  const SonarRangeTable table(Room(), Sonar());
  const SonarLikelihood lik(table);
  for (int code : {0, 50, 100, 200, static_cast<int>(SonarRangeTable::kGrazingOnly),
                   static_cast<int>(SonarRangeTable::kNothing)}) {
    double sum = 0;
    for (int z = 0; z < lik.columns(); ++z) sum += std::exp(lik.LogLikelihood(static_cast<uint8_t>(code), z));
    EXPECT_NEAR(sum, 1.0, 1e-5) << code;
  }
}

TEST(SonarLikelihood, PrefersTheExpectedRangeAndSilenceWhereNothingFaces) {
  const SonarRangeTable table(Room(), Sonar());
  const SonarLikelihood lik(table);
  const uint8_t at_2m = 100;  // 2 m
  const int z_2m = lik.ReadingCode(2.0, true), z_3m = lik.ReadingCode(3.0, true), silence = lik.ReadingCode(0, false);
  EXPECT_GT(lik.LogLikelihood(at_2m, z_2m), lik.LogLikelihood(at_2m, z_3m) + 5.0);
  EXPECT_GT(lik.LogLikelihood(SonarRangeTable::kGrazingOnly, silence), lik.LogLikelihood(at_2m, silence));
  // A short reading (an unmapped obstacle) is more likely than a long one past the wall.
  EXPECT_GT(lik.LogLikelihood(at_2m, lik.ReadingCode(1.0, true)), lik.LogLikelihood(at_2m, z_3m));
  EXPECT_EQ(lik.ReadingCode(9.0, true), silence) << "beyond max range reads as silence";
}

TEST(SonarRangeTable, AnEchoThatOneRayAloneSeesIsFragile) {
  // A 5 cm post (one map cell) 1.5 m from the sensor, on its 3-degree ray, the wall 2.85 m
  // behind it: at 1.5 m the post spans 2 degrees, so the neighbouring rays (7.7 cm off) miss it.
  grid::OccupancyGrid room = Room();
  room.SetProbability(90, 42, 0.99);  // centre (4.525, 2.125)
  const SonarRangeTable table(room, Sonar());
  const float x = 3.05f, y = 2.05f;  // a table cell's centre
  const int ahead = table.HeadingBin(3.0 * M_PI / 180.0);
  const uint8_t code = table.Lookup(x, y, ahead);
  ASSERT_LE(code, SonarRangeTable::kMaxRangeCode);
  // The code stays the post's range (the likelihood uses it)...
  EXPECT_NEAR(table.CodeToRange(code), std::hypot(4.525 - 3.05, 2.125 - 2.05) - 0.025, 0.03);
  // ...but it is marked fragile; the wall behind, seen by all 11 rays, is not.
  EXPECT_TRUE(table.Fragile(x, y, ahead));
  EXPECT_FALSE(table.Fragile(x, y, table.HeadingBin(M_PI)));
  EXPECT_FALSE(table.Fragile(x, y, table.HeadingBin(M_PI / 2)));
  // With robust_echo_rays = 1 nothing is fragile; the codes do not change.
  SonarRangeTableOptions one;
  one.robust_echo_rays = 1;
  const SonarRangeTable plain(room, Sonar(), one);
  EXPECT_FALSE(plain.Fragile(x, y, ahead));
  EXPECT_EQ(plain.Lookup(x, y, ahead), code);
}

}  // namespace
}  // namespace sonarfleet::localization
