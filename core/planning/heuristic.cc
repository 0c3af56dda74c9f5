#include "core/planning/heuristic.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <array>
#include <utility>

namespace sonarfleet::planning {

namespace {

// Monotone integer priority queue for Dijkstra (radix heap; Ahuja, Mehlhorn, Orlin &
// Tarjan 1990): bucket b holds keys whose highest bit differing from the last popped key
// is b - 1, so a pop only redistributes one bucket into lower ones. Keys pushed must not
// be below the last popped key.
class RadixHeap {
 public:
  bool empty() const { return size_ == 0; }
  void Push(CostUnits key, int node) {
    buckets_[BucketOf(key)].push_back({key, node});
    ++size_;
  }
  // Pops an entry with the minimum key.
  std::pair<CostUnits, int> Pop() {
    if (buckets_[0].empty()) {
      size_t b = 1;
      while (buckets_[b].empty()) ++b;
      CostUnits min_key = buckets_[b].front().first;
      for (const auto& e : buckets_[b]) min_key = std::min(min_key, e.first);
      last_ = min_key;
      for (const auto& e : buckets_[b]) buckets_[BucketOf(e.first)].push_back(e);
      buckets_[b].clear();
    }
    const std::pair<CostUnits, int> top = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    return top;
  }

 private:
  size_t BucketOf(CostUnits key) const {
    const CostUnits diff = key ^ last_;
    return diff == 0 ? 0 : static_cast<size_t>(32 - __builtin_clz(diff));
  }
  std::array<std::vector<std::pair<CostUnits, int>>, 33> buckets_;
  CostUnits last_ = 0;
  size_t size_ = 0;
};

}  // namespace

void ComputeCostFrom(const Costmap& costmap, int source_node, std::vector<CostUnits>* cost,
                     std::vector<uint8_t>* parent_move, CostUnits max_cost) {
  const int n = costmap.num_nodes();
  cost->assign(static_cast<size_t>(n), kUnreachable);
  if (parent_move != nullptr) parent_move->assign(static_cast<size_t>(n), 0xFF);
  if (source_node < 0 || source_node >= n || costmap.NodeUnits(source_node) == 0) return;
  RadixHeap open;
  CostUnits* d = cost->data();
  d[source_node] = 0;
  open.Push(0, source_node);
  while (!open.empty()) {
    const auto [g, node] = open.Pop();
    if (g != d[node]) continue;  // stale entry
    if (g > max_cost) break;
    for (int m = 0; m < Costmap::kNumMoves; ++m) {
      const CostUnits step = costmap.MoveCost(node, m);
      if (step == kUnreachable) continue;
      const uint64_t ng = static_cast<uint64_t>(g) + step;
      const int to = node + costmap.MoveOffset(m);
      // Costs stay below 2^32 - 1 on any real map (see kUnitsPerCell); a dropped sum would
      // make a connected node look unreachable and ALT inadmissible.
      assert(ng < kUnreachable);
      if (ng >= d[to]) continue;
      d[to] = static_cast<CostUnits>(ng);
      if (parent_move != nullptr) (*parent_move)[to] = static_cast<uint8_t>(m);
      open.Push(d[to], to);
    }
  }
}

LandmarkHeuristic::LandmarkHeuristic(const Costmap& costmap, const LandmarkOptions& options)
    : stride_(costmap.stride()) {
  const int n = costmap.num_nodes();
  row_of_.assign(static_cast<size_t>(n), -1);
  int rows = 0;
  for (int node = 0; node < n; ++node)
    if (costmap.NodeUnits(node) != 0) row_of_[node] = rows++;
  if (rows == 0 || options.num_landmarks <= 0) return;

  // Components that get landmarks.
  int largest = 0;
  for (int c = 1; c < costmap.num_components(); ++c)
    if (costmap.ComponentSize(c) > costmap.ComponentSize(largest)) largest = c;
  std::vector<char> eligible(static_cast<size_t>(costmap.num_components()), 0);
  for (int c = 0; c < costmap.num_components(); ++c)
    eligible[c] = c == largest || costmap.ComponentSize(c) >= options.min_component_fraction * rows;

  // Farthest-point selection (G&H 2005): start from the node farthest from an arbitrary
  // one (the first node of the largest component), then repeatedly take the eligible
  // node whose cost to its nearest landmark is largest; ties go to the lower node index.
  std::vector<CostUnits> cost;
  int seed = -1;
  for (int node = 0; node < n && seed < 0; ++node)
    if (costmap.NodeUnits(node) != 0 && costmap.Component(node) == largest) seed = node;
  ComputeCostFrom(costmap, seed, &cost);
  int next = seed;
  for (int node = 0; node < n; ++node)
    if (cost[node] != kUnreachable && cost[node] > cost[next]) next = node;

  // Cost from every eligible node to its nearest landmark so far (uint64: "unreached" above
  // every cost, so a component without a landmark is picked first).
  constexpr uint64_t kNotCovered = uint64_t{1} << 40;
  std::vector<uint64_t> nearest(static_cast<size_t>(n), 0);
  for (int node = 0; node < n; ++node)
    if (costmap.NodeUnits(node) != 0 && eligible[costmap.Component(node)]) nearest[node] = kNotCovered;

  const size_t k = static_cast<size_t>(options.num_landmarks);
  constexpr size_t kAlign = 64 / sizeof(CostUnits);
  table_.assign(static_cast<size_t>(rows) * k + kAlign, kUnreachable);
  table_offset_ = (kAlign - (reinterpret_cast<uintptr_t>(table_.data()) / sizeof(CostUnits)) % kAlign) % kAlign;
  CostUnits* table = table_.data() + table_offset_;
  for (size_t l = 0; l < k; ++l) {
    if (nearest[next] == 0) break;  // every eligible node is a landmark already
    landmarks_.push_back(next);
    ComputeCostFrom(costmap, next, &cost);
    for (int node = 0; node < n; ++node)
      if (row_of_[node] >= 0) table[static_cast<size_t>(row_of_[node]) * k + l] = cost[node];
    int best = -1;
    for (int node = 0; node < n; ++node) {
      if (nearest[node] == 0) continue;
      nearest[node] = std::min<uint64_t>(nearest[node], cost[node] == kUnreachable ? kNotCovered : cost[node]);
      if (best < 0 || nearest[node] > nearest[best]) best = node;
    }
    if (best < 0) break;
    next = best;
  }

  // Fewer landmarks than asked (tiny maps): repack the rows.
  const size_t num = landmarks_.size();
  if (num < k) {
    for (size_t r = 0; r < static_cast<size_t>(rows); ++r)
      for (size_t l = 0; l < num; ++l) table[r * num + l] = table[r * k + l];
  }
}

CostUnits LandmarkHeuristic::LowerBound(int a, int b) const {
  const CostUnits* ra = Row(a);
  const CostUnits* rb = Row(b);
  if (ra == nullptr || rb == nullptr) return 0;
  CostUnits h = 0;
  for (size_t l = 0; l < landmarks_.size(); ++l) {
    if (ra[l] == kUnreachable || rb[l] == kUnreachable) continue;
    h = std::max(h, ra[l] > rb[l] ? ra[l] - rb[l] : rb[l] - ra[l]);
  }
  return h;
}

size_t LandmarkHeuristic::memory_bytes() const {
  return table_.size() * sizeof(CostUnits) + row_of_.size() * sizeof(int32_t) + landmarks_.size() * sizeof(int);
}

}  // namespace sonarfleet::planning
