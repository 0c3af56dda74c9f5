#pragma once
// Scan-to-map matching on a MultiResolutionGrid, in two stages:
//  1. a wide correlative search (Olson 2009, "Real-time correlative scan matching") around
//     the prior: every rotation and translation of a lattice over the search window is
//     scored by the sum of the map's occupancy at the scan's endpoints on a coarse level;
//     the best few distinct candidates survive. This is what copes with the keyframed
//     logs, whose odometry is several degrees and centimetres off between scans.
//  2. Gauss-Newton (seed 001 eq. (2)-(5), Hector SLAM) from each candidate, coarse level to
//     fine, iterated at every level until the step is below a tolerance (not a fixed count),
//     with step halving when the cost rises. The candidate with the best final score wins:
//     the mean map value at the endpoints over all levels (the coarse levels smooth out
//     a fine level's noise) minus the prior penalty.
// The covariance is sigma^2 H^-1 (H = J^T J at the solution, sigma^2 the residual variance).
// A scan is degenerate when it has too few endpoints or its geometry leaves a direction
// unconstrained: the translational information of a point-to-line fit, sum n_i n_i^T over
// the scan's surface normals, has a smallest eigenvalue that is a tiny fraction of the
// largest (a featureless corridor; Zhang, Kaess, Singh 2016 on degeneracy). The map
// Hessian is not used for this because a grid's discretisation texture along a wall makes
// it look constrained when it is not. The match is poor when the mean map value at the
// endpoints is low.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/slam/multires_grid.h"

namespace sonarfleet::slam {

struct ScanMatcherOptions {
  // Correlative search (0 = skip it: Gauss-Newton from the prior only).
  double search_linear_window_m = 0.4;        // half-width in x and y around the prior
  double search_angular_window_rad = 0.52;    // half-width (about 30 deg: CSAIL odometry is 27 deg off)
  double search_angular_step_rad = 0.02;      // about the angle a 0.2 m cell subtends at 10 m
  int search_level = 2;                       // level scored by the search (clamped to the map's)
  int max_search_points = 120;                // endpoints kept (evenly spaced) for the search
  int num_candidates = 3;                     // distinct search maxima refined by Gauss-Newton
  // The search and the final choice between candidates rank by mean occupancy minus
  // prior_score_weight * 0.5 * (Mahalanobis distance to the prior)^2 (Olson 2009: map
  // likelihood times the motion prior), so a flat score along a corridor picks the prior.
  double prior_sigma_m = 0.15;
  double prior_sigma_rad = 0.2;
  double prior_score_weight = 0.05;
  // Gauss-Newton.
  int max_iterations_per_level = 40;
  double convergence_translation_m = 1e-4;    // stop a level when the step is below both
  double convergence_rotation_rad = 1e-4;
  // Weak pull towards the prior (information per m^2 and per rad^2 of the whole scan) that
  // keeps an unconstrained direction at the prior instead of drifting; 0 disables it.
  double prior_translation_weight = 20.0;
  double prior_rotation_weight = 20.0;
  // Endpoints that land, at the prior, where the map has never been observed (beyond the
  // end of a wall the laser saw only up to its maximum range) carry no information but are
  // pulled onto the known part of the map by its gradient: a robot driving along walls seen
  // to their range limit is held back every scan (measured on the calibration run: 1.2 m
  // lost in 6 s, docs/calibration.md). Such endpoints are left out of the match, per level,
  // unless fewer than min_points would remain.
  bool observed_endpoints_only = false;  // on for the calibration run (rig::SlamReferenceOptions); on the
                                         // real logs it cost 1-3 mm of 1-scan RPE (docs/calibration.md)
  // Quality flags.
  int min_points = 20;
  double degenerate_eigenvalue_ratio = 0.04;  // lambda_min / lambda_max of sum n n^T
  double normal_neighbour_max_m = 0.3;        // neighbours farther apart do not share a surface
  double poor_match_score = 0.45;             // mean map probability at the endpoints: free space
                                              // sits at 0.3-0.45 with the weak free update, every
                                              // real-log scan scores >= 0.54 (docs/slam.md)
};

struct ScanMatch {
  geometry::Pose2 pose;                                  // robot in the map frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (x, y, theta), map frame
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();     // J^T J of the map term at the solution
  double score = 0.0;          // mean finest-level map value at the endpoints, 0..1
  double search_score = 0.0;   // mean coarse occupancy of the best search candidate
  double eigenvalue_ratio = 0.0;  // of the scan's normal information (1 = isotropic, 0 = corridor)
  int iterations = 0;          // Gauss-Newton iterations, all levels, winning candidate
  int num_points = 0;
  bool converged = false;      // every level met the tolerance within its iteration limit
  bool degenerate = false;
  bool poor = false;
};

class ScanMatcher {
 public:
  explicit ScanMatcher(const ScanMatcherOptions& options = {}) : options_(options) {}
  const ScanMatcherOptions& options() const { return options_; }

  // `points` are scan endpoints in the robot frame; `prior` is the predicted robot pose.
  ScanMatch Match(const MultiResolutionGrid& map, const std::vector<Eigen::Vector2d>& points,
                  const geometry::Pose2& prior) const;

  // Mean occupancy (nearest cell) of the endpoints at `pose` on one level.
  // Sum of n n^T over the unit normals of the scan (points in beam order), from the
  // principal axis of each point and its two neighbours on either side; *num_normals counts them.
  static Eigen::Matrix2d NormalInformation(const std::vector<Eigen::Vector2d>& points, double neighbour_max_m,
                                           int* num_normals = nullptr);

  // The prior penalty above for a pose.
  double PriorPenalty(const geometry::Pose2& pose, const geometry::Pose2& prior) const;

  static double MeanOccupancy(const GridLevel& level, const std::vector<Eigen::Vector2d>& points,
                              const geometry::Pose2& pose);

 private:
  struct Candidate {
    geometry::Pose2 pose;
    double score = 0;
  };
  std::vector<Candidate> Search(const GridLevel& level, const std::vector<Eigen::Vector2d>& points,
                                const geometry::Pose2& prior) const;
  // Gauss-Newton on one level from `pose`; returns the iterations used, sets *converged.
  int Refine(const GridLevel& level, const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& prior,
             geometry::Pose2* pose, bool* converged) const;

  ScanMatcherOptions options_;
};

}  // namespace sonarfleet::slam
