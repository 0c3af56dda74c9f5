#include "core/planning/astar_planner.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace sonarfleet::planning {

namespace {

std::string Point(const Eigen::Vector2d& p) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.3f, %.3f)", p.x(), p.y());
  return buf;
}

std::string Meters(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f m", v);
  return buf;
}

}  // namespace

const char* PlanErrorName(PlanError error) {
  switch (error) {
    case PlanError::kInvalidInput: return "invalid input";
    case PlanError::kStartOutsideMap: return "start outside the map";
    case PlanError::kGoalOutsideMap: return "goal outside the map";
    case PlanError::kStartInObstacle: return "start in an obstacle";
    case PlanError::kGoalInObstacle: return "goal in an obstacle";
    case PlanError::kNoPath: return "no path";
  }
  return "unknown";
}

AStarPlanner::AStarPlanner(const Costmap& costmap, const LandmarkHeuristic* landmarks, const AStarOptions& options)
    : costmap_(costmap), landmarks_(landmarks), options_(options) {
  assert(landmarks == nullptr || landmarks->CompatibleWith(costmap));
  if (landmarks_ != nullptr && !landmarks_->CompatibleWith(costmap)) landmarks_ = nullptr;
  const size_t n = static_cast<size_t>(costmap.num_nodes());
  state_.assign(n, NodeState{0, 0, 0, 0});
  parent_move_.assign(n, 0xFF);
}

namespace {

// Nearest free cell (by centre distance to `p`, then lower node index) with its centre
// within `radius_m`; -1 if none. Cells of `required_component` only, unless it is -1;
// among equally near cells those of `preferred_component` first. With
// `straight_reach`, the segment from p to the centre must touch no lethal cell.
int NearestFree(const Costmap& costmap, const Eigen::Vector2d& p, double radius_m, int required_component,
                int preferred_component, bool straight_reach) {
  const grid::GridGeometry& geo = costmap.geometry();
  const Eigen::Vector2i c = geo.WorldToCell(p);
  const int r = static_cast<int>(std::ceil(radius_m / geo.resolution_m)) + 1;
  int best = -1;
  double best_d2 = 0.0;
  bool best_preferred = false;
  for (int cy = std::max(0, c.y() - r); cy <= std::min(geo.height - 1, c.y() + r); ++cy) {
    for (int cx = std::max(0, c.x() - r); cx <= std::min(geo.width - 1, c.x() + r); ++cx) {
      if (!costmap.IsTraversable(cx, cy)) continue;
      const int node = costmap.Node(cx, cy);
      const int comp = costmap.Component(node);
      if (required_component >= 0 && comp != required_component) continue;
      const Eigen::Vector2d q = geo.CellCenter(cx, cy);
      const double d2 = (q - p).squaredNorm();
      if (d2 > radius_m * radius_m) continue;
      const bool preferred = comp == preferred_component;
      // Scan order is increasing node index, so strict comparisons keep the lowest index.
      const bool better = best < 0 || (preferred && !best_preferred) ||
                          (preferred == best_preferred && d2 < best_d2);
      if (!better) continue;
      if (straight_reach && !costmap.SegmentAvoidsLethal(p, q)) continue;
      best = node;
      best_d2 = d2;
      best_preferred = preferred;
    }
  }
  return best;
}

}  // namespace

PlanResult AStarPlanner::Plan(const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m) {
  PlanResult result;
  auto fail = [&result](PlanError e, std::string reason) {
    result.error = e;
    result.reason = std::move(reason);
    return result;
  };
  if (!start_m.allFinite() || !goal_m.allFinite())
    return fail(PlanError::kInvalidInput, "start " + Point(start_m) + " or goal " + Point(goal_m) + " is not finite");
  if (costmap_.num_traversable() == 0) return fail(PlanError::kInvalidInput, "the costmap has no free cell");
  const grid::GridGeometry& geo = costmap_.geometry();
  const Eigen::Vector2i sc = geo.WorldToCell(start_m), gc = geo.WorldToCell(goal_m);
  if (!geo.Contains(sc)) return fail(PlanError::kStartOutsideMap, "start " + Point(start_m) + " is outside the map");
  if (!geo.Contains(gc)) return fail(PlanError::kGoalOutsideMap, "goal " + Point(goal_m) + " is outside the map");

  const CellClass start_class = costmap_.Class(sc.x(), sc.y());
  const CellClass goal_class = costmap_.Class(gc.x(), gc.y());
  if (start_class == CellClass::kLethal)
    return fail(PlanError::kStartInObstacle, "start " + Point(start_m) + " is in a lethal cell");
  int goal = costmap_.Node(gc.x(), gc.y());
  const int goal_component = goal_class == CellClass::kFree ? costmap_.Component(goal) : -1;

  int start = costmap_.Node(sc.x(), sc.y());
  if (start_class != CellClass::kFree) {
    start = NearestFree(costmap_, start_m, options_.start_escape_radius_m, -1, goal_component, true);
    if (start < 0)
      return fail(PlanError::kStartInObstacle, "start " + Point(start_m) + " is within the inscribed radius " +
                                                   Meters(costmap_.inscribed_radius_m()) +
                                                   " of an obstacle and no free cell is within " +
                                                   Meters(options_.start_escape_radius_m));
    result.path.start_escaped = true;
  }
  const int start_component = costmap_.Component(start);

  if (goal_component != start_component) {
    const int moved = options_.goal_tolerance_m > 0
                          ? NearestFree(costmap_, goal_m, options_.goal_tolerance_m, start_component, -1, false)
                          : -1;
    if (moved < 0) {
      if (goal_class != CellClass::kFree)
        return fail(PlanError::kGoalInObstacle,
                    "goal " + Point(goal_m) + " is " +
                        (goal_class == CellClass::kLethal ? std::string("in a lethal cell")
                                                          : "within the inscribed radius " +
                                                                Meters(costmap_.inscribed_radius_m()) +
                                                                " of an obstacle") +
                        " and no reachable free cell is within the goal tolerance " +
                        Meters(options_.goal_tolerance_m));
      return fail(PlanError::kNoPath, "goal " + Point(goal_m) + " is not connected to start " + Point(start_m));
    }
    goal = moved;
    result.path.goal_moved = true;
  }

  if (!Search(start, goal, &result.stats))  // cannot happen within one component
    return fail(PlanError::kNoPath, "search from " + Point(start_m) + " exhausted without reaching " + Point(goal_m));
  ExtractPath(start, goal, &result.path);
  return result;
}

void AStarPlanner::PrepareHeuristic(int start, int goal) {
  const int stride = costmap_.stride();
  goal_x_ = goal % stride;
  goal_y_ = goal / stride;
  active_kind_ = options_.heuristic;
  if (active_kind_ == HeuristicKind::kLandmarks && (landmarks_ == nullptr || landmarks_->num_landmarks() == 0))
    active_kind_ = HeuristicKind::kOctile;
  goal_row_.clear();
  active_.clear();
  if (active_kind_ != HeuristicKind::kLandmarks) return;
  const int k = landmarks_->num_landmarks();
  const CostUnits* rg = landmarks_->Row(goal);
  const CostUnits* rs = landmarks_->Row(start);
  if (rg == nullptr || rs == nullptr) {  // free here but not where the table was built
    active_kind_ = HeuristicKind::kOctile;
    return;
  }
  if (options_.max_active_landmarks <= 0 || options_.max_active_landmarks >= k) {
    goal_row_.assign(rg, rg + k);
    return;
  }
  // Active landmarks: the ones with the best bound between start and goal (G&H 2005).
  std::vector<int> order(static_cast<size_t>(k));
  std::iota(order.begin(), order.end(), 0);
  auto bound = [&](int l) -> CostUnits {
    if (rs[l] == kUnreachable || rg[l] == kUnreachable) return 0;
    return rs[l] > rg[l] ? rs[l] - rg[l] : rg[l] - rs[l];
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return bound(a) > bound(b); });
  order.resize(static_cast<size_t>(options_.max_active_landmarks));
  std::sort(order.begin(), order.end());  // memory order
  for (int l : order) {
    active_.push_back(l);
    goal_row_.push_back(rg[l]);
  }
}

inline CostUnits AStarPlanner::Heuristic(int node, int x, int y, CostUnits* tie) const {
  const CostUnits octile = Costmap::OctileCost(x - goal_x_, y - goal_y_);
  *tie = octile;
  if (active_kind_ == HeuristicKind::kNone) return 0;
  if (active_kind_ != HeuristicKind::kLandmarks) return octile;
  // Landmarks not connected to the goal are not connected to the node either: both
  // distances are kUnreachable, the difference is 0 and the sum saturates.
  const CostUnits* row = landmarks_->Row(node);
  if (row == nullptr) return octile;  // free here but not where the table was built
  const CostUnits* goal_row = goal_row_.data();
  CostUnits h = octile;
  uint64_t upper = ~uint64_t{0};
  if (active_.empty()) {
    const size_t k = goal_row_.size();
    for (size_t l = 0; l < k; ++l) {
      const CostUnits d = row[l], dg = goal_row[l];
      h = std::max(h, d > dg ? d - dg : dg - d);
      upper = std::min<uint64_t>(upper, static_cast<uint64_t>(d) + dg);
    }
  } else {
    for (size_t a = 0; a < active_.size(); ++a) {
      const CostUnits d = row[active_[a]], dg = goal_row[a];
      h = std::max(h, d > dg ? d - dg : dg - d);
      upper = std::min<uint64_t>(upper, static_cast<uint64_t>(d) + dg);
    }
  }
  *tie = static_cast<CostUnits>(std::min<uint64_t>(upper, kUnreachable));
  return h;
}

inline void AStarPlanner::HeapPush(const HeapEntry& e) {
  size_t i = heap_.size();
  heap_.push_back(e);
  HeapEntry* h = heap_.data();
  while (i > 0) {
    const size_t parent = (i - 1) / 4;
    if (!(e < h[parent])) break;
    h[i] = h[parent];
    i = parent;
  }
  h[i] = e;
}

inline AStarPlanner::HeapEntry AStarPlanner::HeapPop() {
  HeapEntry* h = heap_.data();
  const HeapEntry top = h[0];
  const HeapEntry last = heap_.back();
  heap_.pop_back();
  const size_t n = heap_.size();
  if (n == 0) return top;
  size_t i = 0;
  for (;;) {
    const size_t first = 4 * i + 1;
    if (first >= n) break;
    const size_t end = std::min(first + 4, n);
    size_t best = first;
    for (size_t c = first + 1; c < end; ++c)
      if (h[c] < h[best]) best = c;
    if (!(h[best] < last)) break;
    h[i] = h[best];
    i = best;
  }
  h[i] = last;
  return top;
}

bool AStarPlanner::Search(int start, int goal, SearchStats* stats) {
  PrepareHeuristic(start, goal);
  if (++generation_ >= 0x7FFFFFFFu) {  // stamps would wrap: clear once every 2^31 queries
    for (NodeState& s : state_) s.stamp = 0;
    generation_ = 1;
  }
  const uint32_t open = 2 * generation_, closed = 2 * generation_ + 1;
  const int stride = costmap_.stride();
  const uint16_t* units = costmap_.node_units();
  const bool prefetch = active_kind_ == HeuristicKind::kLandmarks;
  int offset[Costmap::kNumMoves];
  for (int m = 0; m < Costmap::kNumMoves; ++m) offset[m] = costmap_.MoveOffset(m);
  NodeState* state = state_.data();
  auto push = [this](CostUnits f, CostUnits h, CostUnits tie, int node) {
    HeapPush({static_cast<uint64_t>(f) << 32 | tie, static_cast<uint64_t>(h) << 32 | static_cast<uint32_t>(node)});
  };

  heap_.clear();
  {
    NodeState& s = state[start];
    s.stamp = open;
    s.g = 0;
    s.h = Heuristic(start, start % stride, start / stride, &s.tie);
    parent_move_[start] = 0xFF;
    push(s.h, s.h, s.tie, start);
  }
  stats->pushed = 1;
  // Neighbours improved by the current expansion: found first (prefetching the landmark
  // rows of new ones, so their cache misses overlap), then evaluated and pushed.
  int cand_node[Costmap::kNumMoves], cand_move[Costmap::kNumMoves];
  uint64_t cand_g[Costmap::kNumMoves];
  while (!heap_.empty()) {
    const int node = static_cast<int>(HeapPop().h_node & 0xFFFFFFFFu);
    if (state[node].stamp == closed) continue;  // stale duplicate
    state[node].stamp = closed;
    ++stats->expanded;
    if (node == goal) return true;
    const CostUnits g = state[node].g;
    const uint32_t un = units[node];
    int num_cand = 0;
    for (int m = 0; m < Costmap::kNumMoves; ++m) {
      const int to = node + offset[m];
      const uint32_t ut = units[to];
      if (ut == 0) continue;
      CostUnits step;
      if (m < 4) {
        step = Costmap::StraightCost(un, ut);
      } else {
        // No corner cutting: both straight cells must be traversable (see Costmap).
        if (units[node + offset[Costmap::kMoveDx[m] > 0 ? 0 : 1]] == 0 ||
            units[node + offset[Costmap::kMoveDy[m] > 0 ? 2 : 3]] == 0)
          continue;
        step = Costmap::DiagonalCost(un, ut);
      }
      const NodeState& t = state[to];
      if (t.stamp == closed) continue;
      const uint64_t ng = static_cast<uint64_t>(g) + step;
      if (t.stamp == open) {
        if (ng >= t.g) continue;
      } else if (prefetch) {
        landmarks_->PrefetchRow(to);
      }
      cand_node[num_cand] = to;
      cand_move[num_cand] = m;
      cand_g[num_cand] = ng;
      ++num_cand;
    }
    const int x = node % stride, y = node / stride;
    for (int c = 0; c < num_cand; ++c) {
      const int to = cand_node[c], m = cand_move[c];
      NodeState& t = state[to];
      if (t.stamp != open) {
        t.stamp = open;
        t.g = kUnreachable;
        t.h = Heuristic(to, x + Costmap::kMoveDx[m], y + Costmap::kMoveDy[m], &t.tie);
      }
      const uint64_t f = cand_g[c] + t.h;
      if (f >= kUnreachable) continue;  // beyond the cost range: never on real maps
      t.g = static_cast<CostUnits>(cand_g[c]);
      parent_move_[to] = static_cast<uint8_t>(m);
      push(static_cast<CostUnits>(f), t.h, t.tie, to);
      ++stats->pushed;
    }
  }
  return false;
}

void AStarPlanner::ExtractPath(int start, int goal, GridPath* path) const {
  std::vector<int> nodes;
  for (int node = goal;; node -= costmap_.MoveOffset(parent_move_[node])) {
    nodes.push_back(node);
    if (node == start) break;
  }
  std::reverse(nodes.begin(), nodes.end());
  const grid::GridGeometry& geo = costmap_.geometry();
  path->cells.clear();
  path->points_m.clear();
  path->length_m = 0.0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Eigen::Vector2i c = costmap_.NodeCell(nodes[i]);
    path->cells.push_back(c);
    path->points_m.push_back(geo.CellCenter(c.x(), c.y()));
    if (i > 0) path->length_m += (path->points_m[i] - path->points_m[i - 1]).norm();
  }
  path->cost_units = state_[goal].g;
  path->cost_m = costmap_.UnitsToMeters(state_[goal].g);
}

}  // namespace sonarfleet::planning
