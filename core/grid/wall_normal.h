#pragma once
// The orientation of a wall at one cell of a grid: the principal axes of the wall cells
// around it. Sonar echoes depend on it (a surface returns a direct echo only when it faces
// the sensor within the critical angle), so sonar mapping and its evaluation need it.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <optional>

namespace sonarfleet::grid {

// Unit normal (either sign) of the wall through cell (cx, cy), from the cells within
// +- window_cells for which is_wall(x, y) holds. nullopt when fewer than 3 wall cells are
// there or they have no dominant direction (smaller axis above 0.3 of the larger: a
// corner, a post, a blob), which echo from most sides.
template <typename IsWall>
std::optional<Eigen::Vector2d> LocalWallNormal(const IsWall& is_wall, int cx, int cy, int window_cells) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum_sq = Eigen::Matrix2d::Zero();
  int n = 0;
  for (int dy = -window_cells; dy <= window_cells; ++dy)
    for (int dx = -window_cells; dx <= window_cells; ++dx) {
      if (!is_wall(cx + dx, cy + dy)) continue;
      const Eigen::Vector2d p(dx, dy);
      sum += p;
      sum_sq += p * p.transpose();
      ++n;
    }
  if (n < 3) return std::nullopt;
  const Eigen::Vector2d mean = sum / n;
  const Eigen::Matrix2d cov = sum_sq / n - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending
  if (lambda(1) <= 0.0 || lambda(0) > 0.3 * lambda(1)) return std::nullopt;
  return Eigen::Vector2d(eig.eigenvectors().col(0));
}

}  // namespace sonarfleet::grid
