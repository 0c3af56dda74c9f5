#include "sim/engine/calibration_run.h"

#include <cstdio>
#include <random>

#include "core/calibration/calibration_manoeuvre.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {

Result<CalibrationSim> RunCalibrationSim(const CalibrationSimOptions& o) {
  using R = Result<CalibrationSim>;
  auto world = LoadWorld(ResolveWorldPath(o.world), {DefaultRobotsDir()});
  if (!world) return R::Failure(world.error());
  CalibrationSim run;
  bool found = false;
  for (const auto& r : world->robots) {
    if (r.id == o.robot_id) {
      run.robot = r;
      found = true;
    }
  }
  if (!found) return R::Failure("world '" + o.world + "' has no robot '" + o.robot_id + "'");
  if (!run.robot.truth.laser) return R::Failure("robot '" + o.robot_id + "' has no laser: it cannot calibrate");
  world->robots = {run.robot};

  // The room: the bounding box of the map's free cells.
  const grid::GridGeometry& g = world->map.geometry();
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      if (!world->map.IsFree(cx, cy)) continue;
      lo = lo.cwiseMin(g.CellCenter(cx, cy));
      hi = hi.cwiseMax(g.CellCenter(cx, cy));
    }
  }
  FleetSimulatorOptions so;
  so.seed = o.seed;
  FleetSimulator sim(*world, so);
  calibration::CalibrationManoeuvre manoeuvre(calibration::RoomManoeuvre(lo, hi, o.wall_margin_m), {});
  std::mt19937_64 rng(o.seed * 31 + 7);
  std::normal_distribution<double> n01(0.0, 1.0);
  StepOutput out;
  const double dt = sim.dt_us() * 1e-6;
  const auto max_steps = static_cast<int64_t>(o.max_duration_s / dt);
  size_t last_step = 0;
  for (int64_t k = 0; k < max_steps && !manoeuvre.done(); ++k) {
    sim.SetCommand(0, manoeuvre.Command(sim.state(0).pose, dt));
    out.Clear();
    sim.Step(&out);
    for (const auto& [i, m] : out.odometry) {
      run.odometry.push_back(m);
      run.input.encoders.push_back({m.utime, m.left_ticks, m.right_ticks});
    }
    for (const auto& [i, s] : out.sonar) run.input.sonar.push_back(s);
    for (const auto& [i, gt] : out.ground_truth) run.ground_truth.push_back(gt);
    for (const auto& [i, s] : out.laser) {
      run.input.scans.push_back(s);
      const geometry::Pose2 p = sim.state(0).pose;
      run.input.reference.push_back(
          {s.utime, geometry::Pose2(p.x + o.reference_noise_m * n01(rng), p.y + o.reference_noise_m * n01(rng),
                                    geometry::NormalizeAngle(p.theta + o.reference_noise_rad * n01(rng)))});
    }
    if (o.progress && manoeuvre.step() != last_step) {
      last_step = manoeuvre.step();
      std::fprintf(stderr, "\rcalibration manoeuvre: step %zu/%zu, %.0f s simulated   ", last_step,
                   manoeuvre.num_steps(), sim.utime() * 1e-6);
    }
  }
  if (o.progress) std::fprintf(stderr, "\n");
  run.manoeuvre_done = manoeuvre.done();
  run.sim_s = sim.utime() * 1e-6;
  run.collisions = sim.state(0).num_collisions;
  return run;
}

}  // namespace sonarfleet::sim
