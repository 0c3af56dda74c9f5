// Sonar MCL's hot path (issue 4): one full update (motion, weights, resampling) of 5000
// particles x 8 sonars, and global initialisation with 100,000 particles plus their
// first full update, on the 40 x 40 m office (its sonar ground-truth map).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "bench_json.h"
#include "core/localization/rival_audit.h"
#include "core/localization/sonar_mcl.h"
#include "core/sensors/sonar_model.h"
#include "sim/engine/world.h"

namespace sonarfleet::bench {
namespace {

struct Setup {
  sim::World world;
  std::shared_ptr<const localization::SonarRangeTable> table;
  double table_build_s = 0;
  std::vector<localization::SonarObservation> obs;
  geometry::Pose2 truth;
};

Setup& Office() {
  static Setup* s = [] {
    auto* setup = new Setup;
    auto world = sim::LoadWorld(sim::ResolveWorldPath("office"), {sim::DefaultRobotsDir()});
    if (!world) {
      std::fprintf(stderr, "mcl_bench: %s\n", world.error().c_str());
      std::exit(1);
    }
    setup->world = std::move(*world);
    const auto t0 = std::chrono::steady_clock::now();
    const grid::OccupancyGrid map = sim::SonarGroundTruthMap(setup->world);
    localization::SonarRangeTableOptions to;
    to.threads = 1;  // one core, like the rest of the figures
    setup->table = std::make_shared<localization::SonarRangeTable>(map, setup->world.robots[0].nominal.sonar.model, to);
    setup->table_build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Real readings of robot r0 at its start, from the simulator's sonar model.
    const auto& model = setup->world.robots[0].nominal;
    setup->truth = setup->world.robots[0].start;
    grid::DistanceFieldOptions df;
    df.unknown_is_occupied = true;
    const sensors::RangeScene scene(grid::DistanceField(map, df), {});
    std::mt19937_64 rng(1);
    for (const auto& m : model.sonar.mounts) {
      const auto e = sensors::SimulateSonarEcho(scene, setup->truth * m.pose, model.sonar.model, rng);
      setup->obs.push_back({m.index, e.range_m, e.status == sensors::SonarStatus::kValid});
    }
    return setup;
  }();
  return *s;
}

void BM_Update5000x8(benchmark::State& state) {
  Setup& s = Office();
  localization::MclOptions o;
  o.min_particles = o.max_particles = 5000;
  o.resample_ess_fraction = 1.1;  // resample at every update: the worst case
  localization::SonarMcl mcl(s.table, s.world.robots[0].nominal, o, 1);
  mcl.InitializeGaussian(s.truth, {0.3, 0.3, 0.1}, 5000);
  const geometry::Pose2 step(0.05, 0.0, 0.01);
  for (auto _ : state) {
    mcl.Predict(step);
    mcl.Correct(s.obs);
    benchmark::DoNotOptimize(mcl.estimate());
  }
  state.counters["particles"] = mcl.estimate().num_particles;
}
BENCHMARK(BM_Update5000x8)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(false);

void BM_GlobalInit100k(benchmark::State& state) {
  Setup& s = Office();
  localization::MclOptions o;
  uint64_t seed = 1;
  for (auto _ : state) {
    localization::SonarMcl mcl(s.table, s.world.robots[0].nominal, o, seed++);
    mcl.InitializeUniform(100000);
    mcl.Predict({0.05, 0.0, 0.0});
    mcl.Correct(s.obs);
    benchmark::DoNotOptimize(mcl.estimate());
  }
}
BENCHMARK(BM_GlobalInit100k)->Unit(benchmark::kMillisecond);

// The rival audit (core/localization/rival_audit.h) on the office map: the readings of
// 3 m of travel (r0 turning on the spot at its start, 0.2 m per rad) searched over the
// whole map. It runs when a filter would become localized and every 3 m while localized.
void BM_RivalAudit(benchmark::State& state) {
  Setup& s = Office();
  const auto& model = s.world.robots[0].nominal;
  std::vector<localization::AuditMount> mounts;
  for (const auto& m : model.sonar.mounts) mounts.push_back({m.index, m.pose});
  localization::RivalAudit audit(localization::RivalAuditOptions{}, mounts);
  const grid::OccupancyGrid map = sim::SonarGroundTruthMap(s.world);
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  const sensors::RangeScene scene(grid::DistanceField(map, df), {});
  std::mt19937_64 rng(2);
  geometry::Pose2 pose = s.truth;
  for (int k = 0; k <= 160; ++k) {
    pose.theta = geometry::NormalizeAngle(s.truth.theta + 0.1 * k);
    std::vector<std::pair<int, double>> readings;
    for (const auto& m : model.sonar.mounts) {
      const auto e = sensors::SimulateSonarEcho(scene, pose * m.pose, model.sonar.model, rng);
      readings.emplace_back(m.index, e.status == sensors::SonarStatus::kValid ? e.range_m : -1.0);
    }
    audit.AddScan(pose, readings);
  }
  const localization::SonarLikelihood likelihood(*s.table);
  localization::RivalAuditResult r;
  for (auto _ : state) {
    r = audit.Audit(pose, *s.table, likelihood);
    benchmark::DoNotOptimize(r);
  }
  state.counters["margin"] = r.margin();
  state.counters["readings"] = r.readings;
}
BENCHMARK(BM_RivalAudit)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(false);

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes& t) {
    auto ms = [&](const std::string& prefix) {
      // The median over repetitions: Google Benchmark names them NAME/repeats:5.
      std::vector<double> v;
      for (const auto& [name, sec] : t)
        if (name.rfind(prefix, 0) == 0) v.push_back(sec * 1e3);
      if (v.empty()) return static_cast<double>(NAN);
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    Setup& s = Office();
    return "{\"update_ms_median\": " + JsonNumber(ms("BM_Update5000x8")) +
           ", \"init_100k_ms\": " + JsonNumber(ms("BM_GlobalInit100k")) +
           ", \"rival_audit_ms_median\": " + JsonNumber(ms("BM_RivalAudit")) +
           ", \"tables_mb\": " + JsonNumber(s.table->memory_bytes() / 1e6) +
           ", \"table_build_s_one_core\": " + JsonNumber(s.table_build_s) +
           ", \"particles\": 5000, \"sonars\": 8, \"world\": \"office\"}";
  });
}
