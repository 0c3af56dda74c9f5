#pragma once
// Planning costmap built from an occupancy grid, in the manner of ROS costmap_2d's
// inflation layer: a cell is
//   lethal     occupied (and unknown, unless configured otherwise);
//   inscribed  within robot radius + safety margin of a lethal cell: the robot's centre
//              may not go there;
//   free       anything else, with a clearance cost that decays with the distance d to
//              the nearest lethal cell: cost = cost_scale * exp(-k (d - r_inscribed)),
//              zero beyond inflation_radius_m (ROS costmap_2d inflation layer).
// Distances come from grid::DistanceField (cv::distanceTransform), not an inflation loop.
//
// Moving the robot's centre by `step` metres from cell a to an 8-neighbour b costs
// step * (1 + (cost_a + cost_b) / 2): symmetric, so a distance from a landmark to a cell
// is also the distance from the cell to the landmark (what the ALT heuristic needs).
// Costs are integers ("cost units", kUnitsPerCell for one straight step across zero-cost
// cells), so searches compare exactly and tie-break deterministically. Path costs must
// stay below 2^32 units: 16.7M cells at zero cost, 4M at cost_scale 3 (the longest path on
// the willow map, 87 m, costs about 0.5M units).
//
// The costmap is also the search graph: nodes are cells of a copy padded by one
// non-traversable cell on every side, so neighbour lookups need no bounds checks.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/grid/distance_field.h"
#include "core/grid/occupancy_grid.h"

namespace sonarfleet::planning {

struct CostmapOptions {
  double robot_radius_m = 0.17;      // the robot's footprint is a disc
  double safety_margin_m = 0.05;     // added to the radius: inscribed radius
  bool unknown_is_lethal = true;     // false: unknown cells are free (exploration)
  double inflation_radius_m = 0.60;  // clearance cost is zero at and beyond this distance (ROS default 0.55)
  double cost_scale = 3.0;           // clearance cost just outside the inscribed radius (dimensionless, <= 200)
  double cost_decay_per_m = 10.0;    // k above (ROS cost_scaling_factor, default 10 1/m)
};

enum class CellClass : uint8_t { kFree = 0, kInscribed = 1, kLethal = 2 };

// Integer cost of one move between 8-neighbours.
using CostUnits = uint32_t;
inline constexpr CostUnits kUnreachable = 0xFFFFFFFFu;

class Costmap {
 public:
  // One straight step across zero-cost cells costs kUnitsPerCell; a cell's half of a
  // step costs NodeUnits() = round(kUnitsPerCell / 2 * (1 + cost)).
  static constexpr CostUnits kUnitsPerCell = 256;
  // Diagonal steps cost sqrt(2) times the straight one, rounded down in fixed point
  // (46341 / 2^15 = 1.4142151).
  static CostUnits StraightCost(uint32_t units_a, uint32_t units_b) { return units_a + units_b; }
  static CostUnits DiagonalCost(uint32_t units_a, uint32_t units_b) {
    return static_cast<CostUnits>((static_cast<uint64_t>(units_a + units_b) * 46341u) >> 15);
  }
  // Lower bound on the cost of any path between two cells dx, dy apart (octile
  // distance with zero clearance cost); consistent.
  static CostUnits OctileCost(int dx, int dy);

  Costmap() = default;
  explicit Costmap(const grid::OccupancyGrid& grid, const CostmapOptions& options = {});

  const grid::GridGeometry& geometry() const { return geometry_; }
  const CostmapOptions& options() const { return options_; }
  int width() const { return geometry_.width; }
  int height() const { return geometry_.height; }
  double inscribed_radius_m() const { return options_.robot_radius_m + options_.safety_margin_m; }

  // Cell queries; cells outside the grid are lethal.
  CellClass Class(int cx, int cy) const;
  bool IsTraversable(int cx, int cy) const { return Class(cx, cy) == CellClass::kFree; }
  // Clearance cost (dimensionless, 0..cost_scale) of a free cell; +inf otherwise.
  double Cost(int cx, int cy) const;
  // Metres from the cell centre to the nearest lethal cell centre (0 outside the grid).
  double ClearanceAtCell(int cx, int cy) const { return distance_.AtCell(cx, cy); }
  // Interpolated clearance and its gradient at a map-frame point (grid::DistanceField).
  double Clearance(const Eigen::Vector2d& p) const { return distance_.At(p); }
  Eigen::Vector2d ClearanceGradient(const Eigen::Vector2d& p) const { return distance_.Gradient(p); }
  // Both at once from one bilinear stencil (the gradient is the stencil's exact derivative,
  // map frame); 0 and a zero gradient outside the grid.
  double ClearanceWithGradient(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const;
  // True when every cell the segment a-b touches (supercover) is free.
  bool SegmentIsTraversable(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // True when no cell the segment a-b touches is lethal (it may cross inscribed cells).
  bool SegmentAvoidsLethal(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // Cost of driving the straight segment a-b: its length times (1 + clearance cost),
  // integrated exactly over the cells it crosses (metres); +inf when it touches a
  // non-free cell.
  double SegmentCost(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

  // Metres-equivalent of a cost in units (1 unit = resolution / kUnitsPerCell metres).
  double UnitsToMeters(double units) const { return units * geometry_.resolution_m / kUnitsPerCell; }

  // --- Search graph ---
  int stride() const { return stride_; }
  int num_nodes() const { return static_cast<int>(node_units_.size()); }
  int Node(int cx, int cy) const { return (cy + 1) * stride_ + (cx + 1); }
  Eigen::Vector2i NodeCell(int node) const { return {node % stride_ - 1, node / stride_ - 1}; }
  // Half-step cost units of a node; 0 = not traversable (inscribed, lethal or padding).
  uint16_t NodeUnits(int node) const { return node_units_[node]; }
  const uint16_t* node_units() const { return node_units_.data(); }
  // 8-connected component of a traversable node (same moves as the planner); -1 otherwise.
  int Component(int node) const { return component_[node]; }
  int num_components() const { return static_cast<int>(component_size_.size()); }
  int ComponentSize(int component) const { return component_size_[component]; }
  int num_traversable() const { return num_traversable_; }

  // The 8 moves in a fixed order: 0-3 straight (+x, -x, +y, -y), 4-7 diagonal. A diagonal
  // move is allowed only when both straight cells it passes are traversable (no corner
  // cutting); the rule is symmetric, so the graph stays undirected.
  static constexpr int kNumMoves = 8;
  static constexpr std::array<int, kNumMoves> kMoveDx = {1, -1, 0, 0, 1, -1, 1, -1};
  static constexpr std::array<int, kNumMoves> kMoveDy = {0, 0, 1, -1, 1, 1, -1, -1};
  int MoveOffset(int move) const { return move_offset_[move]; }
  // Cost of move `move` out of traversable `node`; kUnreachable if not allowed.
  CostUnits MoveCost(int node, int move) const {
    const int to = node + move_offset_[move];
    const uint32_t ut = node_units_[to];
    if (ut == 0) return kUnreachable;
    if (move < 4) return StraightCost(node_units_[node], ut);
    if (node_units_[node + move_offset_[kMoveDx[move] > 0 ? 0 : 1]] == 0 ||
        node_units_[node + move_offset_[kMoveDy[move] > 0 ? 2 : 3]] == 0)
      return kUnreachable;
    return DiagonalCost(node_units_[node], ut);
  }

  size_t memory_bytes() const;

 private:
  void LabelComponents();

  grid::GridGeometry geometry_;
  CostmapOptions options_;
  grid::DistanceField distance_;
  std::vector<CellClass> class_;      // unpadded, geometry_.Index()
  std::vector<float> cost_;           // unpadded clearance cost, +inf when not free
  int stride_ = 0;
  std::vector<uint16_t> node_units_;  // padded
  std::vector<int32_t> component_;    // padded
  std::vector<int> component_size_;
  int num_traversable_ = 0;
  std::array<int, kNumMoves> move_offset_{};
};

}  // namespace sonarfleet::planning
