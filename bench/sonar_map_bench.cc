// Sonar mapping's hot path (issue 3 item 8): one sonar scan (a firing group of 4 sonars of
// the reference robot) integrated into the 40 x 40 m office map at 5 cm with the cone
// model, and one laser scan (URG-04LX, 667 beams) by ray casting for comparison. The
// readings are simulated at 256 seeded poses in the office's free space.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "bench_json.h"
#include "core/io/robot_model_io.h"
#include "core/mapping/laser_mapper.h"
#include "core/mapping/sonar_mapper.h"
#include "core/sensors/laser_model.h"
#include "sim/engine/world.h"

namespace sonarfleet::bench {
namespace {

struct Setup {
  grid::GridGeometry geometry;
  robot::RobotModel model;
  std::vector<std::pair<geometry::Pose2, sensors::SonarScan>> sonar;
  std::vector<std::pair<geometry::Pose2, sensors::LaserScan>> laser;
  double echo_fraction = 0;
};

Setup& Office() {
  static Setup* s = [] {
    auto* setup = new Setup;
    auto world = sim::LoadWorld(sim::ResolveWorldPath("office"), {sim::DefaultRobotsDir()});
    auto model = io::LoadRobotModel(sim::DefaultRobotsDir() + "/reference.yaml");
    if (!world || !model) {
      std::fprintf(stderr, "sonar_map_bench: %s\n", (!world ? world.error() : model.error()).c_str());
      std::exit(1);
    }
    setup->model = *model;
    const grid::OccupancyGrid truth = sim::SonarGroundTruthMap(*world);
    setup->geometry = truth.geometry();
    grid::DistanceFieldOptions df;
    df.unknown_is_occupied = true;
    const grid::DistanceField clearance(truth, df);
    const sensors::RangeScene scene(clearance, {});
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> ux(0, setup->geometry.width_m()), uy(0, setup->geometry.height_m()),
        ut(-M_PI, M_PI);
    int echoes = 0, readings = 0;
    while (setup->sonar.size() < 256) {
      const geometry::Pose2 pose(setup->geometry.origin.x + ux(rng), setup->geometry.origin.y + uy(rng), ut(rng));
      if (clearance.At(pose.translation()) < 0.4) continue;
      sensors::SonarScan scan;
      for (const auto& m : model->sonar.mounts) {
        if (m.group != static_cast<int>(setup->sonar.size() % 2)) continue;
        const auto e = sensors::SimulateSonarEcho(scene, pose * m.pose, model->sonar.model, rng);
        scan.readings.push_back({m.index, e.range_m, e.status, 0});
        ++readings;
        echoes += e.status == sensors::SonarStatus::kValid;
      }
      setup->sonar.emplace_back(pose, scan);
      sensors::LaserScan ls;
      const auto& lm = model->laser->model;
      ls.angle_min_rad = lm.angle_min_rad;
      ls.angle_increment_rad = lm.angle_increment_rad;
      ls.range_min_m = lm.range_min_m;
      ls.range_max_m = lm.range_max_m;
      ls.mount = model->laser->pose;
      ls.ranges = sensors::SimulateLaserScan(scene, pose * ls.mount, lm, rng);
      setup->laser.emplace_back(pose, ls);
    }
    setup->echo_fraction = static_cast<double>(echoes) / readings;
    return setup;
  }();
  return *s;
}

void BM_SonarScanUpdate(benchmark::State& state) {
  Setup& s = Office();
  mapping::SonarMapper mapper(s.geometry, s.model, {});
  for (const auto& [pose, scan] : s.sonar) mapper.Integrate(scan, pose);  // a map with walls in it
  size_t i = 0;
  for (auto _ : state) {
    const auto& [pose, scan] = s.sonar[i++ % s.sonar.size()];
    mapper.Integrate(scan, pose);
    benchmark::DoNotOptimize(mapper.map().log_odds().data());
  }
  state.counters["readings_per_scan"] = static_cast<double>(s.sonar[0].second.readings.size());
}
BENCHMARK(BM_SonarScanUpdate)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(false);

void BM_LaserScanUpdate(benchmark::State& state) {
  Setup& s = Office();
  mapping::LaserMapper mapper(s.geometry, {});
  size_t i = 0;
  for (auto _ : state) {
    const auto& [pose, scan] = s.laser[i++ % s.laser.size()];
    mapper.Integrate(scan, pose);
    benchmark::DoNotOptimize(mapper.map().log_odds().data());
  }
}
BENCHMARK(BM_LaserScanUpdate)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(false);

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes& t) {
    auto us = [&](const std::string& prefix) {
      std::vector<double> v;  // the median over repetitions (NAME/repeats:5)
      for (const auto& [name, sec] : t)
        if (name.rfind(prefix, 0) == 0) v.push_back(sec * 1e6);
      if (v.empty()) return static_cast<double>(NAN);
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    Setup& s = Office();
    const double scan_us = us("BM_SonarScanUpdate");
    return "{\"sonar_scan_update_us_median\": " + JsonNumber(scan_us) +
           ", \"sonar_reading_update_us\": " + JsonNumber(scan_us / s.sonar[0].second.readings.size()) +
           ", \"laser_scan_update_us_median\": " + JsonNumber(us("BM_LaserScanUpdate")) +
           ", \"sonar_echo_fraction\": " + JsonNumber(s.echo_fraction) +
           ", \"readings_per_scan\": 4, \"laser_beams\": 667, \"world\": \"office\", \"resolution_m\": 0.05}";
  });
}
