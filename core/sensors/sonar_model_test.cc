// Sonar cone model: direct echoes from facing walls, silence (or late echoes) at
// grazing incidence, status classification, and the statistics of the noisy model.
#include "core/sensors/sonar_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sonarfleet::sensors {
namespace {

constexpr double kRes = 0.05;
constexpr double kDeg = M_PI / 180.0;

// A 6 m x 4 m room, walls on the border cells (inner faces at x = 0.05, 5.95, y = 0.05,
// 3.95), optionally a full-height wall whose left face is at x = 3.0.
RangeScene Room(bool middle_wall, std::vector<Segment> segments = {}) {
  grid::GridGeometry g;
  g.resolution_m = kRes;
  g.width = 120;
  g.height = 80;
  grid::OccupancyGrid occ(g);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx) {
      const bool wall = cx == 0 || cy == 0 || cx == g.width - 1 || cy == g.height - 1 || (middle_wall && cx == 60);
      occ.SetProbability(cx, cy, wall ? 0.99 : 0.01);
    }
  return RangeScene(grid::DistanceField(occ), std::move(segments));
}

// Wall ranges carry the ray caster's error, at most half a cell along the ray.
constexpr double kWallTol = 0.5 * kRes;

TEST(ExpectedSonarEchoTest, PerpendicularWallAtTwoMetres) {
  const RangeScene scene = Room(true);
  const SonarModelOptions o;
  const SonarEcho e = ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o);
  EXPECT_EQ(e.status, SonarStatus::kValid);
  EXPECT_NEAR(e.range_m, 2.0, kWallTol);
  // The cone returns its nearest echo: the axis ray; the off-axis rays are longer.
  const RayHit axis = scene.Cast({1.0, 2.0}, 0.0, o.max_range_m, SensorKind::kSonar);
  EXPECT_NEAR(e.range_m, axis.range_m, 1e-12);
}

TEST(ExpectedSonarEchoTest, ConeSeesAnObstacleOffTheAxis) {
  // A pole (disc) 12 deg off the axis, inside the 15 deg half-angle, is the nearest echo.
  RangeScene scene = Room(true);
  const double a = 12.0 * kDeg;
  const Eigen::Vector2d c = Eigen::Vector2d(1.0, 2.0) + 1.2 * Eigen::Vector2d(std::cos(a), std::sin(a));
  scene.SetDiscs({Disc{c, 0.05, 1}});
  const SonarModelOptions o;
  const SonarEcho e = ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o);
  EXPECT_EQ(e.status, SonarStatus::kValid);
  // The cone is sampled every 3 deg (11 rays over 30 deg): the ray at 12 deg passes
  // through the centre, so the nearest echo is 1.2 - 0.05.
  EXPECT_NEAR(e.range_m, 1.15, 1e-9);
  // Outside the cone (20 deg) the pole is not seen.
  const double b = 20.0 * kDeg;
  scene.SetDiscs({Disc{Eigen::Vector2d(1.0, 2.0) + 1.2 * Eigen::Vector2d(std::cos(b), std::sin(b)), 0.05, 1}});
  EXPECT_NEAR(ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o).range_m, 2.0, kWallTol);
}

TEST(ExpectedSonarEchoTest, GrazingWallBeyondCriticalPlusHalfAngleIsSilent) {
  // 1 m below the top wall's face (y = 3.95), pointing 30 deg up: the axis meets the wall
  // at 60 deg incidence > critical (25) + half-angle (15), so every ray of the cone is
  // reflected away. Without the middle wall nothing else is within 4 m inside the cone.
  const RangeScene scene = Room(false);
  const SonarModelOptions o;
  const geometry::Pose2 grazing(1.0, 2.95, 30.0 * kDeg);
  // The rays do reach the wall: the cone edge at 45 deg hits it at 1 / sin(45 deg).
  const RayHit edge = scene.Cast(grazing.translation(), 45.0 * kDeg, o.max_range_m, SensorKind::kSonar);
  ASSERT_TRUE(edge.hit);
  EXPECT_NEAR(edge.range_m, std::sqrt(2.0), kWallTol);
  const SonarEcho e = ExpectedSonarEcho(scene, grazing, o);
  EXPECT_EQ(e.status, SonarStatus::kNoEcho);
  EXPECT_EQ(e.range_m, o.max_range_m);
  // Facing the same wall: a direct echo at 1 m.
  const SonarEcho facing = ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.95, 90.0 * kDeg), o);
  EXPECT_EQ(facing.status, SonarStatus::kValid);
  EXPECT_NEAR(facing.range_m, 1.0, kWallTol);
}

TEST(ExpectedSonarEchoTest, PartlyGrazingConeEchoesFromItsFacingRays) {
  // Pointing 55 deg up: rays at 40..70 deg every 3 deg; only those above 65 deg meet the
  // wall within the 25 deg critical angle. The nearest of them is the 70 deg ray.
  const RangeScene scene = Room(false);
  const SonarModelOptions o;
  const SonarEcho e = ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.95, 55.0 * kDeg), o);
  EXPECT_EQ(e.status, SonarStatus::kValid);
  EXPECT_NEAR(e.range_m, 1.0 / std::sin(70.0 * kDeg), kWallTol);
  // Tightening the critical angle to 15 deg silences it (70 deg ray: 20 deg incidence).
  SonarModelOptions tight = o;
  tight.critical_angle_rad = 15.0 * kDeg;
  EXPECT_EQ(ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.95, 55.0 * kDeg), tight).status, SonarStatus::kNoEcho);
}

TEST(ExpectedSonarEchoTest, StatusAtTheEndsOfTheRange) {
  const RangeScene scene = Room(true);
  SonarModelOptions o;
  o.max_range_m = 1.5;
  const SonarEcho far = ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o);
  EXPECT_EQ(far.status, SonarStatus::kNoEcho);
  EXPECT_EQ(far.range_m, 1.5);
  o = SonarModelOptions();
  o.min_range_m = 0.1;
  // 5 cm in front of the wall: the reported range is at most 5 cm + half a cell < 0.1.
  const SonarEcho near = ExpectedSonarEcho(scene, geometry::Pose2(2.95, 2.0, 0.0), o);
  EXPECT_EQ(near.status, SonarStatus::kTooClose);
  EXPECT_EQ(near.range_m, 0.1);
}

TEST(ExpectedSonarEchoTest, SegmentsAndDiscs) {
  Segment glass;  // invisible to lasers, not to sonars
  glass.a = {1.5, 1.0};
  glass.b = {1.5, 3.0};
  RangeScene scene = Room(true, {glass});
  const SonarModelOptions o;
  EXPECT_NEAR(ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o).range_m, 0.5, 1e-9);
  // Behind the glass, another robot (disc 2) and the sensing robot itself (disc 9).
  scene = Room(true);
  scene.SetDiscs({Disc{{1.8, 2.0}, 0.2, 2}, Disc{{0.9, 2.0}, 0.17, 9}});
  EXPECT_NEAR(ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o, 9).range_m, 0.6, 1e-9);
  EXPECT_NEAR(ExpectedSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o, 2).range_m, 2.0, kWallTol);
}

// Options with only the effects a test looks at: no dropouts, outliers or late echoes.
SonarModelOptions Quiet() {
  SonarModelOptions o;
  o.dropout_probability = 0.0;
  o.dropout_probability_per_m = 0.0;
  o.outlier_short_probability = 0.0;
  o.outlier_long_probability = 0.0;
  o.late_echo_probability = 0.0;
  return o;
}

TEST(SimulateSonarEchoTest, RangeNoiseMatchesTheOptions) {
  // Direct echo from the wall at ~2 m, no dropouts or late echoes: each reading is
  // r0 + N(0, s), s = range_noise_std_m + range_noise_std_per_m * r0. With n draws the
  // sample mean is within 5 s / sqrt(n) of r0 and the sample std within
  // 5 s / sqrt(2 n) of s (normal theory), except with probability ~1e-6.
  const RangeScene scene = Room(true);
  SonarModelOptions o = Quiet();
  const geometry::Pose2 sensor(1.0, 2.0, 0.0);
  const double r0 = ExpectedSonarEcho(scene, sensor, o).range_m;
  const double s = o.range_noise_std_m + o.range_noise_std_per_m * r0;
  std::mt19937_64 rng(2024);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const SonarEcho e = SimulateSonarEcho(scene, sensor, o, rng);
    ASSERT_EQ(e.status, SonarStatus::kValid);
    sum += e.range_m - r0;
    sum2 += (e.range_m - r0) * (e.range_m - r0);
  }
  const double mean = sum / n;
  const double std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * s / std::sqrt(n));
  EXPECT_NEAR(std, s, 5 * s / std::sqrt(2.0 * n));
}

TEST(SimulateSonarEchoTest, DropoutRateIsBinomial) {
  const RangeScene scene = Room(true);
  SonarModelOptions o = Quiet();
  o.dropout_probability = 0.1;
  std::mt19937_64 rng(77);
  const int n = 20000;
  int dropped = 0;
  for (int i = 0; i < n; ++i) {
    const SonarEcho e = SimulateSonarEcho(scene, geometry::Pose2(1.0, 2.0, 0.0), o, rng);
    if (e.status == SonarStatus::kNoEcho) {
      ++dropped;
      EXPECT_EQ(e.range_m, o.max_range_m);
    } else {
      EXPECT_EQ(e.status, SonarStatus::kValid);
    }
  }
  // Binomial(n, p): mean n p = 2000, std sqrt(n p (1 - p)) = 42.4; allow 5 std.
  const double p = o.dropout_probability;
  EXPECT_NEAR(dropped, n * p, 5 * std::sqrt(n * p * (1 - p)));
}

TEST(SimulateSonarEchoTest, GrazingWallGivesSilenceOrLateEchoes) {
  const RangeScene scene = Room(false);
  SonarModelOptions o = Quiet();
  o.critical_angle_rad = 25.0 * kDeg;
  const geometry::Pose2 grazing(1.0, 2.95, 30.0 * kDeg);
  // Nearest grazing hit: the cone's rays are those of CastCone (11 over +-15 deg).
  double g = 1e9;
  for (int i = 0; i < o.rays_per_cone; ++i) {
    const double a = grazing.theta - o.half_angle_rad + 2.0 * o.half_angle_rad * i / (o.rays_per_cone - 1);
    g = std::min(g, scene.Cast(grazing.translation(), a, o.max_range_m, SensorKind::kSonar).range_m);
  }
  ASSERT_NEAR(g, std::sqrt(2.0), kWallTol);

  o.late_echo_probability = 0.0;
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(SimulateSonarEcho(scene, grazing, o, rng).status, SonarStatus::kNoEcho);

  // Always a late echo: range g (1 + U(0.1, 0.8)) + noise. Every reading lies in
  // [1.1 g, 1.8 g] up to 6 noise std (over n draws: exceeded with probability ~4e-5); the
  // mean is 1.45 g within 5 std of the sample mean.
  o.late_echo_probability = 1.0;
  const int n = 20000;
  double sum = 0;
  const double s_max = o.range_noise_std_m + o.range_noise_std_per_m * 1.8 * g;
  for (int i = 0; i < n; ++i) {
    const SonarEcho e = SimulateSonarEcho(scene, grazing, o, rng);
    ASSERT_EQ(e.status, SonarStatus::kValid);
    EXPECT_GE(e.range_m, 1.1 * g - 6 * s_max);
    EXPECT_LE(e.range_m, 1.8 * g + 6 * s_max);
    sum += e.range_m;
  }
  const double var = g * g * 0.7 * 0.7 / 12 + s_max * s_max;
  EXPECT_NEAR(sum / n, 1.45 * g, 5 * std::sqrt(var / n));

  // Late echoes happen at the configured rate (binomial, 5 std).
  o.late_echo_probability = 0.25;
  int late = 0;
  for (int i = 0; i < n; ++i) late += SimulateSonarEcho(scene, grazing, o, rng).status == SonarStatus::kValid;
  EXPECT_NEAR(late, 0.25 * n, 5 * std::sqrt(n * 0.25 * 0.75));
}

TEST(SimulateSonarEchoTest, DeterministicForASeed) {
  const RangeScene scene = Room(true);
  const SonarModelOptions o;
  std::mt19937_64 a(99), b(99), c(100);
  bool any_difference = false;
  for (int i = 0; i < 200; ++i) {
    const geometry::Pose2 p(1.0, 2.0, 0.01 * i);
    const SonarEcho ea = SimulateSonarEcho(scene, p, o, a);
    const SonarEcho eb = SimulateSonarEcho(scene, p, o, b);
    const SonarEcho ec = SimulateSonarEcho(scene, p, o, c);
    ASSERT_EQ(ea.range_m, eb.range_m);
    ASSERT_EQ(ea.status, eb.status);
    any_difference |= ea.range_m != ec.range_m;
  }
  EXPECT_TRUE(any_difference);
}

}  // namespace
}  // namespace sonarfleet::sensors

namespace sonarfleet::sensors {
namespace {

TEST(SimulateSonarEchoTest, OutliersAndRangeDependentDropoutsAtTheConfiguredRates) {
  // A wall 2 m ahead (Room(true) as above). Short outliers land in [min, r0), long
  // ones in (r0, max]; dropout probability is p0 + p1 * r0. Each count is binomial:
  // within 5 std of n p.
  const RangeScene scene = Room(true);
  SonarModelOptions o = Quiet();
  o.range_noise_std_m = 0.0;
  o.range_noise_std_per_m = 0.0;
  o.outlier_short_probability = 0.02;
  o.outlier_long_probability = 0.03;
  o.dropout_probability = 0.01;
  o.dropout_probability_per_m = 0.02;
  const geometry::Pose2 sensor(1.0, 2.0, 0.0);
  const double r0 = ExpectedSonarEcho(scene, sensor, o).range_m;
  std::mt19937_64 rng(99);
  const int n = 40000;
  int dropped = 0, short_ = 0, long_ = 0;
  for (int i = 0; i < n; ++i) {
    const SonarEcho e = SimulateSonarEcho(scene, sensor, o, rng);
    if (e.status == SonarStatus::kNoEcho) {
      ++dropped;
    } else if (e.range_m < r0 - 1e-9) {
      ++short_;
      EXPECT_GE(e.range_m, o.min_range_m);
    } else if (e.range_m > r0 + 1e-9) {
      ++long_;
      EXPECT_LE(e.range_m, o.max_range_m);
    }
  }
  auto within = [&](int count, double p) { return std::abs(count - n * p) <= 5 * std::sqrt(n * p * (1 - p)); };
  const double p_drop = o.dropout_probability + o.dropout_probability_per_m * r0;
  EXPECT_TRUE(within(dropped, p_drop)) << dropped << " vs " << n * p_drop;
  EXPECT_TRUE(within(short_, (1 - p_drop) * o.outlier_short_probability)) << short_;
  EXPECT_TRUE(within(long_, (1 - p_drop) * o.outlier_long_probability)) << long_;
}

}  // namespace
}  // namespace sonarfleet::sensors
