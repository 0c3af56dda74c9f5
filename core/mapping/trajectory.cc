#include "core/mapping/trajectory.h"

#include <algorithm>
#include <cmath>

#include <algorithm>
#include <cassert>

namespace sonarfleet::mapping {

Trajectory::Trajectory(std::vector<geometry::StampedPose> poses, const TrajectoryOptions& options)
    : poses_(std::move(poses)), options_(options) {
  for (size_t i = 1; i < poses_.size(); ++i) assert(poses_[i].utime > poses_[i - 1].utime);
}

std::optional<geometry::Pose2> Trajectory::At(int64_t utime) const {
  if (poses_.empty()) return std::nullopt;
  const auto extrapolation_us = static_cast<int64_t>(options_.max_extrapolation_s * 1e6);
  if (utime <= poses_.front().utime) {
    if (poses_.front().utime - utime > extrapolation_us) return std::nullopt;
    return poses_.front().pose;
  }
  if (utime >= poses_.back().utime) {
    if (utime - poses_.back().utime > extrapolation_us) return std::nullopt;
    return poses_.back().pose;
  }
  // First pose strictly after utime; its predecessor is at or before it.
  const auto next = std::upper_bound(poses_.begin(), poses_.end(), utime,
                                     [](int64_t t, const geometry::StampedPose& p) { return t < p.utime; });
  const auto prev = next - 1;
  const int64_t span = next->utime - prev->utime;
  if (span > static_cast<int64_t>(options_.max_gap_s * 1e6)) return std::nullopt;
  const double t = static_cast<double>(utime - prev->utime) / static_cast<double>(span);
  return geometry::Interpolate(prev->pose, next->pose, t);
}

double Trajectory::LengthM() const {
  double length = 0.0;
  for (size_t i = 1; i < poses_.size(); ++i)
    length += (poses_[i].pose.translation() - poses_[i - 1].pose.translation()).norm();
  return length;
}

grid::GridGeometry CoveringGeometry(const Trajectory& t, double reach_m, double resolution_m) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& p : t.poses()) {
    x0 = std::min(x0, p.pose.x), y0 = std::min(y0, p.pose.y);
    x1 = std::max(x1, p.pose.x), y1 = std::max(y1, p.pose.y);
  }
  grid::GridGeometry g;
  g.resolution_m = resolution_m;
  g.origin = {std::floor((x0 - reach_m) / resolution_m) * resolution_m,
              std::floor((y0 - reach_m) / resolution_m) * resolution_m, 0.0};
  g.width = static_cast<int>(std::ceil((x1 + reach_m - g.origin.x) / resolution_m));
  g.height = static_cast<int>(std::ceil((y1 + reach_m - g.origin.y) / resolution_m));
  return g;
}

std::vector<Eigen::Vector2d> SpacedPositions(const std::vector<geometry::StampedPose>& poses, double spacing_m) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : poses)
    if (out.empty() || (p.pose.translation() - out.back()).norm() >= spacing_m) out.push_back(p.pose.translation());
  return out;
}

}  // namespace sonarfleet::mapping
