#pragma once
// SE(2) pose graph back end for the laser SLAM front end (issue 3 item 5's drift): nodes are
// robot poses, edges relative-pose measurements z_ij = X_i^-1 X_j with an information
// matrix. Optimised by Levenberg-Marquardt on the sparse normal equations (Eigen
// SimplicialLDLT), the first node fixed. Loop edges go through a Cauchy kernel (iteratively
// reweighted) and, after convergence, loop edges whose chi2 is still above a gate are
// switched off and the graph is solved again, so a false closure cannot pull the map apart
// (Grisetti et al. 2010, "A tutorial on graph-based SLAM", eq. (30)-(36) for the error and
// its Jacobians; Agarwal et al. 2013 on robust kernels for loop closures).
// Pure core: no clocks, no I/O.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"

namespace sonarfleet::slam {

struct PoseGraphOptions {
  int max_iterations = 50;
  double convergence_step = 1e-4;     // stop when |dx|_inf (m or rad) is below this ...
  double convergence_cost = 1e-6;     // ... or the cost falls by less than this fraction
  double initial_lambda = 1e-4;       // LM damping, relative to diag(H)
  // Cauchy kernel rho(s) = c^2 log(1 + s / c^2) on loop edges, s = chi2 of the edge.
  double loop_kernel_width = 3.0;
  // After convergence, loop edges with chi2 above this are switched off and the graph
  // re-solved (at most max_rejection_rounds times). 16.27 = chi2(3 dof) at 99.9 %.
  double loop_chi2_gate = 16.27;
  int max_rejection_rounds = 3;
};

struct PoseGraphEdge {
  int from = 0;
  int to = 0;
  geometry::Pose2 measurement;                              // X_from^-1 X_to
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // of (x, y, theta) in from's frame
  bool loop = false;
  bool active = true;  // false once rejected by the chi2 gate
};

struct PoseGraphSummary {
  int iterations = 0;
  double initial_chi2 = 0;   // sum over active edges, no kernel
  double final_chi2 = 0;
  int loops_active = 0;
  int loops_rejected = 0;
  bool converged = false;
};

class PoseGraph {
 public:
  explicit PoseGraph(const PoseGraphOptions& options = {}) : options_(options) {}

  // Returns the node's index.
  int AddNode(const geometry::Pose2& initial);
  // Nodes must exist; information must be symmetric positive definite (checked by assert).
  void AddEdge(const PoseGraphEdge& edge);

  // Optimises in place; node 0 stays where it is. max_iterations < 0: the options'.
  PoseGraphSummary Optimize(int max_iterations = -1);

  // Gives every switched-off loop edge another chance (before a final optimisation).
  void ReactivateLoops();

  int num_nodes() const { return static_cast<int>(poses_.size()); }
  const std::vector<geometry::Pose2>& poses() const { return poses_; }
  const geometry::Pose2& pose(int i) const { return poses_[i]; }
  void set_pose(int i, const geometry::Pose2& p) { poses_[i] = p; }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }

  // e_ij = Log-like error (translation in the measurement's frame, wrapped angle).
  Eigen::Vector3d EdgeError(const PoseGraphEdge& e) const;
  double EdgeChi2(const PoseGraphEdge& e) const;

 private:
  double TotalCost(const std::vector<geometry::Pose2>& poses) const;
  double Chi2(const PoseGraphEdge& e, const std::vector<geometry::Pose2>& poses) const;
  int Solve(int max_iterations, bool* converged);

  PoseGraphOptions options_;
  std::vector<geometry::Pose2> poses_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace sonarfleet::slam
