#include "core/fleet/traffic_planner.h"

#include <algorithm>
#include <cassert>
#include <climits>
#include <cmath>
#include <deque>
#include <numeric>
#include <queue>
#include <tuple>

namespace sonarfleet::fleet {

const char* PlanOutcomeName(PlanOutcome o) {
  switch (o) {
    case PlanOutcome::kPlanned: return "planned";
    case PlanOutcome::kIdle: return "idle";
    case PlanOutcome::kYielding: return "yielding";
    case PlanOutcome::kHolding: return "holding";
  }
  return "?";
}

// Do free fine cells inside the two squares (a's and b's, [sx0..sx1] x [sy0..sy1]) join
// a to b? A straight segment is not enough: it cuts the corner into a narrow corridor.
bool TrafficGraph::ConnectedWithin(const planning::Costmap& costmap, const Eigen::Vector2d& a,
                                   const Eigen::Vector2d& b, int sx0, int sy0, int sx1, int sy1) const {
  const grid::GridGeometry& g = costmap.geometry();
  const Eigen::Vector2d lo = origin_ + options_.cell_m * Eigen::Vector2d(sx0, sy0);
  const Eigen::Vector2d hi = origin_ + options_.cell_m * Eigen::Vector2d(sx1 + 1, sy1 + 1);
  const Eigen::Vector2i c0 = g.WorldToCell(lo), c1 = g.WorldToCell(hi - Eigen::Vector2d::Constant(1e-9));
  const int w = c1.x() - c0.x() + 1, h = c1.y() - c0.y() + 1;
  if (w <= 0 || h <= 0) return false;
  std::vector<char> seen(static_cast<size_t>(w) * h, 0);
  const Eigen::Vector2i ca = g.WorldToCell(a), cb = g.WorldToCell(b);
  std::deque<Eigen::Vector2i> open{ca};
  seen[static_cast<size_t>(ca.y() - c0.y()) * w + ca.x() - c0.x()] = 1;
  while (!open.empty()) {
    const Eigen::Vector2i c = open.front();
    open.pop_front();
    if (c == cb) return true;
    for (int m = 0; m < 4; ++m) {
      const int x = c.x() + planning::Costmap::kMoveDx[m], y = c.y() + planning::Costmap::kMoveDy[m];
      if (x < c0.x() || y < c0.y() || x > c1.x() || y > c1.y() || !costmap.IsTraversable(x, y)) continue;
      char& s = seen[static_cast<size_t>(y - c0.y()) * w + x - c0.x()];
      if (s) continue;
      s = 1;
      open.push_back({x, y});
    }
  }
  return false;
}

TrafficGraph::TrafficGraph(const planning::Costmap& costmap, const TrafficOptions& options) : options_(options) {
  const grid::GridGeometry& g = costmap.geometry();
  origin_ = g.CellCenter(0, 0) - Eigen::Vector2d::Constant(0.5 * g.resolution_m);
  width_ = static_cast<int>(std::ceil(g.width * g.resolution_m / options.cell_m));
  height_ = static_cast<int>(std::ceil(g.height * g.resolution_m / options.cell_m));
  node_of_square_.assign(static_cast<size_t>(width_) * height_, -1);
  for (int sy = 0; sy < height_; ++sy) {
    for (int sx = 0; sx < width_; ++sx) {
      const Eigen::Vector2d centre = origin_ + options.cell_m * Eigen::Vector2d(sx + 0.5, sy + 0.5);
      // The free fine cell nearest the centre, inside the square; among those with
      // node_clearance_m to the walls when there are any (a robot waiting at a node hard
      // against a wall could not turn out of it: its sonar avoidance stopped it for good).
      double best = INFINITY, best_clear = INFINITY;
      Eigen::Vector2d best_p = centre, best_clear_p = centre;
      const Eigen::Vector2i c0 = g.WorldToCell(centre);
      const int r = static_cast<int>(std::ceil(0.5 * options.cell_m / g.resolution_m));
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const int cx = c0.x() + dx, cy = c0.y() + dy;
          if (!costmap.IsTraversable(cx, cy)) continue;
          const Eigen::Vector2d p = g.CellCenter(cx, cy);
          const Eigen::Vector2d d = p - centre;
          if (std::abs(d.x()) > 0.5 * options.cell_m || std::abs(d.y()) > 0.5 * options.cell_m) continue;
          if (d.squaredNorm() < best) {
            best = d.squaredNorm();
            best_p = p;
          }
          if (costmap.ClearanceAtCell(cx, cy) >= options.node_clearance_m && d.squaredNorm() < best_clear) {
            best_clear = d.squaredNorm();
            best_clear_p = p;
          }
        }
      }
      if (!std::isfinite(best)) continue;
      if (std::isfinite(best_clear)) best_p = best_clear_p;
      node_of_square_[static_cast<size_t>(sy) * width_ + sx] = num_nodes();
      position_.push_back(best_p);
    }
  }
  neighbours_.resize(position_.size());
  for (int sy = 0; sy < height_; ++sy) {
    for (int sx = 0; sx < width_; ++sx) {
      const int a = node_of_square_[static_cast<size_t>(sy) * width_ + sx];
      if (a < 0) continue;
      for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}}) {
        if (sx + dx >= width_ || sy + dy >= height_) continue;
        const int b = node_of_square_[static_cast<size_t>(sy + dy) * width_ + sx + dx];
        if (b < 0 || !ConnectedWithin(costmap, position_[a], position_[b], sx, sy, sx + dx, sy + dy)) continue;
        neighbours_[a].push_back(b);
        neighbours_[b].push_back(a);
      }
    }
  }
  conflicts_.resize(position_.size());
  for (int a = 0; a < num_nodes(); ++a) {
    conflicts_[a].push_back(a);
    for (int b = 0; b < num_nodes(); ++b)
      if (b != a && (position_[a] - position_[b]).norm() < options.min_separation_m) conflicts_[a].push_back(b);
  }
}

bool TrafficGraph::InConflict(int a, int b) const {
  if (a < 0 || b < 0) return false;
  const auto& c = conflicts_[a];
  return std::find(c.begin(), c.end(), b) != c.end();
}

int TrafficGraph::NodeAt(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d s = (p - origin_) / options_.cell_m;
  const int sx = static_cast<int>(std::floor(s.x())), sy = static_cast<int>(std::floor(s.y()));
  auto at = [&](int x, int y) {
    return x < 0 || y < 0 || x >= width_ || y >= height_ ? -1 : node_of_square_[static_cast<size_t>(y) * width_ + x];
  };
  if (const int n = at(sx, sy); n >= 0) return n;
  int best = -1;
  double best_d = INFINITY;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (const int n = at(sx + dx, sy + dy); n >= 0 && (position_[n] - p).norm() < best_d) {
        best_d = (position_[n] - p).norm();
        best = n;
      }
  return best;
}

std::vector<int> TrafficGraph::HopsTo(int goal, const std::vector<bool>& blocked) const {
  std::vector<int> hops(position_.size(), -1);
  if (goal < 0 || blocked[goal]) return hops;
  std::deque<int> open{goal};
  hops[goal] = 0;
  while (!open.empty()) {
    const int n = open.front();
    open.pop_front();
    for (int m : neighbours_[n])
      if (hops[m] < 0 && !blocked[m]) {
        hops[m] = hops[n] + 1;
        open.push_back(m);
      }
  }
  return hops;
}

namespace {

// Who is where when: occupant robot per (step, node), and nodes taken for good from a step.
class Reservations {
 public:
  Reservations(const TrafficGraph& graph, int horizon)
      : graph_(graph), n_(graph.num_nodes()), horizon_(horizon), occupant_((horizon + 1) * n_, -1), forever_(n_, INT_MAX),
        last_(n_, -1) {}

  bool Free(int node, int t) const { return t < forever_[node] && (t > horizon_ || occupant_[t * n_ + node] < 0); }
  // Free at t and one step either side: a robot a step late or early still meets nobody
  // (a 1-robust plan), and nobody follows right on another's heels.
  bool RobustFree(int node, int t) const { return Free(node, t) && Free(node, t + 1) && (t == 0 || Free(node, t - 1)); }
  // May a robot stay at node from t on, for good?
  bool FreeFrom(int node, int t) const { return forever_[node] == INT_MAX && last_[node] < t - 1; }
  // Moving a -> b between t and t + 1 swaps with someone going b -> a.
  bool Swaps(int a, int b, int t) const {
    if (t + 1 > horizon_) return false;
    const int o = occupant_[t * n_ + b];
    return o >= 0 && occupant_[(t + 1) * n_ + a] == o;
  }
  void Reserve(const std::vector<int>& nodes, int robot, bool stays) {
    for (size_t t = 0; t < nodes.size() && static_cast<int>(t) <= horizon_; ++t) {
      for (int c : graph_.Conflicts(nodes[t])) {
        occupant_[t * n_ + c] = robot;
        last_[c] = std::max(last_[c], static_cast<int>(t));
      }
    }
    if (stays && !nodes.empty())
      for (int c : graph_.Conflicts(nodes.back())) forever_[c] = std::min<int>(forever_[c], nodes.size() - 1);
  }
  void ReserveForever(int node) {
    for (int c : graph_.Conflicts(node)) forever_[c] = 0;
  }

 private:
  const TrafficGraph& graph_;
  int n_, horizon_;
  std::vector<int> occupant_;
  std::vector<int> forever_;
  std::vector<int> last_;
};

// Space-time A* from start to goal; waits allowed; the goal must be free from arrival on.
// `hold(node, t)`: a not-yet-planned robot's start. Empty on failure.
template <typename Hold>
std::vector<int> SpaceTimeAStar(const TrafficGraph& graph, const Reservations& res, int start, int goal,
                                const std::vector<int>& hops, int horizon, const Hold& hold) {
  if (start < 0 || goal < 0 || hops[start] < 0) return {};
  const int n = graph.num_nodes();
  std::vector<int> parent(static_cast<size_t>(horizon + 1) * n, -2);  // -2 unseen, -1 root
  // Cost: arrival time first, then fewer moves (waiting beats stepping in and out again).
  constexpr int64_t kStep = 1000;
  auto h = [&](int node) { return kStep * hops[node] + hops[node]; };
  using Entry = std::tuple<int64_t, int, int, int64_t>;  // f, -t, node, g
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  parent[start] = -1;
  open.push({h(start), 0, start, 0});
  std::vector<char> closed(parent.size(), 0);
  std::vector<int64_t> best(parent.size(), INT64_MAX);
  int found = -1;
  while (!open.empty()) {
    const auto [f, neg_t, node, g] = open.top();
    open.pop();
    const int t = -neg_t;
    const size_t here = static_cast<size_t>(t) * n + node;
    if (closed[here]) continue;
    closed[here] = 1;
    if (node == goal && res.FreeFrom(goal, t)) {
      found = static_cast<int>(here);
      break;
    }
    if (t >= horizon) continue;
    auto push = [&](int next) {
      const size_t s = static_cast<size_t>(t + 1) * n + next;
      if (closed[s] || hops[next] < 0 || !res.RobustFree(next, t + 1) || hold(next, t + 1)) return;
      if (next != node && res.Swaps(node, next, t)) return;
      const int64_t g2 = g + kStep + (next != node ? 1 : 0);
      if (g2 >= best[s]) return;
      best[s] = g2;
      parent[s] = static_cast<int>(here);
      open.push({g2 + h(next), -(t + 1), next, g2});
    };
    push(node);  // wait
    for (int m : graph.Neighbours(node)) push(m);
  }
  if (found < 0) return {};
  std::vector<int> nodes;
  for (int s = found; s >= 0; s = parent[s]) nodes.push_back(s % n);
  std::reverse(nodes.begin(), nodes.end());
  return nodes;
}

}  // namespace

TrafficPlan PlanTraffic(const TrafficGraph& graph, const std::vector<TrafficRequest>& requests, int64_t utime,
                        const TrafficOptions& options) {
  const size_t k = requests.size();
  const int horizon = options.horizon_steps;
  TrafficPlan plan;
  plan.start_utime = utime;
  plan.step_s = options.step_s;
  plan.robots.resize(k);
  std::vector<int> start(k), goal(k, -1);
  std::vector<PlanOutcome> kind(k, PlanOutcome::kPlanned);
  for (size_t i = 0; i < k; ++i) {
    plan.robots[i].robot_id = requests[i].robot_id;
    start[i] = graph.NodeAt(requests[i].position);
    if (requests[i].goal) goal[i] = graph.NodeAt(*requests[i].goal);
    if (!requests[i].goal) kind[i] = PlanOutcome::kIdle;
    else if (start[i] < 0 || goal[i] < 0) kind[i] = PlanOutcome::kHolding;
  }
  std::vector<size_t> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (requests[a].priority != requests[b].priority) return requests[a].priority > requests[b].priority;
    return requests[a].since_utime < requests[b].since_utime;
  });
  std::vector<bool> swapped(k, false), yielded(k, false);
  std::vector<std::vector<int>> nodes(k);
  for (int round = 1; round <= static_cast<int>(3 * k + 1); ++round) {
    plan.priority_rounds = round;
    Reservations res(graph, horizon);
    std::vector<bool> is_static(graph.num_nodes(), false);
    for (size_t i = 0; i < k; ++i)
      if ((kind[i] == PlanOutcome::kIdle || kind[i] == PlanOutcome::kHolding) && start[i] >= 0) {
        res.ReserveForever(start[i]);
        for (int c : graph.Conflicts(start[i])) is_static[c] = true;
      }
    std::vector<bool> planned(k, false);
    int failed = -1;
    for (size_t i : order) {
      if (kind[i] == PlanOutcome::kIdle || kind[i] == PlanOutcome::kHolding) continue;
      auto hold = [&](int node, int t) {
        if (t > options.start_hold_steps) return false;
        for (size_t j = 0; j < k; ++j)
          if (j != i && !planned[j] && graph.InConflict(start[j], node)) return true;
        return false;
      };
      const std::vector<int> hops = graph.HopsTo(goal[i], is_static);
      nodes[i] = SpaceTimeAStar(graph, res, start[i], goal[i], hops, horizon, hold);
      if (nodes[i].empty()) {
        failed = static_cast<int>(i);
        break;
      }
      res.Reserve(nodes[i], static_cast<int>(i), true);
      planned[i] = true;
    }
    if (failed < 0) break;
    const size_t f = static_cast<size_t>(failed);
    if (!swapped[f] && order.front() != f) {
      // Swap: the blocked robot goes first.
      swapped[f] = true;
      order.erase(std::find(order.begin(), order.end(), f));
      order.insert(order.begin(), f);
      continue;
    }
    // Idle robots on the way it needs (static obstacles ignored) move aside.
    std::vector<bool> none(graph.num_nodes(), false);
    const std::vector<int> hops = graph.HopsTo(goal[f], none);
    std::vector<bool> on_path(graph.num_nodes(), false);
    if (start[f] >= 0 && hops[start[f]] >= 0) {
      for (int n = start[f]; ; ) {
        for (int c : graph.Conflicts(n)) on_path[c] = true;
        if (hops[n] == 0) break;
        for (int m : graph.Neighbours(n))
          if (hops[m] == hops[n] - 1) {
            n = m;
            break;
          }
      }
    }
    bool moved = false;
    for (size_t j = 0; j < k; ++j) {
      // Idle robots, and robots that hold (found no plan themselves), may be moved aside.
      const bool movable = kind[j] == PlanOutcome::kIdle || (kind[j] == PlanOutcome::kHolding && j != f);
      if (!movable || yielded[j] || start[j] < 0 || !on_path[start[j]]) continue;
      // Nearest node off that path, not anyone's goal or place.
      std::vector<bool> taken = on_path;
      for (size_t o = 0; o < k; ++o) {
        if (goal[o] >= 0 && o != j)
          for (int c : graph.Conflicts(goal[o])) taken[c] = true;
        if (start[o] >= 0 && o != j)
          for (int c : graph.Conflicts(start[o])) taken[c] = true;
      }
      std::vector<bool> walls(graph.num_nodes(), false);
      for (size_t o = 0; o < k; ++o)
        if (o != j && start[o] >= 0 && kind[o] != PlanOutcome::kPlanned)
          for (int c : graph.Conflicts(start[o])) walls[c] = true;
      const std::vector<int> from_j = graph.HopsTo(start[j], walls);
      int best = -1;
      for (int n = 0; n < graph.num_nodes(); ++n)
        if (!taken[n] && from_j[n] > 0 && (best < 0 || from_j[n] < from_j[best])) best = n;
      if (best < 0) continue;
      kind[j] = PlanOutcome::kYielding;
      yielded[j] = true;
      goal[j] = best;
      order.erase(std::find(order.begin(), order.end(), j));
      order.insert(order.begin(), j);
      moved = true;
    }
    if (!moved) kind[f] = PlanOutcome::kHolding;  // waits where it is; planned again next time
  }
  for (size_t i = 0; i < k; ++i) {
    RobotPlan& r = plan.robots[i];
    r.outcome = kind[i];
    if (kind[i] == PlanOutcome::kPlanned || kind[i] == PlanOutcome::kYielding) r.nodes = nodes[i];
    if (r.nodes.empty() && start[i] >= 0) r.nodes = {start[i]};
  }
  return plan;
}

std::vector<Waypoint> RouteOf(const TrafficGraph& graph, const TrafficPlan& plan, size_t robot) {
  std::vector<Waypoint> route;
  const auto& nodes = plan.robots[robot].nodes;
  for (size_t t = 1; t < nodes.size(); ++t) {
    if (nodes[t] == nodes[t - 1]) continue;
    Waypoint w;
    w.node = nodes[t];
    w.position = graph.Position(nodes[t]);
    w.step = static_cast<int>(t);
    w.utime = plan.start_utime + static_cast<int64_t>(std::llround(t * plan.step_s * 1e6));
    route.push_back(w);
  }
  return route;
}

TrafficExecution::TrafficExecution(const TrafficGraph& graph, const TrafficPlan& plan, const TrafficOptions& options)
    : graph_(&graph), options_(options) {
  for (size_t i = 0; i < plan.robots.size(); ++i) {
    Waypoint s;
    s.node = plan.robots[i].nodes.empty() ? -1 : plan.robots[i].nodes.front();
    if (s.node >= 0) s.position = graph.Position(s.node);
    start_.push_back(s);
    routes_.push_back(RouteOf(graph, plan, i));
  }
  progress_.assign(routes_.size(), 0);
  for (const Waypoint& w : start_) position_.push_back(w.position);
}

bool TrafficExecution::Observe(size_t robot, const Eigen::Vector2d& p) {
  const auto& route = routes_[robot];
  int& k = progress_[robot];
  position_[robot] = p;
  // Entered the next waypoint (or one further, after a missed report): within 0.6 of a
  // cell of its centre (past the middle between two nodes). Not one further that is where
  // it is now (a step aside and back, a->b->a): near it says nothing about the step aside.
  // (That skip let a robot that never stepped aside count as back, and the one the step
  // made room for met it head-on in the corridor test, docs/traffic.md.)
  const int here = k == 0 ? start_[robot].node : route[k - 1].node;
  const Eigen::Vector2d here_p = k == 0 ? start_[robot].position : route[k - 1].position;
  int allowed = -1;  // computed when needed
  for (int ahead = std::min<int>(k + 2, route.size()); ahead > k; --ahead) {
    if (ahead == k + 2 && graph_->InConflict(route[ahead - 1].node, here)) continue;
    const double d = (p - route[ahead - 1].position).norm();
    if (d < 0.6 * options_.cell_m) {
      if (allowed < 0) allowed = Allowed(robot);
      // In a waypoint it may not enter yet (it drove on before a new plan stopped it): that
      // is no progress but a robot where another's plan goes, whose order the gates no
      // longer protect: re-plan. (Counted as entered, it was told to wait there while the
      // one planned there first was let in: the two met and stood for good.)
      if (ahead > allowed) {
        if (d < (p - here_p).norm()) return false;
        continue;
      }
      k = ahead;
      break;
    }
  }
  if (route.empty() || k >= static_cast<int>(route.size())) return true;
  // Distance to the segment from where it is (last entered) to the next waypoint.
  const Eigen::Vector2d a = k == 0 ? start_[robot].position : route[k - 1].position;
  const Eigen::Vector2d b = route[k].position;
  const Eigen::Vector2d ab = b - a;
  const double u = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm() <= options_.deviation_m;
}

int TrafficExecution::Gate(size_t robot, int* blocker) const {
  if (blocker) *blocker = -1;
  auto closed = [&](size_t i, size_t by) {
    if (blocker) *blocker = static_cast<int>(by);
    return static_cast<int>(i);
  };
  const auto& mine = routes_[robot];
  for (size_t i = 0; i < mine.size(); ++i) {
    if (static_cast<int>(i) < progress_[robot]) continue;  // already there
    for (size_t o = 0; o < routes_.size(); ++o) {
      if (o == robot) continue;
      // Its start node counts as visit -1 at step 0.
      if (graph_->InConflict(start_[o].node, mine[i].node) && progress_[o] < 1 && !routes_[o].empty())
        return closed(i, o);
      const auto& theirs = routes_[o];
      for (size_t j = 0; j < theirs.size(); ++j) {
        if (!graph_->InConflict(theirs[j].node, mine[i].node) || theirs[j].step >= mine[i].step) continue;
        // It must have entered the waypoint after j (left j), and be clear of it.
        if (progress_[o] < static_cast<int>(j) + 2 && j + 1 < theirs.size()) return closed(i, o);
        // (Not for one that has arrived: it may park off its last node's centre, at its target.)
        // (Nor for one that stands at its next node: there it is out of the way by the plan.)
        if (progress_[o] == static_cast<int>(j) + 2 && progress_[o] < static_cast<int>(theirs.size()) &&
            (position_[o] - theirs[j].position).norm() < options_.min_separation_m &&
            (position_[o] - theirs[j + 1].position).norm() > options_.settled_m)
          return closed(i, o);
        if (j + 1 == theirs.size()) return closed(i, o);  // it ends there: never (a planning bug)
      }
    }
  }
  return static_cast<int>(mine.size());
}

int TrafficExecution::BlockedBy(size_t robot) const {
  int blocker = -1;
  const int allowed = Gate(robot, &blocker);
  return allowed <= progress_[robot] && progress_[robot] < static_cast<int>(routes_[robot].size()) ? blocker : -1;
}

std::vector<size_t> FindWaitCycle(const std::vector<int>& waits_for) {
  const size_t n = waits_for.size();
  // Follow the edges from every robot (each has at most one): a walk that comes back to a
  // robot of its own walk has found a cycle. 0 = unvisited, 1 = on this walk, 2 = done.
  std::vector<int> mark(n, 0);
  for (size_t s = 0; s < n; ++s) {
    std::vector<size_t> walk;
    size_t i = s;
    while (mark[i] == 0) {
      mark[i] = 1;
      walk.push_back(i);
      const int next = waits_for[i];
      if (next < 0 || static_cast<size_t>(next) >= n) break;
      i = static_cast<size_t>(next);
    }
    if (mark[i] == 1 && waits_for[i] >= 0 && static_cast<size_t>(waits_for[i]) < n &&
        std::find(walk.begin(), walk.end(), i) != walk.end()) {
      std::vector<size_t> cycle(std::find(walk.begin(), walk.end(), i), walk.end());
      std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
      return cycle;
    }
    for (size_t w : walk) mark[w] = 2;
  }
  return {};
}

}  // namespace sonarfleet::fleet
