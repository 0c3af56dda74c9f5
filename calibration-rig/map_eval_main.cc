// map-eval [--worlds office,classroom] [--poses chain|truth] [--walls rigid|full|off] [--loop-closure] [--seed S] [--spacing M] [--passes 1|2|3] [--out-dir DIR]
//          [--trajectory-out NAME]   (DIR/<world>-NAME: utime, SLAM pose, true pose per scan)
//          [--slam-prior-weight W] [--slam-prior-rot W]   (the survey's odometry prior, for experiments)
//          [--align-to-truth]   (diagnosis: the SLAM trajectory rigidly aligned to the truth before mapping)
//          [--max-sim-s S] [--occupied L] [--free L] [--free-at-echo W] [--arc-half-thickness M]
//          [--arc-on-free W] [--no-echo-clearing M] [--arc-support F] [--arc-support-window CELLS]
//          (the mapper's options, for experiments)
// Sonar mapping with known poses in simulation (issue 3 item 5): the laser reference robot
// drives a covering route through each world; its sonar scans are mapped with the cone
// model (core/mapping/sonar_mapper.h) and its laser scans by ray casting, and both maps
// are compared with the world's ground truth as a sonar sees it. --poses chain (default) is
// the rig's whole pipeline: the robot (wheels 5 % off, sonars mounted off: the
// calibration-eval world's robot) is first calibrated in the calibration room on the laser
// SLAM trajectory (calib-eval's run), then drives the route; its encoder ticks are dead
// reckoned with the CALIBRATED kinematics as the SLAM prior, the laser SLAM trajectory
// (started at the robot's known start pose) places the scans, and the sonars are mapped with
// the CALIBRATED mounts. --poses truth maps with the simulator's true poses and a perfect
// robot model instead. Writes per world
// DIR/<world>-sonar-map.{yaml,pgm} and DIR/<world>-maps.png (sonar | laser | ground truth)
// and prints, as the last stdout line, one JSON object keyed by world name
// (scripts/eval sonar-map).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "calibration-rig/node/slam_reference.h"
#include "core/calibration/robot_calibration.h"
#include "core/common/flags.h"
#include "core/common/split.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"
#include "core/mapping/laser_mapper.h"
#include "core/mapping/map_comparison.h"
#include "core/mapping/map_figure.h"
#include "core/mapping/sonar_mapper.h"
#include "core/slam/trajectory_metrics.h"
#include "sim/engine/calibration_run.h"
#include "sim/engine/coverage_run.h"

using namespace sonarfleet;

namespace {

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"loop-closure", "align-to-truth"});
  const auto worlds = Split(flags.String("worlds", "office,classroom"));
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double spacing = flags.Double("spacing", 1.5);
  const int passes = static_cast<int>(flags.Int("passes", 3));  // calibration-rig map's default
  const std::string out_dir = flags.String("out-dir", "sonar-map");
  const std::string model_name = flags.String("model", "reference");
  const std::string poses = flags.String("poses", "chain");
  const rig::SlamReferenceOptions survey_options = rig::SurveySlamReferenceOptions();
  const std::string walls = flags.String("walls", "rigid");  // the survey's; the calibration run's is full
  const bool loop_closure = flags.Bool("loop-closure");  // the rig's default: off (slam_reference.h)
  const double max_sim_s = flags.Double("max-sim-s", sim::CoverageRunOptions().max_sim_time_s);
  const std::string trajectory_out = flags.String("trajectory-out", "");
  // A diagnosis, not the rig: the SLAM trajectory rigidly aligned to the truth before mapping
  // (what the map would score without the SLAM's constant offset from its first scans).
  const bool align_to_truth = flags.Bool("align-to-truth");
  const double slam_prior_weight = flags.Double("slam-prior-weight", survey_options.slam.matcher.prior_translation_weight);
  const double slam_prior_rot = flags.Double("slam-prior-rot", survey_options.slam.matcher.prior_rotation_weight);
  mapping::SonarMapperOptions so;
  so.occupied_log_odds = flags.Double("occupied", so.occupied_log_odds);
  so.free_log_odds = flags.Double("free", so.free_log_odds);
  so.free_range_weight_at_echo = flags.Double("free-at-echo", so.free_range_weight_at_echo);
  so.arc_half_thickness_m = flags.Double("arc-half-thickness", so.arc_half_thickness_m);
  so.arc_weight_on_free = flags.Double("arc-on-free", so.arc_weight_on_free);
  so.max_occupied_range_m = flags.Double("max-occupied-range", so.max_occupied_range_m);
  so.no_echo_clearing_range_m = flags.Double("no-echo-clearing", so.no_echo_clearing_range_m);
  so.arc_support_fraction = flags.Double("arc-support", so.arc_support_fraction);
  so.arc_support_window_cells = static_cast<int>(flags.Int("arc-support-window", so.arc_support_window_cells));
  slam::LoopCloserOptions loop_options = rig::RigLoopCloserOptions();  // the back end's knobs, for experiments
  loop_options.min_score = flags.Double("loop-min-score", loop_options.min_score);
  loop_options.min_overlap = flags.Double("loop-min-overlap", loop_options.min_overlap);
  loop_options.loop_sigma_m = flags.Double("loop-sigma-m", loop_options.loop_sigma_m);
  loop_options.max_search_radius_m = flags.Double("loop-radius-m", loop_options.max_search_radius_m);
  loop_options.max_search_window_m = flags.Double("loop-window-m", loop_options.max_search_window_m);
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "map-eval: %s\n", e.c_str());
    return 2;
  }
  if (walls != "rigid" && walls != "full" && walls != "off") {
    std::fprintf(stderr, "map-eval: --walls must be rigid, full or off, not '%s'\n", walls.c_str());
    return 2;
  }
  if (poses != "chain" && poses != "truth") {
    std::fprintf(stderr, "map-eval: --poses must be chain or truth, not '%s'\n", poses.c_str());
    return 2;
  }
  if (passes < 1 || passes > 3 || !(spacing > 0.5)) {
    std::fprintf(stderr, "map-eval: --passes must be 1, 2 or 3 and --spacing above 0.5 m\n");
    return 2;
  }
  auto model = io::LoadRobotModel(sim::DefaultRobotsDir() + "/" + model_name + ".yaml");
  if (!model) {
    std::fprintf(stderr, "map-eval: %s\n", model.error().c_str());
    return 1;
  }
  if (!model->laser) {
    std::fprintf(stderr, "map-eval: robot model '%s' has no laser; the comparison needs one\n", model_name.c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const bool chain = poses == "chain";
  // The chained pipeline's first stage: calibrate the robot in the calibration room.
  sim::WorldRobot robot;  // the robot that drives the route: nominal + true models
  robot::RobotModel mapping_model = *model;  // what the mapper believes: calibrated in the chain
  std::string calibration_json = "null";
  if (chain) {
    sim::CalibrationSimOptions co;
    co.seed = seed;
    co.reference_noise_m = co.reference_noise_rad = 0.0;
    auto cal_run = sim::RunCalibrationSim(co);
    if (!cal_run) {
      std::fprintf(stderr, "map-eval: %s\n", cal_run.error().c_str());
      return 1;
    }
    rig::SlamReferenceStats rs;
    rig::SlamReferenceOptions cal_options;
    cal_options.loop_closure = loop_closure;
    cal_run->input.reference = rig::SlamReference(cal_run->input.scans, cal_run->odometry, cal_options, &rs);
    const auto result = calibration::CalibrateRobot(cal_run->robot.nominal, {}, cal_run->input, {});
    const auto record = calibration::ToRecord(result, cal_run->robot.id, cal_run->robot.nominal.name,
                                              cal_run->input.reference.back().utime, "map-eval chain");
    auto calibrated = io::ApplyCalibration(cal_run->robot.nominal, record);
    if (!calibrated || !result.kinematics) {
      std::fprintf(stderr, "map-eval: the calibration failed: %s\n",
                   !result.kinematics ? result.kinematics_error.c_str() : calibrated.error().c_str());
      return 1;
    }
    mapping_model = *calibrated;
    robot = cal_run->robot;
    int sonars_calibrated = 0;
    double pos_max = 0.0, ang_max = 0.0;
    for (size_t i = 0; i < result.sonars.size(); ++i) {
      if (!result.sonars[i].calibration) continue;
      ++sonars_calibrated;
      const geometry::Pose2& c = result.sonars[i].calibration->pose;
      const geometry::Pose2& t = robot.truth.sonar.mounts[i].pose;
      pos_max = std::max(pos_max, (c.translation() - t.translation()).norm());
      ang_max = std::max(ang_max, std::abs(geometry::NormalizeAngle(c.theta - t.theta)) * 180.0 / M_PI);
    }
    const auto& k = mapping_model.kinematics;
    const auto& tk = robot.truth.kinematics;
    const double wheel_pct = 100.0 * std::max(std::abs(k.wheel_radius_left_m / tk.wheel_radius_left_m - 1.0),
                                              std::abs(k.wheel_radius_right_m / tk.wheel_radius_right_m - 1.0));
    const double baseline_pct = 100.0 * std::abs(k.baseline_m / tk.baseline_m - 1.0);
    std::fprintf(stderr,
                 "map-eval: calibrated in the calibration room on the SLAM trajectory: wheel radii %.3f %% / baseline "
                 "%.3f %% off the truth, %d/%zu sonars within %.4f m / %.3f deg\n",
                 wheel_pct, baseline_pct, sonars_calibrated, result.sonars.size(), pos_max, ang_max);
    char b[256];
    std::snprintf(b, sizeof(b),
                  "{\"wheel_radius_err_pct_max\": %.4f, \"baseline_err_pct\": %.4f, \"sonars_calibrated\": %d, "
                  "\"sonar_pos_err_m_max\": %.4f, \"sonar_ang_err_deg_max\": %.3f}",
                  wheel_pct, baseline_pct, sonars_calibrated, pos_max, ang_max);
    calibration_json = b;
  } else {
    robot.nominal = robot.truth = *model;
  }
  robot.id = "ref";
  robot.model_name = model_name;
  std::fprintf(stderr, "map-eval: mapping with %s\n",
               chain ? "the laser SLAM trajectory and the calibrated model (SLAM -> calibrate -> map)"
                     : "the simulator's TRUE poses and a perfect robot model");
  std::string json = "{";
  for (const std::string& name : worlds) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(name), {sim::DefaultRobotsDir()});
    if (!world) {
      std::fprintf(stderr, "map-eval: %s\n", world.error().c_str());
      return 1;
    }
    sim::WorldRobot ref = robot;
    ref.start = world->robots.empty() ? geometry::Pose2() : world->robots[0].start;
    sim::CoverageRunOptions co;
    co.seed = seed;
    co.goal_spacing_m = spacing;
    co.max_sim_time_s = max_sim_s;
    const auto t_drive = std::chrono::steady_clock::now();
    const sim::CoverageRunResult run = sim::RunCoverage(*world, ref, co);
    const double drive_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_drive).count();
    std::fprintf(stderr, "%-10s drove %.0f m in %.0f s of sim time (%.1f s CPU): %d/%d goals reached, %d collisions, %zu sonar scans, %zu laser scans\n",
                 name.c_str(), run.distance_m, run.sim_time_s, drive_s, run.goals_reached, run.goals, run.collisions,
                 run.sonar.size(), run.laser.size());
    std::vector<geometry::StampedPose> slam_poses;
    double slam_ate_m = NAN, slam_cpu_s = 0.0;
    int loop_closures = -1;  // -1: not the chain or no --loop-closure
    if (chain) {
      // The calibrated odometry: the encoder ticks dead reckoned with the calibrated kinematics.
      std::vector<calibration::EncoderSample> ticks;
      for (const auto& m : run.odometry) ticks.push_back({m.utime, m.left_ticks, m.right_ticks});
      const auto dead_reckoned = calibration::IntegrateEncoders(ticks, mapping_model.kinematics);
      std::vector<sensors::OdometryMeasurement> odometry = run.odometry;
      for (size_t i = 0; i < odometry.size(); ++i) odometry[i].pose = dead_reckoned[i].pose;
      rig::SlamReferenceOptions ro = survey_options;  // calibrated wheels: as `slam --rig --calibration`
      ro.refine_on_walls = walls != "off";
      ro.walls_rigid_only = walls == "rigid";
      ro.slam.matcher.prior_translation_weight = slam_prior_weight;
      ro.slam.matcher.prior_rotation_weight = slam_prior_rot;
      ro.loop_closure = loop_closure;
      ro.loop = loop_options;
      rig::SlamReferenceStats rs;
      const std::clock_t c0 = std::clock();
      const auto slam = rig::SlamReference(run.laser, odometry, ro, &rs);
      slam_cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
      // The map frame is the building's: the rig starts at a known pose.
      const mapping::Trajectory truth_trajectory(run.truth);
      const auto start = slam.empty() ? std::nullopt : truth_trajectory.At(slam.front().utime);
      if (!start) {
        std::fprintf(stderr, "map-eval: %s: no SLAM trajectory\n", name.c_str());
        return 1;
      }
      const geometry::Pose2 world_from_slam = *start * rs.first_scan_pose.Inverse();
      double se = 0.0;
      int n = 0;
      for (const auto& p : slam) {
        const geometry::Pose2 w = world_from_slam * p.pose;
        if (!slam_poses.empty() && p.utime <= slam_poses.back().utime) continue;
        slam_poses.push_back({p.utime, geometry::Pose2(w.x, w.y, geometry::NormalizeAngle(w.theta))});
        if (const auto t = truth_trajectory.At(p.utime)) {
          se += (t->translation() - w.translation()).squaredNorm();
          ++n;
        }
      }
      slam_ate_m = n > 0 ? std::sqrt(se / n) : NAN;
      if (align_to_truth) {
        std::vector<geometry::Pose2> est, ref;
        for (const auto& p : slam_poses)
          if (const auto t = truth_trajectory.At(p.utime)) est.push_back(p.pose), ref.push_back(*t);
        if (const auto align = slam::AlignPositions(est, ref)) {
          for (auto& p : slam_poses) p.pose = *align * p.pose;
          std::fprintf(stderr, "%-10s DIAGNOSIS: the SLAM trajectory moved by (%.3f m, %.3f m, %.3f deg) onto the truth\n",
                       name.c_str(), align->x, align->y, align->theta * 180.0 / M_PI);
        }
      }
      if (!trajectory_out.empty()) {
        const std::string path = out_dir + "/" + name + "-" + trajectory_out;
        if (FILE* f = std::fopen(path.c_str(), "w")) {
          std::fprintf(f, "# utime slam_x slam_y slam_theta true_x true_y true_theta\n");
          for (const auto& p : slam_poses)
            if (const auto t = truth_trajectory.At(p.utime))
              std::fprintf(f, "%lld %.4f %.4f %.5f %.4f %.4f %.5f\n", static_cast<long long>(p.utime), p.pose.x,
                           p.pose.y, p.pose.theta, t->x, t->y, t->theta);
          std::fclose(f);
          std::printf("wrote: %s\n", path.c_str());
        } else {
          std::fprintf(stderr, "map-eval: cannot write %s\n", path.c_str());
        }
      }
      std::fprintf(stderr, "%-10s laser SLAM: %d scans (%d degenerate, %d poor, %d failed), %d walls, %d loop closures (%d rejected, %d keyframes), %.1f s CPU, position RMSE vs truth %.3f m (from the start pose, no alignment)\n",
                   name.c_str(), rs.scans, rs.degenerate, rs.poor, rs.failed, rs.walls.walls,
                   rs.loop.closures_added - rs.loop.closures_rejected, rs.loop.closures_rejected, rs.loop.keyframes,
                   slam_cpu_s, slam_ate_m);
      loop_closures = rs.loop.closures_added - rs.loop.closures_rejected;
    }
    const mapping::Trajectory trajectory(chain ? slam_poses : run.truth);
    const grid::GridGeometry& geometry = world->map.geometry();

    const auto t_map = std::chrono::steady_clock::now();
    const auto sonar = mapping::BuildSonarMap(geometry, mapping_model, so, run.sonar, trajectory, passes);
    const double map_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_map).count();
    const auto one_pass =
        passes == 1 ? nullptr : mapping::BuildSonarMap(geometry, mapping_model, so, run.sonar, trajectory, 1);
    mapping::LaserMapper laser(geometry, {});
    for (const auto& scan : run.laser) laser.Integrate(scan, trajectory);

    // References: the world as a sonar sees it (walls, glass, table tops) and as the laser
    // sees it (walls only); recall counts what was in line of sight within 4 m.
    const grid::OccupancyGrid sonar_truth = sim::SonarGroundTruthMap(*world);
    const auto positions = mapping::SpacedPositions(run.truth, 0.25);
    // What a sonar could echo from: in line of sight within its range and facing it within
    // its critical angle. The line-of-sight mask alone is reported too.
    const auto sonar_mask = mapping::VisibleMask(sonar_truth, positions, model->sonar.model.max_range_m,
                                                 model->sonar.model.critical_angle_rad);
    const auto sight_mask = mapping::VisibleMask(sonar_truth, positions, model->sonar.model.max_range_m);
    const auto laser_mask = mapping::VisibleMask(world->map, positions, model->laser->model.range_max_m);
    const auto s = mapping::CompareMaps(sonar->map(), sonar_truth, &sonar_mask);
    const auto l = mapping::CompareMaps(laser.map(), sonar_truth, &sonar_mask);
    const auto ll = mapping::CompareMaps(laser.map(), world->map, &laser_mask);
    const auto s1 = one_pass ? mapping::CompareMaps(one_pass->map(), sonar_truth, &sonar_mask) : s;
    const auto ss = mapping::CompareMaps(sonar->map(), sonar_truth, &sight_mask);
    if (!s || !l || !ll || !s1 || !ss) {
      std::fprintf(stderr, "map-eval: %s\n", (!s ? s : !l ? l : !ll ? ll : !s1 ? s1 : ss).error().c_str());
      return 1;
    }
    const auto& st = sonar->stats();
    std::fprintf(stderr,
                 "%-10s sonar map: F1 %.3f (precision %.3f, recall %.3f; one pass %.3f; line-of-sight mask %.3f), free agreement %.3f "
                 "(precision %.3f, recall %.3f); laser map: F1 %.3f against the sonar view, %.3f against the laser "
                 "view; %lld readings (%lld echoes, %lld no echo), %lld free updates withheld from grazing walls, "
                 "%lld cone rays stopped at known walls\n",
                 name.c_str(), s->f1, s->precision, s->recall, s1->f1, ss->f1, s->free_agreement, s->free_precision,
                 s->free_recall, l->f1, ll->f1, static_cast<long long>(st.readings), static_cast<long long>(st.echoes),
                 static_cast<long long>(st.no_echo), static_cast<long long>(st.cells_protected),
                 static_cast<long long>(st.rays_stopped));

    const std::string png = out_dir + "/" + name + "-maps.png";
    mapping::MapFigureOptions fo;
    fo.trajectory = positions;
    const cv::Mat figure = mapping::RenderMapPanels(
        {{&sonar->map(), "sonar, F1 " + Fmt("%.2f", s->f1)}, {&laser.map(), "laser, F1 " + Fmt("%.2f", l->f1)},
         {&sonar_truth, "ground truth (sonar view)"}},
        fo);
    if (cv::imwrite(png, figure))
      std::printf("wrote: %s\n", png.c_str());
    else
      std::fprintf(stderr, "map-eval: cannot write %s\n", png.c_str());
    const std::string errors_png = out_dir + "/" + name + "-sonar-errors.png";
    if (cv::imwrite(errors_png, mapping::RenderOccupiedErrors(sonar->map(), sonar_truth, &sonar_mask)))
      std::printf("wrote: %s\n", errors_png.c_str());
    const std::string yaml = out_dir + "/" + name + "-sonar-map.yaml";
    if (const auto saved = io::SaveRosMap(sonar->map(), yaml); saved)
      std::printf("wrote: %s\n", yaml.c_str());
    else
      std::fprintf(stderr, "map-eval: %s\n", saved.error().c_str());

    char buf[2048];
    std::snprintf(buf, sizeof(buf),
                  "%s\"%s\": {\"sonar_f1\": %.4f, \"laser_f1\": %.4f, \"free_agreement\": %.4f, "
                  "\"sonar_precision\": %.4f, \"sonar_recall\": %.4f, \"sonar_f1_one_pass\": %.4f, \"sonar_f1_line_of_sight\": %.4f, "
                  "\"laser_f1_laser_truth\": %.4f, \"laser_free_agreement\": %.4f, \"poses\": \"%s\", "
                  "\"slam_position_rmse_m\": %s, \"slam_cpu_s\": %.1f, \"loop_closures\": %d, "
                  "\"route_m\": %.1f, \"sim_s\": %.1f, \"goals_reached\": %d, \"goals\": %d, \"sonar_scans\": %zu, "
                  "\"sonar_map_cpu_s\": %.2f, \"passes\": %d, \"calibration\": %s}",
                  json.size() > 1 ? ", " : "", name.c_str(), s->f1, l->f1, s->free_agreement, s->precision, s->recall,
                  s1->f1, ss->f1, ll->f1, l->free_agreement,
                  chain ? "laser SLAM + calibrated model (chain)" : "simulator truth",
                  std::isfinite(slam_ate_m) ? Fmt("%.4f", slam_ate_m).c_str() : "null", slam_cpu_s,
                  chain && loop_closure ? loop_closures : -1, run.distance_m, run.sim_time_s, run.goals_reached, run.goals,
                  run.sonar.size(), map_s, passes, calibration_json.c_str());
    json += buf;
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}
