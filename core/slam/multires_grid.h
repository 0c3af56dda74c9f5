#pragma once
// Multi-resolution occupancy grid for scan-to-map matching (seed 001, Hector SLAM:
// Kohlbrecher et al. 2011, section IV). Level 0 is the finest; level k has cells 2^k
// times larger and is updated independently from the same scans (not down-sampled), as
// Hector does. Each level grows on demand, so no map extent has to be known in advance.
//
// The map value M(P) is the occupancy probability, bilinearly interpolated between the
// four surrounding cell centres, with its gradient (seed 001 eq. (2)-(5); Hector eq. (6)-(7)).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/geometry/pose2.h"

namespace sonarfleet::slam {

struct MultiResolutionGridOptions {
  double finest_resolution_m = 0.05;
  int num_levels = 3;                // >= 1; level k has resolution finest * 2^k
  float log_odds_free = -0.1f;       // p = 0.475 per pass (Hector: 0.4); weak, so that grazing rays do not
                                     // erode corridor walls (better on all five real logs: docs/slam.md)
  float log_odds_occupied = 2.197f;  // p = 0.9 per endpoint (Hector's update_factor_occupied)
  float log_odds_min = -4.0f;
  float log_odds_max = 4.0f;
  double growth_margin_m = 10.0;     // extra extent added around a scan that leaves the map
  double max_extent_m = 200.0;       // a level never grows beyond this per side (a diverged pose
                                     // must not exhaust memory): such a scan is not integrated
};

// One level: a growable log-odds grid that also caches the probability of every cell.
class GridLevel {
 public:
  GridLevel() = default;
  GridLevel(double resolution_m, const MultiResolutionGridOptions& options);

  double resolution_m() const { return resolution_m_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Map-frame position of the lower-left corner of cell (0, 0).
  const Eigen::Vector2d& origin_m() const { return origin_m_; }

  // Continuous grid coordinates with cell centres at integers.
  Eigen::Vector2d WorldToGrid(const Eigen::Vector2d& p) const {
    return (p - origin_m_) / resolution_m_ - Eigen::Vector2d(0.5, 0.5);
  }
  bool Contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  // Occupancy probability of a cell; 0.5 (unknown) outside the grid.
  float Probability(int cx, int cy) const {
    return Contains(cx, cy) ? probability_[static_cast<size_t>(cy) * width_ + cx] : 0.5f;
  }
  // True when a scan has ever updated the cell (free or occupied); false outside the grid.
  bool Observed(int cx, int cy) const {
    return Contains(cx, cy) && marks_[static_cast<size_t>(cy) * width_ + cx] != 0;
  }
  // True when the cell containing p has been observed.
  bool ObservedAt(const Eigen::Vector2d& p) const;
  float LogOdds(int cx, int cy) const {
    return Contains(cx, cy) ? log_odds_[static_cast<size_t>(cy) * width_ + cx] : 0.f;
  }
  // Probability at the cell containing p (nearest cell, no interpolation).
  float ProbabilityAt(const Eigen::Vector2d& p) const;
  // Bilinear map value at p; writes dM/dx, dM/dy (per metre, map frame) when gradient != nullptr.
  double Value(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;

  // Integrates one scan: cells on each ray from `origin` to an endpoint get the free
  // update, endpoint cells the occupied update; each cell changes at most once per scan
  // and occupied wins. Endpoints in map coordinates.
  // Returns false (and changes nothing) when the map would exceed max_extent_m or a point
  // is not finite.
  bool Integrate(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& endpoints);

  // Cells changed by the free / occupied update since construction (for tests and stats).
  int64_t cells_updated() const { return cells_updated_; }

 private:
  bool EnsureContains(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  void Apply(int cx, int cy, float delta, uint32_t mark);

  double resolution_m_ = 0.05;
  MultiResolutionGridOptions options_;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  int width_ = 0;
  int height_ = 0;
  std::vector<float> log_odds_;
  std::vector<float> probability_;
  std::vector<uint32_t> marks_;  // 2 * scan stamp (+1 when occupied) of the last change
  uint32_t stamp_ = 0;
  int64_t cells_updated_ = 0;
};

class MultiResolutionGrid {
 public:
  explicit MultiResolutionGrid(const MultiResolutionGridOptions& options = {});

  int num_levels() const { return static_cast<int>(levels_.size()); }
  const GridLevel& level(int k) const { return levels_[k]; }
  const MultiResolutionGridOptions& options() const { return options_; }

  // Integrates a scan taken with the robot at `pose` (map frame): `points` are the
  // endpoints and `ray_origin` the laser's position, both in the robot frame.
  // Returns false when the scan would grow the map beyond max_extent_m (not integrated).
  bool Integrate(const geometry::Pose2& pose, const Eigen::Vector2d& ray_origin,
                 const std::vector<Eigen::Vector2d>& points);
  int num_integrated() const { return num_integrated_; }
  int num_refused() const { return num_refused_; }

 private:
  MultiResolutionGridOptions options_;
  std::vector<GridLevel> levels_;
  int num_integrated_ = 0;
  int num_refused_ = 0;
};

}  // namespace sonarfleet::slam
