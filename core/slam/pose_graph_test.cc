#include "core/slam/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

// A 10 x 10 m square driven once, 1 m per step, 90 deg turns at the corners: 40 steps back to
// the start (node 40 = node 0).
std::vector<Pose2> Square() {
  std::vector<Pose2> truth;
  Pose2 p;
  for (int k = 0; k <= 40; ++k) {
    truth.push_back(p);
    p = p * Pose2(1.0, 0.0, (k + 1) % 10 == 0 ? M_PI / 2 : 0.0);
  }
  return truth;
}

constexpr double kSigmaM = 0.02, kSigmaRad = 0.005;

// Odometry edges with a heading bias of 0.6 deg per step (24 deg over the loop) and noise;
// nodes initialised by chaining them. Loop edges: exact, between the last steps and the first.
PoseGraph DriftingSquare(const std::vector<Pose2>& truth, PoseGraphOptions options = {}) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  PoseGraph g(options);
  g.AddNode(truth[0]);
  const Eigen::Matrix3d info =
      Eigen::Vector3d(1 / (kSigmaM * kSigmaM), 1 / (kSigmaM * kSigmaM), 1 / (kSigmaRad * kSigmaRad)).asDiagonal();
  for (size_t k = 1; k < truth.size(); ++k) {
    PoseGraphEdge e;
    e.from = static_cast<int>(k) - 1;
    e.measurement = geometry::Between(truth[k - 1], truth[k]) *
                    Pose2(kSigmaM * n(rng), kSigmaM * n(rng), 0.6 * M_PI / 180 + kSigmaRad * n(rng));
    e.to = g.AddNode(g.pose(e.from) * e.measurement);
    e.information = info;
    g.AddEdge(e);
  }
  for (int k : {38, 39, 40}) {
    for (int j : {0, 1}) {
      PoseGraphEdge e;
      e.from = j;
      e.to = k;
      e.measurement = geometry::Between(truth[j], truth[k]);
      e.information = info;
      e.loop = true;
      g.AddEdge(e);
    }
  }
  return g;
}

double MaxError(const PoseGraph& g, const std::vector<Pose2>& truth) {
  double worst = 0;
  for (size_t k = 0; k < truth.size(); ++k)
    worst = std::max(worst, (g.pose(static_cast<int>(k)).translation() - truth[k].translation()).norm());
  return worst;
}

TEST(PoseGraph, LoopWithDriftIsCorrected) {
  const auto truth = Square();
  PoseGraph g = DriftingSquare(truth);
  const double before = MaxError(g, truth);
  ASSERT_GT(before, 2.0);  // 24 deg of heading drift over a 40 m loop
  const PoseGraphSummary s = g.Optimize();
  const double after = MaxError(g, truth);
  std::printf("max position error: %.3f m before, %.3f m after (%d iterations)\n", before, after, s.iterations);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_chi2, s.initial_chi2);
  EXPECT_EQ(s.loops_rejected, 0);
  EXPECT_EQ(s.loops_active, 6);
  // What is left is the odometry noise spread around the loop: a random walk of 40 steps of
  // 2 cm and 0.3 deg is about 0.15 m at the far corner; the drift itself is gone.
  EXPECT_LT(after, 0.25);
  EXPECT_LT(after, before / 10);
  // The first node is fixed.
  EXPECT_DOUBLE_EQ(g.pose(0).x, 0.0);
  EXPECT_DOUBLE_EQ(g.pose(0).y, 0.0);
  EXPECT_DOUBLE_EQ(g.pose(0).theta, 0.0);
  for (const auto& e : g.edges()) EXPECT_LT(g.EdgeChi2(e), PoseGraphOptions().loop_chi2_gate);
}

// A false closure (node 25 said to be 0.5 m from node 5: they are 10 m apart) among the
// good ones is switched off by the gate and the loop is corrected as without it.
TEST(PoseGraph, WrongClosureIsRejected) {
  const auto truth = Square();
  PoseGraph g = DriftingSquare(truth);
  PoseGraphEdge bad;
  bad.from = 5;
  bad.to = 25;
  bad.measurement = Pose2(0.5, 0.0, 0.1);
  bad.information = Eigen::Vector3d(1 / (kSigmaM * kSigmaM), 1 / (kSigmaM * kSigmaM), 1 / (kSigmaRad * kSigmaRad))
                        .asDiagonal();
  bad.loop = true;
  g.AddEdge(bad);
  const PoseGraphSummary s = g.Optimize();
  EXPECT_EQ(s.loops_rejected, 1);
  EXPECT_FALSE(g.edges().back().active);
  for (size_t i = 0; i + 1 < g.edges().size(); ++i) EXPECT_TRUE(g.edges()[i].active) << "edge " << i;
  EXPECT_LT(MaxError(g, truth), 0.25);
}

// Without the gate the Cauchy kernel alone limits the false closure's pull: the map is
// far less damaged than with plain least squares.
TEST(PoseGraph, CauchyKernelDownweightsWrongClosure) {
  const auto truth = Square();
  double error[2];
  for (int robust = 0; robust < 2; ++robust) {
    PoseGraphOptions o;
    o.max_rejection_rounds = 0;
    o.loop_kernel_width = robust ? 3.0 : 0.0;  // 0: no kernel
    PoseGraph g = DriftingSquare(truth, o);
    PoseGraphEdge bad;
    bad.from = 5;
    bad.to = 25;
    bad.measurement = Pose2(0.5, 0.0, 0.1);
    bad.information = Eigen::Vector3d(2500, 2500, 40000).asDiagonal();
    bad.loop = true;
    g.AddEdge(bad);
    g.Optimize();
    error[robust] = MaxError(g, truth);
  }
  std::printf("max position error with the false closure: %.3f m least squares, %.3f m Cauchy\n", error[0], error[1]);
  EXPECT_GT(error[0], 2.0);  // least squares folds the square
  EXPECT_LT(error[1], 0.5 * error[0]);
}

TEST(PoseGraph, SingleNodeAndChainWithoutLoopsStayPut) {
  PoseGraph one;
  one.AddNode(Pose2(1, 2, 0.3));
  const PoseGraphSummary s = one.Optimize();
  EXPECT_TRUE(s.converged);
  EXPECT_DOUBLE_EQ(one.pose(0).x, 1.0);
  // A consistent chain is already optimal: nothing moves.
  const auto truth = Square();
  PoseGraph chain;
  chain.AddNode(truth[0]);
  for (size_t k = 1; k < truth.size(); ++k) {
    PoseGraphEdge e;
    e.from = static_cast<int>(k) - 1;
    e.measurement = geometry::Between(truth[k - 1], truth[k]);
    e.to = chain.AddNode(truth[k]);
    chain.AddEdge(e);
  }
  chain.Optimize();
  EXPECT_LT(MaxError(chain, truth), 1e-9);
}

}  // namespace
}  // namespace sonarfleet::slam
