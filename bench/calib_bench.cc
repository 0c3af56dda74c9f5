// Calibration solve time (issue 3 item 8) on one simulated calibration run of the
// reference robot (sim/engine/calibration_run.h, 5 min of manoeuvre): the kinematic fit,
// building the sonar observations (line extraction of every scan, wall map, motion
// compensation), one sonar's Gauss-Newton from a guess 30 cm / 15 deg off, and the
// whole robot (kinematics + observations + 8 sonars).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "bench_json.h"
#include "core/calibration/robot_calibration.h"
#include "sim/engine/calibration_run.h"

namespace sonarfleet::bench {
namespace {

struct Setup {
  sim::CalibrationSim run;
  std::vector<geometry::StampedPose> odometry;
  calibration::SonarDataset data;
  std::vector<geometry::Pose2> guesses;
};

Setup& Data() {
  static Setup* s = [] {
    auto* setup = new Setup;
    auto run = sim::RunCalibrationSim({});
    if (!run) {
      std::fprintf(stderr, "calib_bench: %s\n", run.error().c_str());
      std::exit(1);
    }
    setup->run = std::move(*run);
    setup->odometry = calibration::IntegrateEncoders(setup->run.input.encoders, setup->run.robot.truth.kinematics);
    const auto& in = setup->run.input;
    setup->data = calibration::BuildSonarObservations(in.scans, in.sonar, in.reference, setup->odometry, {});
    for (const auto& m : setup->run.robot.truth.sonar.mounts) {
      setup->guesses.emplace_back(m.pose.x + 0.3 * std::cos(m.index), m.pose.y + 0.3 * std::sin(m.index),
                                  m.pose.theta + (m.index % 2 ? 15 : -15) * M_PI / 180.0);
    }
    return setup;
  }();
  return *s;
}

void BM_Kinematics(benchmark::State& state) {
  const Setup& s = Data();
  for (auto _ : state) {
    auto r = calibration::CalibrateKinematics(s.run.input.reference, s.run.input.encoders,
                                              s.run.robot.nominal.kinematics, {});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Kinematics)->Unit(benchmark::kMillisecond);

void BM_SonarObservations(benchmark::State& state) {
  const Setup& s = Data();
  const auto& in = s.run.input;
  for (auto _ : state) {
    auto d = calibration::BuildSonarObservations(in.scans, in.sonar, in.reference, s.odometry, {});
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_SonarObservations)->Unit(benchmark::kMillisecond);

void BM_OneSonar(benchmark::State& state) {
  const Setup& s = Data();
  for (auto _ : state) {
    auto r = calibration::CalibrateSonar(0, s.data.observations, s.guesses[0], {});
    if (!r.ok()) state.SkipWithError(r.error().c_str());
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_OneSonar)->Unit(benchmark::kMillisecond);

void BM_WholeRobot(benchmark::State& state) {
  const Setup& s = Data();
  for (auto _ : state) {
    auto r = calibration::CalibrateRobot(s.run.robot.nominal, s.guesses, s.run.input, {});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_WholeRobot)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sonarfleet::bench

int main(int argc, char** argv) {
  using namespace sonarfleet::bench;
  return RunAndPrintJson(argc, argv, [](const RunTimes& t) {
    auto ms = [&](const char* name) {
      auto it = t.find(name);
      return it == t.end() ? NAN : it->second * 1e3;
    };
    const Setup& s = Data();
    return "{\"kinematics_ms\": " + JsonNumber(ms("BM_Kinematics")) +
           ", \"sonar_observations_ms\": " + JsonNumber(ms("BM_SonarObservations")) +
           ", \"one_sonar_ms\": " + JsonNumber(ms("BM_OneSonar")) +
           ", \"whole_robot_ms\": " + JsonNumber(ms("BM_WholeRobot")) +
           ", \"scans\": " + std::to_string(s.run.input.scans.size()) +
           ", \"sonar_observations\": " + std::to_string(s.data.observations.size()) + "}";
  });
}
