#pragma once
// Goal-independent precomputed heuristic for A* on a Costmap: ALT (A*, Landmarks,
// Triangle inequality; Goldberg & Harrelson, "Computing the shortest path: A* search
// meets graph theory", SODA 2005). Seed 000 (Guadagnino et al. 2019, Sec. I) plans with
// "a variant of an A* algorithm with a precomputed heuristic"; this is ours.
//
// Once per map, exact costs d(L, n) from a few landmarks L to every traversable node are
// computed with Dijkstra. Because the costmap graph is undirected, the triangle
// inequality gives for any nodes n, g:  cost(n, g) >= |d(L, g) - d(L, n)|, so
//   h(n) = max_L |d(L, g) - d(L, n)|
// is admissible and consistent (a maximum of consistent bounds); A* combines it with the
// octile bound by another maximum. Landmarks are chosen by farthest-point selection
// (G&H's "farthest"): each new landmark is the node farthest from the ones already chosen,
// which puts them at the dead ends and corners of the map, where they bound best. (G&H's
// "avoid" selection was tried too: on 300 random queries per map it expanded 15 % fewer
// nodes on willow but 27 % more on the office, and precomputed 2-3x slower.)
//
// Memory: 4 bytes per landmark and free cell (16 landmarks: one 64-byte cache line per
// cell, 26 MB for the willow map, 32 MB for the office); time: one Dijkstra per landmark.
#include <cstdint>
#include <vector>

#include "core/planning/costmap.h"

namespace sonarfleet::planning {

struct LandmarkOptions {
  int num_landmarks = 16;
  // Landmarks go only into components holding at least this fraction of the traversable
  // nodes (the largest component always qualifies); searches elsewhere fall back to octile.
  double min_component_fraction = 0.05;
};

// Exact cost from `source` to every node of the costmap graph (kUnreachable where not
// connected), by Dijkstra. `parent_move`, when given, receives for every reached node the
// move (Costmap::kMoveDx/Dy index) that entered it, 0xFF at the source and unreached nodes.
// With `max_cost`, the search stops there: nodes costlier than it may be left unreached
// (kUnreachable) or hold an upper bound; those within it are exact.
void ComputeCostFrom(const Costmap& costmap, int source_node, std::vector<CostUnits>* cost,
                     std::vector<uint8_t>* parent_move = nullptr, CostUnits max_cost = kUnreachable);

class LandmarkHeuristic {
 public:
  LandmarkHeuristic() = default;
  // Self-contained (keeps no reference), but valid only for the costmap it was built
  // from: same node numbering and costs.
  explicit LandmarkHeuristic(const Costmap& costmap, const LandmarkOptions& options = {});

  // True when built for a costmap with this one's node numbering (same grid size). The
  // table then also serves a costmap of the same grid whose costs are only higher, such
  // as the static map with new obstacles marked: true costs there are no lower, so the
  // bound stays admissible, and h(n) <= c_old(n, m) + h(m) <= c_new(n, m) + h(m) keeps it
  // consistent. (Misused with a costmap that frees cells, those get the octile bound:
  // paths stay valid but may not be optimal.)
  bool CompatibleWith(const Costmap& costmap) const {
    return static_cast<int>(row_of_.size()) == costmap.num_nodes() && stride_ == costmap.stride();
  }
  int num_landmarks() const { return static_cast<int>(landmarks_.size()); }
  int landmark_node(int i) const { return landmarks_[i]; }
  const std::vector<int>& landmark_nodes() const { return landmarks_; }
  // The num_landmarks() distances d(L_i, node) of a node, nullptr when the node is not
  // traversable. kUnreachable where the node is not connected to L_i.
  const CostUnits* Row(int node) const {
    const int32_t r = row_of_[node];
    return r < 0 ? nullptr : table_.data() + table_offset_ + static_cast<size_t>(r) * landmarks_.size();
  }
  // Asks the CPU to fetch a node's row (a search touches each row once: a cache miss).
  void PrefetchRow(int node) const {
    const int32_t r = row_of_[node];
    if (r >= 0) __builtin_prefetch(table_.data() + table_offset_ + static_cast<size_t>(r) * landmarks_.size());
  }
  // ALT lower bound on the cost between nodes a and b: 0 when no landmark is connected
  // to both (or either node is not traversable).
  CostUnits LowerBound(int a, int b) const;

  size_t memory_bytes() const;

 private:

  int stride_ = 0;                 // of the costmap it was built for
  std::vector<int> landmarks_;     // nodes
  std::vector<int32_t> row_of_;    // node -> row of table_, -1 if not traversable
  std::vector<CostUnits> table_;   // row-major: num_traversable x num_landmarks, from table_offset_
  size_t table_offset_ = 0;        // first row on a 64-byte boundary (16 landmarks = one cache line)
};

}  // namespace sonarfleet::planning
