// SE(2) identities: composition and inverse, Between, Exp/Log, Interpolate,
// NormalizeAngle and the Adjoint. All poses are drawn from a seeded RNG.
#include "core/geometry/pose2.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <vector>

namespace sonarfleet::geometry {
namespace {

// Every expression below is a handful of double operations on O(1..10) values, so a
// correct implementation is accurate to ~1e-15; 1e-9 leaves room for cancellation
// without letting a wrong formula (errors of O(1)) through.
constexpr double kTol = 1e-9;

// Angle difference computed independently of NormalizeAngle (the unit under test).
double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

void ExpectPoseNear(const Pose2& actual, const Pose2& expected, double tol = kTol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(AngleDiff(actual.theta, expected.theta), 0.0, tol)
      << "theta " << actual.theta << " vs " << expected.theta;
}

std::vector<Pose2> RandomPoses(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-10.0, 10.0);
  std::uniform_real_distribution<double> th(-M_PI, M_PI);
  std::vector<Pose2> poses;
  for (int i = 0; i < n; ++i) poses.emplace_back(xy(rng), xy(rng), th(rng));
  return poses;
}

TEST(NormalizeAngleTest, KnownValues) {
  EXPECT_DOUBLE_EQ(NormalizeAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(NormalizeAngle(1.0), 1.0);
  EXPECT_DOUBLE_EQ(NormalizeAngle(-1.0), -1.0);
  EXPECT_NEAR(NormalizeAngle(2.0 * M_PI + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-2.0 * M_PI - 0.5), -0.5, 1e-12);
  EXPECT_NEAR(NormalizeAngle(100.0 * M_PI + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(NormalizeAngle(1e6), std::remainder(1e6, 2.0 * M_PI), 1e-9);
}

TEST(NormalizeAngleTest, PiMapsToMinusPi) {
  // The documented range is [-pi, pi): both ends of the circle land on -pi.
  EXPECT_DOUBLE_EQ(NormalizeAngle(M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(NormalizeAngle(-M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(NormalizeAngle(3.0 * M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(NormalizeAngle(-3.0 * M_PI), -M_PI);
}

TEST(NormalizeAngleTest, ResultIsInHalfOpenRangeAtTheSeam) {
  // Values one ulp either side of +-pi and of odd multiples of pi: the result must stay
  // in [-pi, pi) and represent the same direction.
  std::vector<double> inputs;
  for (double k : {-5.0, -3.0, -1.0, 1.0, 3.0, 5.0}) {
    const double a = k * M_PI;
    inputs.push_back(a);
    inputs.push_back(std::nextafter(a, -1e9));
    inputs.push_back(std::nextafter(a, 1e9));
  }
  inputs.push_back(-1e-300);
  inputs.push_back(-std::numeric_limits<double>::denorm_min());
  for (double a : inputs) {
    const double n = NormalizeAngle(a);
    SCOPED_TRACE(::testing::Message() << std::setprecision(17) << "input " << a << " -> " << n);
    EXPECT_GE(n, -M_PI) << "input " << a;
    EXPECT_LT(n, M_PI) << "input " << a;
    EXPECT_NEAR(AngleDiff(n, a), 0.0, 1e-12) << "input " << a;
  }
}

TEST(NormalizeAngleTest, RandomInputsStayInRangeAndKeepDirection) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-50.0, 50.0);
  for (int i = 0; i < 10000; ++i) {
    const double a = angle(rng);
    const double n = NormalizeAngle(a);
    ASSERT_GE(n, -M_PI);
    ASSERT_LT(n, M_PI);
    ASSERT_NEAR(std::cos(n), std::cos(a), 1e-12);
    ASSERT_NEAR(std::sin(n), std::sin(a), 1e-12);
  }
}

TEST(Pose2Test, ActsOnPointsAsRotationThenTranslation) {
  const Pose2 t(1.0, 2.0, M_PI / 2);
  const Eigen::Vector2d p = t * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, kTol);
  EXPECT_NEAR(p.y(), 3.0, kTol);
  const Eigen::Vector3d h = t.ToMatrix() * Eigen::Vector3d(0.3, -0.7, 1.0);
  const Eigen::Vector2d q = t * Eigen::Vector2d(0.3, -0.7);
  EXPECT_NEAR(h.x(), q.x(), kTol);
  EXPECT_NEAR(h.y(), q.y(), kTol);
}

TEST(Pose2Test, CompositionMatchesMatrixProduct) {
  const auto poses = RandomPoses(200, 1);
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[i + 1];
    ExpectPoseNear(a * b, Pose2::FromMatrix(a.ToMatrix() * b.ToMatrix()));
    ExpectPoseNear(Pose2::FromMatrix(a.ToMatrix()), a);
    ExpectPoseNear(Pose2::FromVector(a.ToVector()), a, 0.0);
  }
}

TEST(Pose2Test, InverseIdentities) {
  const auto poses = RandomPoses(200, 2);
  const Pose2 identity;
  for (size_t i = 0; i + 2 < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[i + 1];
    const Pose2& c = poses[i + 2];
    ExpectPoseNear(a * a.Inverse(), identity);
    ExpectPoseNear(a.Inverse() * a, identity);
    ExpectPoseNear(a.Inverse().Inverse(), a);
    ExpectPoseNear((a * b).Inverse(), b.Inverse() * a.Inverse());
    ExpectPoseNear((a * b) * c, a * (b * c));
    // The inverse undoes the action on points.
    const Eigen::Vector2d p(0.4, -1.3);
    const Eigen::Vector2d back = a.Inverse() * (a * p);
    EXPECT_NEAR(back.x(), p.x(), kTol);
    EXPECT_NEAR(back.y(), p.y(), kTol);
  }
}

TEST(Pose2Test, CompositionKeepsHeadingNormalized) {
  const Pose2 a(0, 0, 3.0), b(0, 0, 3.0);
  const Pose2 c = a * b;
  EXPECT_GE(c.theta, -M_PI);
  EXPECT_LT(c.theta, M_PI);
  EXPECT_NEAR(c.theta, 6.0 - 2.0 * M_PI, 1e-12);
}

TEST(Pose2Test, BetweenIsRelativeMotionInFirstFrame) {
  const auto poses = RandomPoses(100, 3);
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[i + 1];
    ExpectPoseNear(a * Between(a, b), b);
    ExpectPoseNear(Between(a, b), a.Inverse() * b);
    ExpectPoseNear(Between(a, a), Pose2());
    ExpectPoseNear(Between(b, a), Between(a, b).Inverse());
  }
  // Worked example: robot at (1, 1) facing +y sees a pose 2 m ahead of it at (0, 2 | 0).
  const Pose2 d = Between(Pose2(1, 1, M_PI / 2), Pose2(1, 3, M_PI / 2));
  ExpectPoseNear(d, Pose2(2, 0, 0));
}

TEST(Pose2Test, IsFinite) {
  EXPECT_TRUE(Pose2(1, 2, 3).IsFinite());
  EXPECT_FALSE(Pose2(std::nan(""), 0, 0).IsFinite());
  EXPECT_FALSE(Pose2(0, std::numeric_limits<double>::infinity(), 0).IsFinite());
  EXPECT_FALSE(Pose2(0, 0, std::nan("")).IsFinite());
}

TEST(ExpLogTest, KnownValues) {
  // Pure translation and pure rotation.
  ExpectPoseNear(Exp({1.5, -2.0, 0.0}), Pose2(1.5, -2.0, 0.0));
  ExpectPoseNear(Exp({0.0, 0.0, 1.0}), Pose2(0.0, 0.0, 1.0));
  // Constant twist (v = 1, w = pi/2) for unit time: a quarter circle of radius 2/pi.
  const double r = 2.0 / M_PI;
  ExpectPoseNear(Exp({1.0, 0.0, M_PI / 2}), Pose2(r, r, M_PI / 2));
  // Half circle (w = pi): radius 1/pi, so it ends a diameter 2/pi = r to the left.
  ExpectPoseNear(Exp({1.0, 0.0, M_PI}), Pose2(0.0, r, M_PI));
}

TEST(ExpLogTest, RoundTripOnRandomTangents) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> v(-5.0, 5.0);
  // |omega| < pi so that Exp's heading normalization does not alias.
  std::uniform_real_distribution<double> w(-3.1, 3.1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d xi(v(rng), v(rng), w(rng));
    const Eigen::Vector3d back = Log(Exp(xi));
    ASSERT_NEAR((back - xi).norm(), 0.0, 1e-9) << xi.transpose();
  }
  for (const Pose2& p : RandomPoses(1000, 5)) ExpectPoseNear(Exp(Log(p)), p);
}

TEST(ExpLogTest, RoundTripNearZeroRotation) {
  for (double w : {0.0, 1e-15, -1e-12, 1e-10, 1e-9, -1e-9, 2e-9, 1e-8, -3e-8, 1e-6, 1e-4}) {
    const Eigen::Vector3d xi(0.8, -0.3, w);
    const Eigen::Vector3d back = Log(Exp(xi));
    EXPECT_NEAR((back - xi).norm(), 0.0, 1e-12) << "omega " << w;
    const Pose2 p(0.8, -0.3, w);
    ExpectPoseNear(Exp(Log(p)), p, 1e-12);
  }
}

TEST(ExpLogTest, ExpIsAccurateNearZeroRotation) {
  // Exp([1, 0, w]) is the end of an arc of length 1 and curvature w:
  // y = (1 - cos w) / w = 2 sin^2(w / 2) / w (the second form has no cancellation),
  // x = sin(w) / w. Both are O(1) or O(w) smooth functions; an implementation without
  // catastrophic cancellation is accurate to a few ulps, so 1e-6 relative is loose.
  for (double w : {1e-12, 1e-10, 1e-9, 1.5e-9, 3e-9, 1e-8, 1.1e-8, 3e-8, 1e-7, 1e-6, 1e-5, 1e-3, 0.1}) {
    for (double sign : {1.0, -1.0}) {
      const double ws = sign * w;
      const Pose2 p = Exp({1.0, 0.0, ws});
      const double y_ref = 2.0 * std::sin(ws / 2) * std::sin(ws / 2) / ws;
      const double x_ref = std::sin(ws) / ws;
      EXPECT_NEAR(p.y, y_ref, 1e-6 * std::abs(y_ref)) << "omega " << ws;
      EXPECT_NEAR(p.x, x_ref, 1e-12) << "omega " << ws;
    }
  }
}

TEST(ExpLogTest, ExpComposesLikeAOneParameterSubgroup) {
  // Exp(s xi) * Exp(t xi) = Exp((s + t) xi).
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d xi(u(rng), u(rng), u(rng));
    const double s = 0.5 * (u(rng) + 1.0), t = 0.5 * (u(rng) + 1.0);
    ExpectPoseNear(Exp(s * xi) * Exp(t * xi), Exp((s + t) * xi));
  }
}

TEST(InterpolateTest, EndpointsAndMidpoint) {
  const auto poses = RandomPoses(100, 8);
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Pose2& a = poses[i];
    const Pose2& b = poses[i + 1];
    ExpectPoseNear(Interpolate(a, b, 0.0), a);
    ExpectPoseNear(Interpolate(a, b, 1.0), b);
    // The midpoint is half the relative motion: applying it twice reaches b.
    const Pose2 m = Interpolate(a, b, 0.5);
    ExpectPoseNear(m * Between(a, m), b, 1e-8);
  }
  // Straight line without rotation: plain linear interpolation.
  ExpectPoseNear(Interpolate(Pose2(0, 0, 0.3), Pose2(2.0 * std::cos(0.3), 2.0 * std::sin(0.3), 0.3), 0.25),
                 Pose2(0.5 * std::cos(0.3), 0.5 * std::sin(0.3), 0.3));
}

TEST(InterpolateTest, HeadingTakesTheShortWayAcrossPi) {
  const Pose2 a(0, 0, 3.0), b(0, 0, -3.0);  // 0.283 rad apart through pi
  const Pose2 m = Interpolate(a, b, 0.5);
  EXPECT_NEAR(std::abs(AngleDiff(m.theta, M_PI)), 0.0, 1e-12);
  const Pose2 q = Interpolate(a, b, 0.25);
  EXPECT_NEAR(AngleDiff(q.theta, 3.0 + 0.25 * (2.0 * M_PI - 6.0)), 0.0, 1e-12);
}

TEST(AdjointTest, MovesTangentsBetweenFrames) {
  // T Exp(xi) T^-1 = Exp(Ad_T xi): checked for small xi (the use for covariances)
  // and for finite xi, where the identity is still exact.
  const auto poses = RandomPoses(200, 9);
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Pose2& t : poses) {
    for (double scale : {1e-6, 1e-3, 0.5}) {
      const Eigen::Vector3d xi = scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Vector3d lhs = Adjoint(t) * xi;
      const Eigen::Vector3d rhs = Log(t * Exp(xi) * t.Inverse());
      // Poses reach 10 m, so the conjugation loses ~1e-15 * 10 / scale relative.
      EXPECT_NEAR((lhs - rhs).norm(), 0.0, 1e-12 + 1e-9 * xi.norm()) << "scale " << scale;
    }
  }
}

TEST(AdjointTest, OfIdentityIsIdentityAndComposes) {
  EXPECT_TRUE(Adjoint(Pose2()).isApprox(Eigen::Matrix3d::Identity()));
  const auto poses = RandomPoses(50, 11);
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const Eigen::Matrix3d ab = Adjoint(poses[i] * poses[i + 1]);
    const Eigen::Matrix3d a_b = Adjoint(poses[i]) * Adjoint(poses[i + 1]);
    EXPECT_NEAR((ab - a_b).norm(), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace sonarfleet::geometry
