// fleet-sim's hot path: 32 robots x 8 sonars at 20 Hz (plus odometry and ground truth at
// 50 Hz) in the 40 x 40 m office, each driven by the wandering behaviour, every message
// encoded as LCM would send it. One benchmark iteration = 1 s of simulated time, so
// the real-time factor is 1 / (CPU seconds per iteration).
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <cstdlib>

#include "bench_json.h"
#include "core/bridge/sensor_conversions.h"
#include "core/control/wander.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::bench {
namespace {

constexpr int kRobots = 32;

// The office world with extra robots placed on free cells, at least 0.5 m from walls
// and 1 m from each other, scanning the map in a fixed order (deterministic).
sim::World MakeWorld(int num_robots) {
  auto world = sim::LoadWorld(sim::ResolveWorldPath("office"), {sim::DefaultRobotsDir()});
  if (!world) {
    std::fprintf(stderr, "sim_bench: %s\n", world.error().c_str());
    std::exit(1);
  }
  grid::DistanceFieldOptions df;
  df.unknown_is_occupied = true;
  const grid::DistanceField field(world->map, df);
  const sim::WorldRobot prototype = world->robots.front();
  std::vector<sim::WorldRobot> robots(world->robots.begin(), world->robots.end());
  const auto& g = world->map.geometry();
  const int stride = static_cast<int>(1.3 / g.resolution_m);
  for (int cy = stride / 2; cy < g.height && static_cast<int>(robots.size()) < num_robots; cy += stride) {
    for (int cx = stride / 2; cx < g.width && static_cast<int>(robots.size()) < num_robots; cx += stride) {
      const Eigen::Vector2d p = g.CellCenter(cx, cy);
      if (field.At(p) < 0.5) continue;
      bool clear = true;
      for (const auto& r : robots) clear = clear && (r.start.translation() - p).norm() > 1.0;
      if (!clear) continue;
      sim::WorldRobot r = prototype;
      r.id = "b" + std::to_string(robots.size());
      r.start = {p.x(), p.y(), 0.7 * static_cast<double>(robots.size())};
      robots.push_back(r);
    }
  }
  robots.resize(std::min<size_t>(robots.size(), num_robots));
  world->robots = robots;
  return std::move(*world);
}

template <typename Msg>
size_t Encode(const Msg& msg, std::vector<uint8_t>* buf) {
  const int n = msg.getEncodedSize();
  buf->resize(static_cast<size_t>(n));
  msg.encode(buf->data(), 0, n);
  return static_cast<size_t>(n);
}

void BM_Fleet(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  sim::World world = MakeWorld(n);
  if (static_cast<int>(world.robots.size()) != n) {
    state.SkipWithError("could not place all robots");
    return;
  }
  std::vector<control::Wander> drivers;
  for (int i = 0; i < n; ++i) drivers.emplace_back(control::WanderOptions{}, world.robots[i].nominal.sonar.mounts, i + 1);
  std::vector<std::string> ids;
  for (const auto& r : world.robots) ids.push_back(r.id);
  sim::FleetSimulatorOptions options;
  options.seed = 42;
  sim::FleetSimulator sim(std::move(world), options);
  sim::StepOutput out;
  std::vector<uint8_t> buf;
  size_t bytes = 0;
  int64_t sonar_msgs = 0;
  for (auto _ : state) {
    for (int step = 0; step < 100; ++step) {  // 1 s at 10 ms
      if (step % 5 == 0)
        for (int i = 0; i < n; ++i) sim.SetCommand(i, drivers[i].Command(sim.utime()));
      out.Clear();
      sim.Step(&out);
      for (const auto& [i, m] : out.sonar) {
        drivers[i].OnSonar(m);
        bytes += Encode(bridge::ToLcm(m, ids[i]), &buf);
        ++sonar_msgs;
      }
      for (const auto& [i, m] : out.odometry) {
        drivers[i].OnOdometry(m);
        bytes += Encode(bridge::ToLcm(m, ids[i]), &buf);
      }
      for (const auto& [i, m] : out.ground_truth) bytes += Encode(bridge::ToLcm(m, ids[i]), &buf);
    }
  }
  state.counters["sonar_msgs_per_sim_s"] = static_cast<double>(sonar_msgs) / state.iterations();
  state.counters["bytes_per_sim_s"] = static_cast<double>(bytes) / state.iterations();
}
BENCHMARK(BM_Fleet)->Arg(kRobots)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes& t) {
    auto rtf = [&](const std::string& name) {
      auto it = t.find(name);
      return it == t.end() || it->second <= 0 ? NAN : 1.0 / it->second;
    };
    return std::string("{\"robots\": ") + std::to_string(kRobots) +
           ", \"sonars_per_robot\": 8, \"sonar_rate_hz\": 20, \"world\": \"office\", \"realtime_factor\": " +
           JsonNumber(rtf("BM_Fleet/32/min_time:3.000")) + ", \"realtime_factor_8_robots\": " +
           JsonNumber(rtf("BM_Fleet/8/min_time:3.000")) + "}";
  });
}
