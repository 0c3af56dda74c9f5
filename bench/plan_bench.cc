// Global planning at 5 cm: A* with the precomputed ALT heuristic (core/planning/heuristic.h)
// against plain octile A* and Dijkstra on the same costmap, for fixed start/goal pairs
// (found by Dijkstra from free cells on a 1 m lattice, deterministic). One benchmark
// iteration = one query; every query is also timed on its own and the JSON reports medians.
//
// Two maps: the 40 x 40 m office, whose longest path on the costmap is only ~65 m (the
// double sweep below measures it), so its pairs are 60-65 m; and the real Willow Garage map
// (58 x 47 m), the only shipped 5 cm map with 70-80 m paths, which gives the 75 m figures.
// For scale (issue 4): ROS NavFn takes about 16 ms (Dijkstra) and 12-20 ms (A*) for 60-80 m
// paths on a 40 x 40 m office at 5 cm; Nav2 Smac 2D reports 243 ms for 75 m.
#include <algorithm>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bench_json.h"
#include "core/navigation/explore_target.h"
#include "core/navigation/navigator.h"
#include "core/planning/astar_planner.h"
#include "core/planning/costmap.h"
#include "core/planning/heuristic.h"
#include "core/planning/path_smoother.h"
#include "sim/engine/world.h"

namespace sonarfleet::bench {
namespace {

using planning::AStarOptions;
using planning::AStarPlanner;
using planning::HeuristicKind;

constexpr int kMaxQueries = 16;
constexpr int kPerQueryRunsAlt = 20, kPerQueryRunsOctile = 10, kPerQueryRunsDijkstra = 5;

// CPU time of this thread (ms): per-query samples unaffected by other load on the core.
double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Percentile90(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(0.9 * static_cast<double>(v.size()))) - 1)];
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

enum Scenario { kWillow75 = 0, kOffice = 1, kNumScenarios };
struct ScenarioSpec {
  const char* world;
  double min_path_m, max_path_m, target_path_m;
};
constexpr ScenarioSpec kSpecs[kNumScenarios] = {{"willow", 70.0, 80.0, 75.0}, {"office", 60.0, 65.0, 62.5}};

struct Query {
  Eigen::Vector2d start_m, goal_m;
  double optimal_length_m = 0;  // Dijkstra path through cell centres
  planning::CostUnits optimal_cost = 0;
};

struct Setup {
  grid::OccupancyGrid map;
  planning::Costmap costmap;
  planning::LandmarkHeuristic landmarks;
  double costmap_ms = 0, heuristic_ms = 0;
  double longest_path_m = 0;  // double sweep
  std::vector<Query> queries;
};

double TreePathLengthM(const planning::Costmap& costmap, const std::vector<uint8_t>& parent, int source, int node) {
  double cells = 0;
  for (; node != source; node -= costmap.MoveOffset(parent[node])) cells += parent[node] < 4 ? 1.0 : std::sqrt(2.0);
  return cells * costmap.geometry().resolution_m;
}

int LargestComponent(const planning::Costmap& costmap) {
  int largest = 0;
  for (int c = 1; c < costmap.num_components(); ++c)
    if (costmap.ComponentSize(c) > costmap.ComponentSize(largest)) largest = c;
  return largest;
}

// Free cells on a 1 m lattice with at least 0.4 m clearance, in the largest component.
// Starts are taken in lattice order, spread over the list; each gets the lattice goal
// whose Dijkstra path length is nearest the target, if one is within the range.
std::vector<Query> FindQueries(const planning::Costmap& costmap, const ScenarioSpec& spec) {
  const auto& geo = costmap.geometry();
  const int largest = LargestComponent(costmap);
  std::vector<int> candidates;
  const int step = static_cast<int>(std::lround(1.0 / geo.resolution_m));
  for (int cy = step / 2; cy < geo.height; cy += step)
    for (int cx = step / 2; cx < geo.width; cx += step)
      if (costmap.IsTraversable(cx, cy) && costmap.ClearanceAtCell(cx, cy) >= 0.4 &&
          costmap.Component(costmap.Node(cx, cy)) == largest)
        candidates.push_back(costmap.Node(cx, cy));
  std::vector<Query> queries;
  std::vector<planning::CostUnits> cost;
  std::vector<uint8_t> parent;
  const size_t stride = std::max<size_t>(1, candidates.size() / (4 * kMaxQueries));
  for (size_t si = 0; si < candidates.size() && static_cast<int>(queries.size()) < kMaxQueries; si += stride) {
    const int s = candidates[si];
    planning::ComputeCostFrom(costmap, s, &cost, &parent);
    int best = -1;
    double best_len = 0;
    for (int g : candidates) {
      const double len = TreePathLengthM(costmap, parent, s, g);
      if (len < spec.min_path_m || len > spec.max_path_m) continue;
      if (best < 0 || std::abs(len - spec.target_path_m) < std::abs(best_len - spec.target_path_m)) {
        best = g;
        best_len = len;
      }
    }
    if (best < 0) continue;
    const Eigen::Vector2i sc = costmap.NodeCell(s), gc = costmap.NodeCell(best);
    queries.push_back({geo.CellCenter(sc.x(), sc.y()), geo.CellCenter(gc.x(), gc.y()), best_len, cost[best]});
  }
  return queries;
}

// Longest optimal path found by a double sweep (farthest node from the farthest node of
// an arbitrary start): a lower bound on the costmap's diameter, usually equal to it.
double LongestPathM(const planning::Costmap& costmap) {
  const int largest = LargestComponent(costmap);
  int s = -1;
  for (int n = 0; n < costmap.num_nodes() && s < 0; ++n)
    if (costmap.NodeUnits(n) != 0 && costmap.Component(n) == largest) s = n;
  std::vector<planning::CostUnits> cost;
  std::vector<uint8_t> parent;
  double longest = 0;
  for (int sweep = 0; sweep < 2; ++sweep) {
    planning::ComputeCostFrom(costmap, s, &cost, &parent);
    int far = s;
    longest = 0;
    for (int n = 0; n < costmap.num_nodes(); ++n) {
      if (cost[n] == planning::kUnreachable) continue;
      const double len = TreePathLengthM(costmap, parent, s, n);
      if (len > longest) {
        longest = len;
        far = n;
      }
    }
    s = far;
  }
  return longest;
}

Setup& GetSetup(Scenario scenario) {
  static Setup* setups[kNumScenarios] = {};
  if (setups[scenario] != nullptr) return *setups[scenario];
  const ScenarioSpec& spec = kSpecs[scenario];
  auto world = sim::LoadWorld(sim::ResolveWorldPath(spec.world), {sim::DefaultRobotsDir()});
  if (!world) {
    std::fprintf(stderr, "plan_bench: %s\n", world.error().c_str());
    std::exit(1);
  }
  auto* s = new Setup;
  s->map = world->map;
  const double t0 = ThreadCpuMs();
  s->costmap = planning::Costmap(world->map);
  const double t1 = ThreadCpuMs();
  s->landmarks = planning::LandmarkHeuristic(s->costmap);
  const double t2 = ThreadCpuMs();
  s->costmap_ms = t1 - t0;
  s->heuristic_ms = t2 - t1;
  s->longest_path_m = LongestPathM(s->costmap);
  s->queries = FindQueries(s->costmap, spec);
  if (s->queries.empty()) {
    std::fprintf(stderr, "plan_bench: no start/goal pair with a %g-%g m path in %s\n", spec.min_path_m,
                 spec.max_path_m, spec.world);
    std::exit(1);
  }
  setups[scenario] = s;
  return *s;
}

// Per-query wall times (ms) by scenario and planner, for the medians in the JSON.
std::map<std::string, std::vector<double>>& Samples() {
  static std::map<std::string, std::vector<double>> samples;
  return samples;
}

std::string Key(Scenario scenario, const char* what) { return std::string(kSpecs[scenario].world) + "/" + what; }

const char* KindName(HeuristicKind kind) {
  return kind == HeuristicKind::kLandmarks ? "alt" : (kind == HeuristicKind::kOctile ? "octile" : "dijkstra");
}

void BM_Plan(benchmark::State& state, Scenario scenario, HeuristicKind kind) {
  Setup& s = GetSetup(scenario);
  AStarOptions options;
  options.heuristic = kind;
  AStarPlanner planner(s.costmap, &s.landmarks, options);
  size_t q = 0;
  int64_t expanded = 0;
  auto& samples = Samples()[Key(scenario, KindName(kind))];
  for (auto _ : state) {
    const Query& query = s.queries[q++ % s.queries.size()];
    const double t0 = ThreadCpuMs();
    planning::PlanResult r = planner.Plan(query.start_m, query.goal_m);
    const double t1 = ThreadCpuMs();
    benchmark::DoNotOptimize(r);
    if (!r.ok() || r.path.cost_units != query.optimal_cost) {
      state.SkipWithError("planner failed or was not optimal");
      return;
    }
    samples.push_back(t1 - t0);
    expanded += r.stats.expanded;
  }
  state.counters["expanded"] = static_cast<double>(expanded) / static_cast<double>(state.iterations());
  state.counters["queries"] = static_cast<double>(s.queries.size());
}

void BM_Smooth(benchmark::State& state, Scenario scenario) {
  Setup& s = GetSetup(scenario);
  AStarPlanner planner(s.costmap, &s.landmarks);
  std::vector<std::vector<Eigen::Vector2d>> raw;
  for (const Query& q : s.queries) raw.push_back(planner.Plan(q.start_m, q.goal_m).path.points_m);
  size_t q = 0;
  auto& samples = Samples()[Key(scenario, "smooth")];
  for (auto _ : state) {
    const double t0 = ThreadCpuMs();
    planning::SmoothedPath p = planning::SmoothPath(s.costmap, raw[q++ % raw.size()]);
    const double t1 = ThreadCpuMs();
    benchmark::DoNotOptimize(p);
    samples.push_back(t1 - t0);
  }
}

// Exploring by plan (navigation::FarExploreTarget, the navigator's default options): from
// each query's start, with the 400 visited points it keeps at most (a 2 m circle round the
// start), on the navigator's exploring costmap of the same map.
void BM_ExploreTarget(benchmark::State& state, Scenario scenario) {
  Setup& s = GetSetup(scenario);
  navigation::NavigatorOptions nav_options;
  nav_options.costmap = s.costmap.options();
  const planning::Costmap wide(s.map, navigation::ExploreCostmapOptions(nav_options));
  std::vector<Eigen::Vector2d> visited;
  size_t q = 0;
  auto& samples = Samples()[Key(scenario, "explore_target")];
  for (auto _ : state) {
    const Query& query = s.queries[q++ % s.queries.size()];
    visited.clear();
    for (int k = 0; k < 400; ++k)
      visited.push_back(query.start_m + 2.0 * Eigen::Vector2d(std::cos(k * 0.0157), std::sin(k * 0.0157)));
    const double t0 = ThreadCpuMs();
    const auto target = navigation::FarExploreTarget(wide, query.start_m, visited);
    const double t1 = ThreadCpuMs();
    benchmark::DoNotOptimize(target);
    if (!target) {
      state.SkipWithError("no exploring target");
      return;
    }
    samples.push_back(t1 - t0);
  }
}

// Fixed iteration counts, multiples of the query count: every query runs equally often.
BENCHMARK_CAPTURE(BM_Plan, willow75_alt, kWillow75, HeuristicKind::kLandmarks)
    ->Iterations(kPerQueryRunsAlt * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, willow75_octile, kWillow75, HeuristicKind::kOctile)
    ->Iterations(kPerQueryRunsOctile * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, willow75_dijkstra, kWillow75, HeuristicKind::kNone)
    ->Iterations(kPerQueryRunsDijkstra * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Smooth, willow75, kWillow75)->Iterations(5 * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, office_alt, kOffice, HeuristicKind::kLandmarks)
    ->Iterations(kPerQueryRunsAlt * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, office_octile, kOffice, HeuristicKind::kOctile)
    ->Iterations(kPerQueryRunsOctile * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, office_dijkstra, kOffice, HeuristicKind::kNone)
    ->Iterations(kPerQueryRunsDijkstra * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Smooth, office, kOffice)->Iterations(5 * kMaxQueries)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ExploreTarget, office, kOffice)->Iterations(2 * kMaxQueries)->Unit(benchmark::kMillisecond);

// The figures of one scenario; `prefix` is prepended to every key.
void AddScenario(Scenario scenario, const std::string& prefix, const std::string& suffix, std::string* j) {
  Setup& s = GetSetup(scenario);
  auto add = [&](const std::string& k, double v) { *j += ", \"" + prefix + k + "\": " + JsonNumber(v); };
  AStarPlanner alt(s.costmap, &s.landmarks);
  AStarOptions octile_options;
  octile_options.heuristic = HeuristicKind::kOctile;
  AStarPlanner octile(s.costmap, &s.landmarks, octile_options);
  std::vector<double> length, optimal, ratio, cost_ratio, smoothed, expanded_alt, expanded_octile;
  for (const Query& q : s.queries) {
    const planning::PlanResult r = alt.Plan(q.start_m, q.goal_m);
    const planning::PlanResult o = octile.Plan(q.start_m, q.goal_m);
    if (!r.ok() || !o.ok()) continue;
    length.push_back(r.path.length_m);
    optimal.push_back(q.optimal_length_m);
    ratio.push_back(r.path.length_m / q.optimal_length_m);
    cost_ratio.push_back(static_cast<double>(r.path.cost_units) / static_cast<double>(q.optimal_cost));
    smoothed.push_back(planning::SmoothPath(s.costmap, r.path.points_m).length_m);
    expanded_alt.push_back(r.stats.expanded);
    expanded_octile.push_back(o.stats.expanded);
  }
  const auto& samples = Samples();
  auto median = [&](const char* what) {
    auto it = samples.find(Key(scenario, what));
    return it == samples.end() ? NAN : Median(it->second);
  };
  auto p90 = [&](const char* what) {
    auto it = samples.find(Key(scenario, what));
    return it == samples.end() ? NAN : Percentile90(it->second);
  };
  *j += ", \"" + prefix + "world\": \"" + kSpecs[scenario].world + "\"";
  add("queries", static_cast<double>(s.queries.size()));
  add("astar" + suffix + "_ms_median", median("alt"));
  add("astar" + suffix + "_ms_p90", p90("alt"));
  add("astar_octile" + suffix + "_ms_median", median("octile"));
  add("dijkstra" + suffix + "_ms_median", median("dijkstra"));
  add("path_length_m", Mean(length));
  add("optimal_grid_path_m", Mean(optimal));
  add("length_ratio", Mean(ratio));
  add("cost_ratio", Mean(cost_ratio));
  add("smoothed_length_m", Mean(smoothed));
  add("smooth_ms_median", median("smooth"));
  if (scenario == kOffice) add("explore_target_ms_median", median("explore_target"));
  add("expanded_alt_mean", Mean(expanded_alt));
  add("expanded_octile_mean", Mean(expanded_octile));
  add("longest_path_m", s.longest_path_m);
  add("landmarks", s.landmarks.num_landmarks());
  add("heuristic_precompute_ms", s.heuristic_ms);
  add("heuristic_mb", static_cast<double>(s.landmarks.memory_bytes()) / (1024.0 * 1024.0));
  add("costmap_build_ms", s.costmap_ms);
  add("costmap_mb", static_cast<double>(s.costmap.memory_bytes()) / (1024.0 * 1024.0));
}

std::string Summarize() {
  std::string j = "{\"resolution_m\": 0.05";
  AddScenario(kWillow75, "", "_75m", &j);
  AddScenario(kOffice, "office_", "", &j);
  return j + "}";
}

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes&) { return Summarize(); });
}
