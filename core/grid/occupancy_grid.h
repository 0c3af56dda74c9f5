#pragma once
// Occupancy grid in log-odds (Moravec & Elfes 1985): l = log(p / (1 - p)), 0 = unknown.
#include <vector>

#include "core/grid/grid_geometry.h"

namespace sonarfleet::grid {

float ProbabilityToLogOdds(double p);
double LogOddsToProbability(float l);

struct OccupancyGridOptions {
  float log_odds_min = -4.6f;        // clamp, about p = 0.01
  float log_odds_max = 4.6f;         // clamp, about p = 0.99
  double occupied_threshold = 0.65;  // p above: occupied (ROS map_server default)
  double free_threshold = 0.196;     // p below: free (ROS map_server default)
};

enum class CellState { kUnknown = 0, kFree = 1, kOccupied = 2 };

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  explicit OccupancyGrid(const GridGeometry& geometry, const OccupancyGridOptions& options = {});

  const GridGeometry& geometry() const { return geometry_; }
  const OccupancyGridOptions& options() const { return options_; }
  int width() const { return geometry_.width; }
  int height() const { return geometry_.height; }

  float LogOdds(int cx, int cy) const { return log_odds_[geometry_.Index(cx, cy)]; }
  void SetLogOdds(int cx, int cy, float l);
  // Bayesian update: adds `delta` and clamps to the options' range.
  void AddLogOdds(int cx, int cy, float delta);
  double Probability(int cx, int cy) const { return LogOddsToProbability(LogOdds(cx, cy)); }
  void SetProbability(int cx, int cy, double p) { SetLogOdds(cx, cy, ProbabilityToLogOdds(p)); }

  // Thresholded state; cells outside the grid are unknown.
  CellState State(int cx, int cy) const;
  bool IsOccupied(int cx, int cy) const { return State(cx, cy) == CellState::kOccupied; }
  bool IsFree(int cx, int cy) const { return State(cx, cy) == CellState::kFree; }
  // State of the cell holding a map-frame point.
  CellState StateAt(const Eigen::Vector2d& p) const;

  const std::vector<float>& log_odds() const { return log_odds_; }

 private:
  GridGeometry geometry_;
  OccupancyGridOptions options_;
  std::vector<float> log_odds_;
  float occupied_log_odds_ = 0.f;
  float free_log_odds_ = 0.f;
};

}  // namespace sonarfleet::grid
