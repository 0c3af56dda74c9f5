// calib-eval [--seed S] [--world NAME] [--reference slam|truth] [--no-wall-refinement] [--ref-noise-m M] [--ref-noise-deg D] [--guess-m M]
//   [--guess-deg D] [--write-log OUT.lcmlog] [--write-trajectory OUT.txt] [--out CALIB.yaml]
//   (scripts/eval calib-sim)
// In-process simulation of the laser reference robot in maps/calibration-eval.world.yaml:
// TRUE wheel radii and baseline 5 % off nominal and all 8 sonars mounted off (up to 3 cm,
// 5 deg). It drives the scripted calibration manoeuvre, then calibrates the kinematics and
// the 8 sonars from guesses 30 cm / 15 deg off their true mounts (random directions,
// seeded). The reference trajectory is, by default, the laser SLAM front end's (core/slam,
// nominal odometry as the prior, refined on the room's walls: rig::SlamReference);
// --reference truth uses the simulator's ground truth at the laser scan times plus white
// scan-matching noise (1 cm / 0.3 deg by default, seeded). --write-log / --write-trajectory keep the run
// for `calibration-rig calibrate`. Progress on stderr, ONE JSON object on the last line.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

#include "calibration-rig/node/calibration_sim.h"
#include "calibration-rig/node/slam_reference.h"
#include "core/calibration/robot_calibration.h"
#include "core/common/flags.h"
#include "core/io/calibration_io.h"
#include "core/io/trajectory_io.h"

using namespace sonarfleet;

namespace {

constexpr double kDeg = M_PI / 180.0;

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"no-wall-refinement"});
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double ref_noise_m = flags.Double("ref-noise-m", 0.01);
  const double ref_noise_rad = flags.Double("ref-noise-deg", 0.3) * kDeg;
  const double guess_m = flags.Double("guess-m", 0.30);
  const double guess_rad = flags.Double("guess-deg", 15.0) * kDeg;
  const std::string world_name = flags.String("world", "calibration-eval");
  const std::string log_out = flags.String("write-log", "");
  const std::string trajectory_out = flags.String("write-trajectory", "");
  const std::string calibration_out = flags.String("out", "");
  const std::string reference_kind = flags.String("reference", "slam");
  const bool refine_on_walls = !flags.Bool("no-wall-refinement");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "calib-eval: %s\n", e.c_str());
    return 2;
  }
  if (reference_kind != "slam" && reference_kind != "truth") {
    std::fprintf(stderr, "calib-eval: --reference must be slam or truth, not '%s'\n", reference_kind.c_str());
    return 2;
  }
  sim::CalibrationSimOptions so;
  so.world = world_name;
  so.seed = seed;
  // With the SLAM reference the simulator's reference is the exact truth it is scored on.
  so.reference_noise_m = reference_kind == "slam" ? 0.0 : ref_noise_m;
  so.reference_noise_rad = reference_kind == "slam" ? 0.0 : ref_noise_rad;
  so.progress = true;
  auto run = sim::RunCalibrationSim(so);
  if (!run) {
    std::fprintf(stderr, "calib-eval: %s\n", run.error().c_str());
    return 1;
  }
  const sim::WorldRobot& ref = run->robot;
  std::string reference_text;
  double reference_cpu_s = 0.0, reference_scale_err_pct = NAN, reference_rpe100_m = NAN;
  // How far the reference is from the truth after a rigid alignment (its scale error is
  // what the kinematic fit cannot remove).
  const std::vector<geometry::StampedPose> truth_reference = run->input.reference;
  if (reference_kind == "slam") {
    rig::SlamReferenceStats st;
    rig::SlamReferenceOptions ro;
    ro.refine_on_walls = refine_on_walls;
    const std::clock_t r0 = std::clock();
    run->input.reference = rig::SlamReference(run->input.scans, run->odometry, ro, &st);
    reference_cpu_s = double(std::clock() - r0) / CLOCKS_PER_SEC;
    std::fprintf(stderr,
                 "reference: laser SLAM over %d scans (%d degenerate, %d poor, %d failed), %s (%d walls, %d poses "
                 "kept, mean correction %.4f m), %.2f s CPU\n",
                 st.scans, st.degenerate, st.poor, st.failed, refine_on_walls ? "refined on the walls" : "not refined",
                 st.walls.walls, st.walls.kept, st.walls.mean_correction_m, reference_cpu_s);
    // Scale: path length over 10 s windows against the truth's (a uniform scale error of the
    // reference is a uniform error of both wheel radii and the baseline).
    double ds = 0.0, dt = 0.0, rpe = 0.0;
    int pairs = 0;
    for (size_t i = 0, j = 0; i < run->input.reference.size(); ++i) {
      while (j < truth_reference.size() && truth_reference[j].utime < run->input.reference[i].utime) ++j;
      if (j >= truth_reference.size()) break;
      const size_t k = i + 100;
      if (k >= run->input.reference.size() || j + (k - i) >= truth_reference.size()) break;
      const auto& tj = truth_reference[j];
      const auto& tk = truth_reference[j + (k - i)];
      if (tj.utime != run->input.reference[i].utime || tk.utime != run->input.reference[k].utime) continue;
      const geometry::Pose2 e = geometry::Between(run->input.reference[i].pose, run->input.reference[k].pose);
      const geometry::Pose2 t = geometry::Between(tj.pose, tk.pose);
      ds += e.translation().norm();
      dt += t.translation().norm();
      rpe += (e.translation() - t.translation()).norm();
      ++pairs;
    }
    reference_scale_err_pct = dt > 0 ? 100.0 * (ds / dt - 1.0) : NAN;
    reference_rpe100_m = pairs > 0 ? rpe / pairs : NAN;
    std::fprintf(stderr, "reference vs truth over 10 s (100 scans): scale %+.3f %%, mean translation error %.4f m\n",
                 reference_scale_err_pct, reference_rpe100_m);
    reference_text = refine_on_walls ? "laser SLAM front end (core/slam), nominal odometry as the prior, refined on the walls"
                                     : "laser SLAM front end (core/slam), nominal odometry as the prior, not refined";
  } else {
    char b[160];
    std::snprintf(b, sizeof(b), "ground truth at the laser scan times + white noise %.3f m / %.2f deg (seeded), not SLAM",
                  ref_noise_m, ref_noise_rad / kDeg);
    reference_text = b;
  }
  const calibration::CalibrationInput& input = run->input;
  std::fprintf(stderr, "manoeuvre: %s after %.0f s, %d collisions, %zu scans, %zu sonar scans\n",
               run->manoeuvre_done ? "done" : "NOT finished", run->sim_s, run->collisions, input.scans.size(),
               input.sonar.size());
  if (!log_out.empty()) {
    if (const Status st = rig::WriteCalibrationLog(log_out, *run); !st.ok()) {
      std::fprintf(stderr, "calib-eval: %s\n", st.error().c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote: %s\n", log_out.c_str());
  }
  if (!trajectory_out.empty()) {
    char comment[160];
    std::snprintf(comment, sizeof(comment), "calib-eval seed %llu: %s", static_cast<unsigned long long>(seed),
                  reference_text.c_str());
    if (const Status st = io::SaveTrajectory(trajectory_out, input.reference, comment); !st.ok()) {
      std::fprintf(stderr, "calib-eval: %s\n", st.error().c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote: %s\n", trajectory_out.c_str());
  }

  std::mt19937_64 rng(seed * 977 + 3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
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
  if (!calibration_out.empty()) {
    const auto rec = calibration::ToRecord(r, ref.id, ref.nominal.name, input.reference.back().utime,
                                           "calib-eval seed " + std::to_string(seed));
    if (const Status st = io::SaveCalibration(calibration_out, rec); !st.ok()) {
      std::fprintf(stderr, "calib-eval: %s\n", st.error().c_str());
      return 1;
    }
    std::fprintf(stderr, "wrote: %s\n", calibration_out.c_str());
  }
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
      "\"sonar_std_ang_deg_max\": %s, \"sim_s\": %s, \"seed\": %llu, \"world\": \"%s\", "
      "\"guess\": \"%.2f m / %.1f deg off the true mounts\", "
      "\"reference_cpu_s\": %s, \"reference_scale_err_pct\": %s, \"reference_rpe100_m\": %s, \"reference\": \"%s\"}\n",
      num(wheel_err_pct).c_str(), num(baseline_err_pct).c_str(), num(pos_max).c_str(), num(ang_max).c_str(),
      num(cpu_s).c_str(), failed, num(std_pos_max).c_str(), num(std_ang_max).c_str(), num(run->sim_s).c_str(),
      static_cast<unsigned long long>(seed), world_name.c_str(), guess_m, guess_rad / kDeg, num(reference_cpu_s).c_str(),
      num(reference_scale_err_pct).c_str(), num(reference_rpe100_m).c_str(), reference_text.c_str());
  return failed == 0 && r.kinematics ? 0 : 1;
}
