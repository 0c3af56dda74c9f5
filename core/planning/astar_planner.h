#pragma once
// A* on a Costmap (8-connected, integer costs, see costmap.h) with an octile bound or the
// precomputed ALT heuristic (heuristic.h), combined by max; with no heuristic it is
// Dijkstra. Optimal for every heuristic kind: all of them are consistent.
//
// Hot loop: one flat array of per-node state (g, h, tie-breaker, a stamp saying open or
// closed in this query), a 4-ary heap with lazy deletion, search buffers reused between
// queries (a generation counter instead of clearing), no hashing; the landmark rows of
// new neighbours are prefetched before they are read, so their cache misses overlap.
//
// Heap order is the total order (f, tie, h, node), tie = an upper bound on the cost to
// the goal (min over landmarks of d(n, L) + d(L, goal); octile without landmarks). Why
// not the usual "smaller h first": for a landmark L behind the start (the start on a
// shortest path from L to the goal), every node n whose shortest path from L passes
// through the start, nearer L than the goal is, has f = g + d(L, goal) - d(L, n) = C*
// exactly and h = C* - g, like the nodes on the optimal path; h cannot tell them apart and
// the search sweeps that whole "shadow" (50k nodes for one 73 m path on the willow map).
// The upper bound is small only near paths that really lead to the goal: that query
// expands 3.4x fewer nodes, the 75 m bench queries 1.5x fewer on average. A total order also makes a query's result
// independent of heap internals: deterministic on every platform.
//
// Not thread-safe (the buffers): one planner per thread; costmap and landmarks are
// shared read-only and must outlive the planner.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/planning/costmap.h"
#include "core/planning/heuristic.h"

namespace sonarfleet::planning {

enum class PlanError {
  kInvalidInput = 1,    // non-finite coordinates or an empty costmap
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartInObstacle,     // lethal, or inscribed with no free cell within start_escape_radius_m
  kGoalInObstacle,      // lethal or inscribed, and no free cell within goal_tolerance_m
  kNoPath,              // start and goal are not connected
};
const char* PlanErrorName(PlanError error);

enum class HeuristicKind {
  kNone,       // Dijkstra (the reference for optimality)
  kOctile,     // octile distance at zero clearance cost
  kLandmarks,  // max(octile, ALT); octile when the planner has no LandmarkHeuristic
};

struct AStarOptions {
  HeuristicKind heuristic = HeuristicKind::kLandmarks;
  // A start in the inscribed zone (the robot already close to a wall) is moved to the
  // nearest free cell whose centre is within this distance and reachable by a straight
  // segment that touches no lethal cell; the path then starts there. A lethal start
  // always fails.
  double start_escape_radius_m = 0.25;
  // When the goal cell is not free or not connected to the start, the nearest free,
  // connected cell whose centre is within this distance of the goal becomes the goal
  // (ROS navfn's tolerance). 0: the goal must be a free, connected cell.
  double goal_tolerance_m = 0.0;
  // ALT with only the landmarks giving the best bound between start and goal (Goldberg &
  // Harrelson's active landmarks); 0 = all.
  int max_active_landmarks = 0;
};

struct GridPath {
  std::vector<Eigen::Vector2i> cells;     // start cell ... goal cell, 8-connected
  std::vector<Eigen::Vector2d> points_m;  // the cell centres, map frame
  CostUnits cost_units = 0;               // exact search cost
  double cost_m = 0.0;                    // the same in metres-equivalent: length * (1 + clearance cost)
  double length_m = 0.0;                  // polyline length through the cell centres
  bool start_escaped = false;             // the start was in the inscribed zone and moved
  bool goal_moved = false;                // goal_tolerance_m was used
};

struct SearchStats {
  int expanded = 0;  // nodes closed
  int pushed = 0;    // heap pushes
};

struct PlanResult {
  bool ok() const { return !error.has_value(); }
  std::optional<PlanError> error;  // set on failure
  std::string reason;              // human-readable, set on failure
  GridPath path;                   // valid when ok()
  SearchStats stats;
};

class AStarPlanner {
 public:
  // `landmarks` may be null (kLandmarks then searches with octile only). It may come
  // from another costmap of the same grid whose costs are nowhere higher, e.g. the static
  // map when `costmap` has new obstacles marked: see LandmarkHeuristic::CompatibleWith().
  // One of another grid size is a programming error (asserted; ignored without asserts).
  AStarPlanner(const Costmap& costmap, const LandmarkHeuristic* landmarks, const AStarOptions& options = {});

  const AStarOptions& options() const { return options_; }
  void set_options(const AStarOptions& options) { options_ = options; }

  // Start and goal are map-frame points (metres). On failure the result says why.
  PlanResult Plan(const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m);

 private:
  // Heap order (f, tie, h, node) as two 64-bit words.
  struct HeapEntry {
    uint64_t f_tie;   // f << 32 | tie
    uint64_t h_node;  // h << 32 | node
    bool operator<(const HeapEntry& o) const { return f_tie != o.f_tie ? f_tie < o.f_tie : h_node < o.h_node; }
  };
  // 4-ary min-heap: half the depth of a binary heap, and the 4 children of a node sit in
  // one or two cache lines.
  void HeapPush(const HeapEntry& e);
  HeapEntry HeapPop();
  struct NodeState {
    CostUnits g;
    CostUnits h;
    CostUnits tie;
    uint32_t stamp;  // 2 * generation: open in this query, 2 * generation + 1: closed
  };
  // Searches between traversable nodes of one component; true when the goal was reached.
  bool Search(int start, int goal, SearchStats* stats);
  void PrepareHeuristic(int start, int goal);
  // The search heuristic (a lower bound on the cost to the goal) at padded cell (x, y);
  // *tie receives the tie-breaker (an upper bound on the cost to the goal).
  CostUnits Heuristic(int node, int x, int y, CostUnits* tie) const;
  void ExtractPath(int start, int goal, GridPath* path) const;

  const Costmap& costmap_;
  const LandmarkHeuristic* landmarks_;
  AStarOptions options_;

  // Per-query heuristic state.
  HeuristicKind active_kind_ = HeuristicKind::kNone;
  int goal_x_ = 0, goal_y_ = 0;
  std::vector<CostUnits> goal_row_;  // d(L, goal), all landmarks or the active ones
  std::vector<int> active_;          // active landmark indices (empty: all)

  // Search buffers, by node, reused between queries.
  std::vector<NodeState> state_;
  std::vector<uint8_t> parent_move_;
  std::vector<HeapEntry> heap_;
  uint32_t generation_ = 0;
};

}  // namespace sonarfleet::planning
