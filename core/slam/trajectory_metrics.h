#pragma once
// Trajectory error metrics against a reference, pairing poses by index.
//  - Relative pose error (Kümmerle et al. 2009; Sturm et al. 2012): for every pair (k, k+d),
//    E = inverse(ref_k^-1 ref_{k+d}) * (est_k^-1 est_{k+d}); its translation norm and |angle|.
//  - Absolute trajectory error: RMSE of positions after the least-squares rigid SE(2)
//    alignment of the estimate onto the reference (Umeyama 1991, without scale).
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::slam {

struct RelativePoseError {
  int delta = 0;
  int num_pairs = 0;
  double mean_translation_m = 0;
  double rmse_translation_m = 0;
  double max_translation_m = 0;
  double mean_rotation_deg = 0;
  double max_rotation_deg = 0;
};

struct AbsoluteTrajectoryError {
  double rmse_m = 0;
  double max_m = 0;
  geometry::Pose2 alignment;  // maps estimate positions onto the reference: ref ~ alignment * est
};

// Fails when the sizes differ, delta < 1 or there is no pair.
Result<RelativePoseError> ComputeRelativePoseError(const std::vector<geometry::Pose2>& estimate,
                                                   const std::vector<geometry::Pose2>& reference, int delta);

// Least-squares rigid alignment of point sets (Umeyama 1991 in 2D): T minimising
// sum |ref_i - T * est_i|^2. Fails when the sizes differ or there are fewer than 2 points.
Result<geometry::Pose2> AlignPositions(const std::vector<geometry::Pose2>& estimate,
                                       const std::vector<geometry::Pose2>& reference);

Result<AbsoluteTrajectoryError> ComputeAbsoluteTrajectoryError(const std::vector<geometry::Pose2>& estimate,
                                                               const std::vector<geometry::Pose2>& reference);

}  // namespace sonarfleet::slam
