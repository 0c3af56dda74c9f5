#include "core/slam/pose_graph.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

// Grisetti et al. 2010 eq. (30)-(32): e = t2v(Z^-1 (X_i^-1 X_j)) with the angle wrapped, and
// its Jacobians A = de/dx_i, B = de/dx_j (x = (t, theta), additive update on each).
Eigen::Vector3d Error(const Pose2& xi, const Pose2& xj, const Pose2& z, Eigen::Matrix3d* a, Eigen::Matrix3d* b) {
  const double ci = std::cos(xi.theta), si = std::sin(xi.theta);
  const double cz = std::cos(z.theta), sz = std::sin(z.theta);
  Eigen::Matrix2d ri_t;
  ri_t << ci, si, -si, ci;
  Eigen::Matrix2d rz_t;
  rz_t << cz, sz, -sz, cz;
  const Eigen::Vector2d dt(xj.x - xi.x, xj.y - xi.y);
  Eigen::Vector3d e;
  e.head<2>() = rz_t * (ri_t * dt - z.translation());
  e.z() = geometry::NormalizeAngle(xj.theta - xi.theta - z.theta);
  if (a != nullptr) {
    Eigen::Matrix2d dri_t;  // d(R_i^T)/d(theta_i)
    dri_t << -si, ci, -ci, -si;
    a->setZero();
    a->topLeftCorner<2, 2>() = -rz_t * ri_t;
    a->block<2, 1>(0, 2) = rz_t * dri_t * dt;
    (*a)(2, 2) = -1;
    b->setZero();
    b->topLeftCorner<2, 2>() = rz_t * ri_t;
    (*b)(2, 2) = 1;
  }
  return e;
}

}  // namespace

int PoseGraph::AddNode(const Pose2& initial) {
  poses_.push_back(initial);
  return num_nodes() - 1;
}

void PoseGraph::AddEdge(const PoseGraphEdge& edge) {
  assert(edge.from >= 0 && edge.from < num_nodes() && edge.to >= 0 && edge.to < num_nodes());
  assert(edge.information.allFinite());
  edges_.push_back(edge);
}

Eigen::Vector3d PoseGraph::EdgeError(const PoseGraphEdge& e) const {
  return Error(poses_[e.from], poses_[e.to], e.measurement, nullptr, nullptr);
}

double PoseGraph::Chi2(const PoseGraphEdge& e, const std::vector<Pose2>& poses) const {
  const Eigen::Vector3d r = Error(poses[e.from], poses[e.to], e.measurement, nullptr, nullptr);
  return r.dot(e.information * r);
}

double PoseGraph::EdgeChi2(const PoseGraphEdge& e) const { return Chi2(e, poses_); }

double PoseGraph::TotalCost(const std::vector<Pose2>& poses) const {
  const double c2 = options_.loop_kernel_width * options_.loop_kernel_width;
  double cost = 0;
  for (const auto& e : edges_) {
    if (!e.active) continue;
    const double s = Chi2(e, poses);
    cost += e.loop && c2 > 0 ? c2 * std::log1p(s / c2) : s;
  }
  return cost;
}

int PoseGraph::Solve(int max_iterations, bool* converged) {
  *converged = false;
  const int n = num_nodes() - 1;  // node 0 is fixed
  if (n <= 0) {
    *converged = true;
    return 0;
  }
  const double c2 = options_.loop_kernel_width * options_.loop_kernel_width;
  double lambda = options_.initial_lambda;
  double cost = TotalCost(poses_);
  int it = 0;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  for (; it < max_iterations; ++it) {
    triplets.clear();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n);
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(3 * n);
    for (const auto& e : edges_) {
      if (!e.active) continue;
      Eigen::Matrix3d a, b;
      const Eigen::Vector3d r = Error(poses_[e.from], poses_[e.to], e.measurement, &a, &b);
      double w = 1.0;  // IRLS weight of the Cauchy kernel: rho'(s)
      if (e.loop && c2 > 0) w = 1.0 / (1.0 + r.dot(e.information * r) / c2);
      const Eigen::Matrix3d omega = w * e.information;
      const int blocks[2] = {e.from - 1, e.to - 1};
      const Eigen::Matrix3d* jac[2] = {&a, &b};
      for (int p = 0; p < 2; ++p) {
        if (blocks[p] < 0) continue;
        g.segment<3>(3 * blocks[p]) += jac[p]->transpose() * omega * r;
        for (int q = 0; q < 2; ++q) {
          if (blocks[q] < 0) continue;
          const Eigen::Matrix3d h = jac[p]->transpose() * omega * *jac[q];
          for (int u = 0; u < 3; ++u)
            for (int v = 0; v < 3; ++v) triplets.emplace_back(3 * blocks[p] + u, 3 * blocks[q] + v, h(u, v));
          if (p == q) diag.segment<3>(3 * blocks[p]) += h.diagonal();
        }
      }
    }
    bool accepted = false;
    Eigen::SparseMatrix<double> h(3 * n, 3 * n);
    for (int k = 0; k < 3 * n; ++k) triplets.emplace_back(k, k, 0.0);  // the damping's slots
    h.setFromTriplets(triplets.begin(), triplets.end());
    // The sparsity pattern is the same for every damping and iteration: order it once.
    if (it == 0) solver.analyzePattern(h);
    for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
      Eigen::SparseMatrix<double> damped = h;
      for (int k = 0; k < 3 * n; ++k) damped.coeffRef(k, k) += lambda * std::max(diag(k), 1e-9) + 1e-12;
      solver.factorize(damped);
      if (solver.info() != Eigen::Success) {
        lambda *= 10;
        continue;
      }
      const Eigen::VectorXd dx = solver.solve(-g);
      if (!dx.allFinite()) {
        lambda *= 10;
        continue;
      }
      std::vector<Pose2> next = poses_;
      for (int k = 0; k < n; ++k) {
        Pose2& p = next[k + 1];
        p = Pose2(p.x + dx(3 * k), p.y + dx(3 * k + 1), geometry::NormalizeAngle(p.theta + dx(3 * k + 2)));
      }
      const double next_cost = TotalCost(next);
      if (next_cost <= cost) {
        accepted = true;
        poses_ = std::move(next);
        const bool small = dx.lpNorm<Eigen::Infinity>() < options_.convergence_step ||
                           cost - next_cost <= options_.convergence_cost * cost;
        cost = next_cost;
        lambda = std::max(lambda / 10, 1e-12);
        if (small) {
          *converged = true;
          return it + 1;
        }
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {  // no descent left at any damping: a minimum
      *converged = true;
      return it + 1;
    }
  }
  return it;
}

void PoseGraph::ReactivateLoops() {
  for (auto& e : edges_)
    if (e.loop) e.active = true;
}

PoseGraphSummary PoseGraph::Optimize(int max_iterations) {
  if (max_iterations < 0) max_iterations = options_.max_iterations;
  PoseGraphSummary s;
  for (const auto& e : edges_)
    if (e.active) s.initial_chi2 += Chi2(e, poses_);
  for (int round = 0;; ++round) {
    bool converged = false;
    s.iterations += Solve(max_iterations, &converged);
    s.converged = converged;
    // The gate only judges a converged graph (an unconverged one blames good closures).
    if (round >= options_.max_rejection_rounds || !converged) break;
    // Switch off the loop edges above the gate. With the Cauchy kernel a false closure
    // pulls little on the good ones, so they stay under it.
    int rejected = 0;
    for (auto& e : edges_) {
      if (!e.loop || !e.active || Chi2(e, poses_) <= options_.loop_chi2_gate) continue;
      e.active = false;
      ++rejected;
    }
    if (rejected == 0) break;
  }
  for (const auto& e : edges_) {
    if (!e.loop) continue;
    if (e.active) ++s.loops_active;
    else ++s.loops_rejected;
    if (e.active) s.final_chi2 += Chi2(e, poses_);
  }
  for (const auto& e : edges_)
    if (e.active && !e.loop) s.final_chi2 += Chi2(e, poses_);
  return s;
}

}  // namespace sonarfleet::slam
