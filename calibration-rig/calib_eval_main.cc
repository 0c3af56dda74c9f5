// calib-eval [--seed S] [--ref-noise-m M] [--ref-noise-deg D] [--guess-m M] [--guess-deg D]
//   (scripts/eval calib-sim)
// In-process simulation of the laser reference robot in the calibration room with TRUE
// wheel radii and baseline 5 % off nominal and every sonar mounted off its nominal pose;
// it drives the scripted calibration manoeuvre, then calibrates the kinematics and the
// 8 sonars from guesses 30 cm / 15 deg off. The reference trajectory is the simulator's
// ground truth sampled at the laser scan times plus white scan-matching noise (1 cm /
// 0.3 deg by default, seeded), standing in for `calibration-rig slam --trajectory`.
// Prints progress on stderr and ONE JSON object on the last line of stdout.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

#include "core/calibration/calibration_manoeuvre.h"
#include "core/calibration/robot_calibration.h"
#include "core/common/flags.h"
#include "sim/engine/fleet_simulator.h"
#include "sim/engine/world.h"

using namespace sonarfleet;

namespace {

constexpr double kDeg = M_PI / 180.0;

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv);
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double ref_noise_m = flags.Double("ref-noise-m", 0.01);
  const double ref_noise_rad = flags.Double("ref-noise-deg", 0.3) * kDeg;
  const double guess_m = flags.Double("guess-m", 0.30);
  const double guess_rad = flags.Double("guess-deg", 15.0) * kDeg;
  const double offset_pct = flags.Double("kinematics-off-pct", 5.0);
  const std::string world_name = flags.String("world", "calibration");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "calib-eval: %s\n", e.c_str());
    return 2;
  }
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_name), {sim::DefaultRobotsDir()});
  if (!world) {
    std::fprintf(stderr, "calib-eval: %s\n", world.error().c_str());
    return 1;
  }
  // Only the reference robot, with its truth off the nominal model.
  sim::WorldRobot ref;
  bool found = false;
  for (const auto& r : world->robots) {
    if (r.nominal.laser) {
      ref = r;
      found = true;
      break;
    }
  }
  if (!found) {
    std::fprintf(stderr, "calib-eval: world '%s' has no robot with a laser\n", world_name.c_str());
    return 1;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  robot::TrueOffsets off;
  off.wheel_radius_left_pct = offset_pct;
  off.wheel_radius_right_pct = -offset_pct;
  off.baseline_pct = offset_pct;
  for (const auto& m : ref.nominal.sonar.mounts) {
    off.sonars.push_back({m.index, geometry::Pose2(0.03 * u(rng), 0.03 * u(rng), 5.0 * kDeg * u(rng))});
  }
  auto truth = robot::ApplyOffsets(ref.nominal, off);
  if (!truth) {
    std::fprintf(stderr, "calib-eval: %s\n", truth.error().c_str());
    return 1;
  }
  ref.truth = *truth;
  world->robots = {ref};

  // Drive the manoeuvre with feedback on the true pose (what the SLAM pose does on the rig).
  sim::FleetSimulatorOptions so;
  so.seed = seed;
  sim::FleetSimulator sim(*world, so);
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
  calibration::CalibrationManoeuvre manoeuvre(calibration::RoomManoeuvre(lo, hi, 0.8), {});
  calibration::CalibrationInput input;
  std::normal_distribution<double> n01(0.0, 1.0);
  sim::StepOutput out;
  const double dt = sim.dt_us() * 1e-6;
  const int64_t max_steps = static_cast<int64_t>(900.0 / dt);
  size_t last_step = 0;
  for (int64_t k = 0; k < max_steps && !manoeuvre.done(); ++k) {
    sim.SetCommand(0, manoeuvre.Command(sim.state(0).pose, dt));
    out.Clear();
    sim.Step(&out);
    for (const auto& [i, o] : out.odometry) input.encoders.push_back({o.utime, o.left_ticks, o.right_ticks});
    for (const auto& [i, s] : out.sonar) input.sonar.push_back(s);
    for (const auto& [i, s] : out.laser) {
      input.scans.push_back(s);
      const geometry::Pose2 p = sim.state(0).pose;
      input.reference.push_back({s.utime, geometry::Pose2(p.x + ref_noise_m * n01(rng), p.y + ref_noise_m * n01(rng),
                                                         p.theta + ref_noise_rad * n01(rng))});
    }
    if (manoeuvre.step() != last_step) {
      last_step = manoeuvre.step();
      std::fprintf(stderr, "\rmanoeuvre: step %zu/%zu, %.0f s simulated", last_step, manoeuvre.num_steps(), sim.utime() * 1e-6);
    }
  }
  std::fprintf(stderr, "\nmanoeuvre: %s after %.0f s, %d collisions, %zu scans, %zu sonar scans\n",
               manoeuvre.done() ? "done" : "NOT finished", sim.utime() * 1e-6, sim.state(0).num_collisions,
               input.scans.size(), input.sonar.size());

  // Guesses: every sonar 30 cm and 15 deg off its TRUE mount, in a random direction.
  std::vector<geometry::Pose2> guesses;
  std::uniform_real_distribution<double> dir(-M_PI, M_PI);
  for (const auto& m : ref.truth.sonar.mounts) {
    const double a = dir(rng);
    guesses.emplace_back(m.pose.x + guess_m * std::cos(a), m.pose.y + guess_m * std::sin(a),
                         m.pose.theta + (u(rng) < 0 ? -guess_rad : guess_rad));
  }
  const std::clock_t c0 = std::clock();
  const calibration::RobotCalibrationResult r = calibration::CalibrateRobot(ref.nominal, guesses, input, {});
  const double cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;

  const kinematics::DiffDriveParams& tk = ref.truth.kinematics;
  double wheel_err_pct = NAN, baseline_err_pct = NAN;
  if (r.kinematics) {
    const auto& k = r.kinematics->params;
    wheel_err_pct = 100.0 * std::max(std::abs(k.wheel_radius_left_m / tk.wheel_radius_left_m - 1.0),
                                     std::abs(k.wheel_radius_right_m / tk.wheel_radius_right_m - 1.0));
    baseline_err_pct = 100.0 * std::abs(k.baseline_m / tk.baseline_m - 1.0);
    std::fprintf(stderr,
                 "kinematics: r_left %.5f (true %.5f, std %.5f)  r_right %.5f (true %.5f, std %.5f)  baseline %.4f "
                 "(true %.4f, std %.4f)  %d segments, residual %.3f m / %.2f deg\n",
                 k.wheel_radius_left_m, tk.wheel_radius_left_m, r.kinematics->std_wheel_radius_left_m,
                 k.wheel_radius_right_m, tk.wheel_radius_right_m, r.kinematics->std_wheel_radius_right_m, k.baseline_m,
                 tk.baseline_m, r.kinematics->std_baseline_m, r.kinematics->num_segments, r.kinematics->residual_rms_m,
                 r.kinematics->residual_rms_rad / kDeg);
  } else {
    std::fprintf(stderr, "kinematics: FAILED: %s\n", r.kinematics_error.c_str());
  }
  std::fprintf(stderr, "sonar data: %d scans (%d with lines), %d walls, %d readings -> %d observations\n", r.num_scans,
               r.num_scans_with_lines, r.num_walls, r.num_sonar_readings, r.num_observations);
  for (const auto& w : r.walls) {
    std::fprintf(stderr, "  wall n (%.4f, %.4f) d %.4f from (%.2f, %.2f) to (%.2f, %.2f), %d points\n", w.normal.x(),
                 w.normal.y(), w.offset_m, w.a.x(), w.a.y(), w.b.x(), w.b.y(), w.num_inliers);
  }
  double pos_max = 0.0, ang_max = 0.0, std_pos_max = 0.0, std_ang_max = 0.0;
  int failed = 0;
  for (size_t i = 0; i < r.sonars.size(); ++i) {
    const auto& s = r.sonars[i];
    const geometry::Pose2& t = ref.truth.sonar.mounts[i].pose;
    if (!s.calibration) {
      ++failed;
      std::fprintf(stderr, "sonar %d: FAILED: %s\n", s.index, s.error.c_str());
      continue;
    }
    const auto& c = *s.calibration;
    const double pe = (c.pose.translation() - t.translation()).norm();
    const double ae = std::abs(geometry::NormalizeAngle(c.pose.theta - t.theta)) / kDeg;
    pos_max = std::max(pos_max, pe);
    ang_max = std::max(ang_max, ae);
    std_pos_max = std::max({std_pos_max, c.std_x_m, c.std_y_m});
    std_ang_max = std::max(std_ang_max, c.std_theta_rad / kDeg);
    std::fprintf(stderr,
                 "sonar %d: (%.4f, %.4f, %.2f deg) true (%.4f, %.4f, %.2f deg) err %.4f m %.3f deg  std %.4f %.4f m "
                 "%.3f deg  %d/%d readings (%d on the edge), rms %.4f m, %d it\n",
                 s.index, c.pose.x, c.pose.y, c.pose.theta / kDeg, t.x, t.y, t.theta / kDeg, pe, ae, c.std_x_m,
                 c.std_y_m, c.std_theta_rad / kDeg, c.num_inliers, c.num_observations, c.num_edge, c.rms_error_m,
                 c.iterations);
  }
  if (failed > 0) pos_max = ang_max = NAN;
  auto num = [](double v) {
    char b[64];
    if (std::isfinite(v)) {
      std::snprintf(b, sizeof(b), "%.6g", v);
    } else {
      std::snprintf(b, sizeof(b), "null");
    }
    return std::string(b);
  };
  std::printf(
      "{\"wheel_radius_err_pct_max\": %s, \"baseline_err_pct\": %s, \"sonar_pos_err_m_max\": %s, "
      "\"sonar_ang_err_deg_max\": %s, \"solve_cpu_s\": %s, \"sonars_failed\": %d, \"sonar_std_pos_m_max\": %s, "
      "\"sonar_std_ang_deg_max\": %s, \"sim_s\": %s, \"seed\": %llu, \"kinematics_true_off_pct\": %s, "
      "\"guess\": \"%.2f m / %.1f deg off the true mounts\", "
      "\"reference\": \"ground truth at the laser scan times + white noise %.3f m / %.2f deg (seeded), not SLAM\"}\n",
      num(wheel_err_pct).c_str(), num(baseline_err_pct).c_str(), num(pos_max).c_str(), num(ang_max).c_str(),
      num(cpu_s).c_str(), failed, num(std_pos_max).c_str(), num(std_ang_max).c_str(), num(sim.utime() * 1e-6).c_str(),
      static_cast<unsigned long long>(seed), num(offset_pct).c_str(), guess_m, guess_rad / kDeg, ref_noise_m,
      ref_noise_rad / kDeg);
  return failed == 0 && r.kinematics ? 0 : 1;
}
