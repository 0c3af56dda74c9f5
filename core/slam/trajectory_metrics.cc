#include "core/slam/trajectory_metrics.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

namespace sonarfleet::slam {

using geometry::Pose2;

Result<RelativePoseError> ComputeRelativePoseError(const std::vector<Pose2>& estimate,
                                                   const std::vector<Pose2>& reference, int delta) {
  if (estimate.size() != reference.size())
    return Result<RelativePoseError>::Failure("trajectory sizes differ: " + std::to_string(estimate.size()) +
                                              " estimated vs " + std::to_string(reference.size()) + " reference");
  if (delta < 1) return Result<RelativePoseError>::Failure("pair distance must be >= 1, got " + std::to_string(delta));
  if (estimate.size() <= static_cast<size_t>(delta))
    return Result<RelativePoseError>::Failure("no pair " + std::to_string(delta) + " poses apart in " +
                                              std::to_string(estimate.size()) + " poses");
  RelativePoseError e;
  e.delta = delta;
  double sum_t = 0, sum_t2 = 0, sum_r = 0;
  for (size_t k = 0; k + delta < estimate.size(); ++k) {
    const Pose2 err = geometry::Between(reference[k], reference[k + delta]).Inverse() *
                      geometry::Between(estimate[k], estimate[k + delta]);
    const double t = std::hypot(err.x, err.y);
    const double r = std::abs(geometry::NormalizeAngle(err.theta)) * 180.0 / M_PI;
    sum_t += t;
    sum_t2 += t * t;
    sum_r += r;
    e.max_translation_m = std::max(e.max_translation_m, t);
    e.max_rotation_deg = std::max(e.max_rotation_deg, r);
    ++e.num_pairs;
  }
  e.mean_translation_m = sum_t / e.num_pairs;
  e.rmse_translation_m = std::sqrt(sum_t2 / e.num_pairs);
  e.mean_rotation_deg = sum_r / e.num_pairs;
  return e;
}

Result<Pose2> AlignPositions(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference) {
  if (estimate.size() != reference.size() || estimate.size() < 2)
    return Result<Pose2>::Failure("alignment needs two trajectories of equal size >= 2, got " +
                                  std::to_string(estimate.size()) + " and " + std::to_string(reference.size()));
  Eigen::Vector2d mean_e = Eigen::Vector2d::Zero(), mean_r = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < estimate.size(); ++i) {
    mean_e += estimate[i].translation();
    mean_r += reference[i].translation();
  }
  mean_e /= estimate.size();
  mean_r /= estimate.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();  // sum (r - mr)(e - me)^T, Umeyama eq. (38)
  for (size_t i = 0; i < estimate.size(); ++i)
    cov += (reference[i].translation() - mean_r) * (estimate[i].translation() - mean_e).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d s = Eigen::Matrix2d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(1, 1) = -1;  // no reflection
  const Eigen::Matrix2d rot = svd.matrixU() * s * svd.matrixV().transpose();
  const Eigen::Vector2d t = mean_r - rot * mean_e;
  return Pose2(t.x(), t.y(), std::atan2(rot(1, 0), rot(0, 0)));
}

Result<AbsoluteTrajectoryError> ComputeAbsoluteTrajectoryError(const std::vector<Pose2>& estimate,
                                                               const std::vector<Pose2>& reference) {
  auto align = AlignPositions(estimate, reference);
  if (!align) return Result<AbsoluteTrajectoryError>::Failure(align.error());
  AbsoluteTrajectoryError e;
  e.alignment = *align;
  double sum2 = 0;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const double d = (reference[i].translation() - e.alignment * estimate[i].translation()).norm();
    sum2 += d * d;
    e.max_m = std::max(e.max_m, d);
  }
  e.rmse_m = std::sqrt(sum2 / estimate.size());
  return e;
}

}  // namespace sonarfleet::slam
