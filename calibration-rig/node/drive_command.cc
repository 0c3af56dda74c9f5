#include "calibration-rig/node/drive_command.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "calibration-rig/node/calibrate_command.h"
#include "calibration-rig/node/map_command.h"
#include "calibration-rig/node/online_rig_node.h"
#include "calibration-rig/node/rig_model.h"
#include "calibration-rig/node/slam_command.h"
#include "calibration-rig/node/slam_reference.h"
#include "core/bridge/process_support.h"
#include "core/calibration/encoder_track.h"
#include "core/common/flags.h"
#include "core/common/robot_id.h"
#include "core/io/calibration_io.h"
#include "core/io/map_io.h"
#include "core/io/trajectory_io.h"
#include "sim/engine/world.h"

namespace sonarfleet::rig {

namespace {

constexpr double kDeg = M_PI / 180.0;
using Clock = std::chrono::steady_clock;

void Usage(std::FILE* out) {
  std::fprintf(out,
               "usage: calibration-rig drive --mode calibrate|survey --out DIR [--robot ID] [--model NAME|PATH]\n"
               "         [--start X,Y,THETA_DEG] [--url URL] [--world NAME|PATH] [--report FILE.json]\n"
               "         [--margin-m M] [--max-sim-s S] [--wait-s S] [--wall-clock] [--no-progress]\n"
               "         survey: --map FLOOR_PLAN.yaml [--calibration CAL.yaml] [--spacing M]\n"
               "  The rig's online mode: drives the reference robot through its calibration on its own laser SLAM\n"
               "  pose (looks around, finds the room's walls, plans the manoeuvre, drives it; a progress bar on\n"
               "  stderr), recording LASER_, ODOM_, SONAR_ (and GROUND_TRUTH_, for scoring only) of --robot to\n"
               "  DIR/calibration.lcmlog; then the offline chain on the recording: DIR/calibration-trajectory.txt\n"
               "  (SLAM refined on the walls), DIR/<id>.calibration.yaml, the --report of `calibrate`.\n"
               "  --start: where the rig was put down (the map frame). --world: the simulated world, for the truth.\n"
               "  Ticks on SIM_CLOCK (fleet-sim, lockstep or real time); --wall-clock ticks at 20 Hz on a real robot.\n"
               "  The last stdout line is one JSON object (the errors against the truth with --world).\n"
               "  --mode survey: a covering route over the floor plan (lattice goals, the navigator on the SLAM\n"
               "  pose), recorded to DIR/survey.lcmlog; then DIR/survey-trajectory.txt and `calibration-rig map`\n"
               "  (DIR/sonar-map.yaml, raw-sonar-map.yaml, laser-map.yaml, map.json) with --calibration.\n");
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

// RMS position distance of `trajectory` to the ground truth (NaN without overlap).
double RmsToTruth(const std::vector<geometry::StampedPose>& trajectory, const std::vector<sensors::GroundTruth>& truth) {
  std::vector<geometry::StampedPose> gt;
  for (const auto& g : truth) gt.push_back({g.utime, g.pose});
  double ss = 0.0;
  int n = 0;
  for (const auto& p : trajectory) {
    const auto g = calibration::InterpolatePose(gt, p.utime, 100000);
    if (!g) continue;
    ss += (g->translation() - p.pose.translation()).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(ss / n) : NAN;
}

// Path length of `trajectory` over windows of 100 poses (10 s of scans) against the truth's at
// the same stamps, in percent (calib-eval's reference_scale_err_pct): a uniform scale error of
// the reference is a uniform error of both wheel radii and the baseline. NaN without truth.
double ScaleErrorPct(const std::vector<geometry::StampedPose>& trajectory, const std::vector<sensors::GroundTruth>& truth) {
  std::vector<geometry::StampedPose> gt;
  for (const auto& g : truth) gt.push_back({g.utime, g.pose});
  double ds = 0.0, dt = 0.0;
  for (size_t i = 0; i + 100 < trajectory.size(); ++i) {
    const auto a = calibration::InterpolatePose(gt, trajectory[i].utime, 100000);
    const auto b = calibration::InterpolatePose(gt, trajectory[i + 100].utime, 100000);
    if (!a || !b) continue;
    ds += geometry::Between(trajectory[i].pose, trajectory[i + 100].pose).translation().norm();
    dt += geometry::Between(*a, *b).translation().norm();
  }
  return dt > 0 ? 100.0 * (ds / dt - 1.0) : NAN;
}

// Runs a subcommand's Run function on these arguments (argv[0] = its name).
int RunWith(int (*run)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return run(static_cast<int>(argv.size()), argv.data());
}

// The survey's offline chain after the drive: the trajectory, `calibration-rig map`, the summary line.
int FinishSurvey(const OnlineRigNode& node, const std::string& log_path, const std::string& out_dir,
                 const std::string& robot_id, const std::string& model_name, const std::string& calibration_path,
                 const std::vector<geometry::StampedPose>& trajectory, double drive_wall_s, Clock::time_point chain_start) {
  const std::string trajectory_path = out_dir + "/survey-trajectory.txt";
  if (auto s = io::SaveTrajectory(trajectory_path, trajectory, "calibration-rig drive --mode survey: laser SLAM of the recording");
      !s.ok()) {
    std::fprintf(stderr, "calibration-rig drive: %s\n", s.error().c_str());
    return 1;
  }
  std::vector<std::string> args = {"map", "--log", log_path, "--trajectory", trajectory_path, "--robot", robot_id,
                                   "--model", model_name, "--out", out_dir + "/sonar-map.yaml", "--sonar-out",
                                   out_dir + "/raw-sonar-map.yaml", "--laser-out", out_dir + "/laser-map.yaml",
                                   "--report", out_dir + "/map.json"};
  if (!calibration_path.empty()) args.insert(args.end(), {"--calibration", calibration_path});
  const int rc = RunWith(RunMap, args);
  const double chain_wall_s = std::chrono::duration<double>(Clock::now() - chain_start).count();
  double online_rms = NAN, reference_rms = NAN;
  if (auto recorded = ReadCalibrationLog(log_path, robot_id); recorded && !recorded->ground_truth.empty()) {
    online_rms = RmsToTruth(node.online_trajectory(), recorded->ground_truth);
    reference_rms = RmsToTruth(trajectory, recorded->ground_truth);
  }
  std::fprintf(stderr, "calibration-rig drive: survey %d/%d goals reached; online SLAM pose vs truth %.4f m RMS, offline reference %.4f m; chain %.1f s wall\n",
               node.goals_reached(), node.goals(), online_rms, reference_rms, chain_wall_s);
  std::printf("{\"mode\": \"survey\", \"ok\": %s, \"goals\": %d, \"goals_reached\": %d, \"goals_failed\": %d, "
              "\"sim_s\": %s, \"drive_wall_s\": %s, \"chain_wall_s\": %s, \"scans\": %d, \"degenerate\": %d, \"poor\": %d, "
              "\"online_pose_rms_m\": %s, \"reference_rms_m\": %s}\n",
              rc == 0 ? "true" : "false", node.goals(), node.goals_reached(), node.goals_failed(), Num(node.sim_s()).c_str(),
              Num(drive_wall_s).c_str(), Num(chain_wall_s).c_str(), node.num_scans(), node.num_degenerate(),
              node.num_poor(), Num(online_rms).c_str(), Num(reference_rms).c_str());
  return rc;
}

}  // namespace

int RunDrive(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "wall-clock", "no-progress"});
  if (flags.Bool("help")) {
    Usage(stdout);
    return 0;
  }
  const std::string mode = flags.String("mode", "");
  const std::string out_dir = flags.String("out", "");
  const std::string robot_id = flags.String("robot", "ref");
  const std::string model_name = flags.String("model", "reference");
  const std::string start_text = flags.String("start", "0,0,0");
  const std::string url = flags.String("url", "");
  const std::string world_name = flags.String("world", "");
  const std::string report_path = flags.String("report", "");
  const std::string floor_plan_path = flags.String("map", "");
  const std::string calibration_path = flags.String("calibration", "");
  OnlineRigOptions options;
  options.route.goal_spacing_m = flags.Double("spacing", options.route.goal_spacing_m);
  options.robot_id = robot_id;
  // On calibrated wheels (a survey with --calibration) the odometry prior is firmer (slam_reference.h).
  const bool calibrated = !calibration_path.empty();
  options.slam = calibrated ? SurveySlamOptions() : CalibrationSlamOptions();
  options.wall_margin_m = flags.Double("margin-m", options.wall_margin_m);
  options.max_sim_s = flags.Double("max-sim-s", options.max_sim_s);
  const double wait_s = flags.Double("wait-s", 30.0);
  const bool wall_clock = flags.Bool("wall-clock");
  const bool progress = !flags.Bool("no-progress");
  std::string errors = flags.Errors();
  const auto start = ParseStart(start_text);
  if (errors.empty() && mode.empty()) errors = "--mode calibrate|survey is required";
  if (errors.empty() && mode != "calibrate" && mode != "survey")
    errors = "--mode must be calibrate or survey, not '" + mode + "'";
  const bool survey = mode == "survey";
  if (errors.empty() && survey && floor_plan_path.empty()) errors = "--mode survey needs --map FLOOR_PLAN.yaml";
  if (errors.empty() && !survey && (!floor_plan_path.empty() || !calibration_path.empty()))
    errors = "--map and --calibration are for --mode survey";
  if (errors.empty() && !(options.route.goal_spacing_m >= 0.5 && options.route.goal_spacing_m <= 10.0))
    errors = "--spacing must be 0.5..10 m";
  if (errors.empty() && out_dir.empty()) errors = "--out DIR is required";
  if (errors.empty() && !IsValidRobotId(robot_id)) errors = "--robot '" + robot_id + "' is not a valid robot id";
  if (errors.empty() && !start) errors = "--start '" + start_text + "' is not X,Y,THETA_DEG";
  if (errors.empty() && !(options.wall_margin_m >= 0.3 && options.wall_margin_m <= 3.0))
    errors = "--margin-m must be 0.3..3 m";
  if (errors.empty() && !(options.max_sim_s > 0)) errors = "--max-sim-s must be positive";
  if (errors.empty() && !(wait_s > 0)) errors = "--wait-s must be positive";
  if (!errors.empty()) {
    std::fprintf(stderr, "calibration-rig drive: %s\n", errors.c_str());
    Usage(stderr);
    return 2;
  }
  options.start = *start;
  options.mode = survey ? OnlineRigOptions::Mode::kSurvey : OnlineRigOptions::Mode::kCalibrate;
  auto fail = [](const std::string& e) {
    std::fprintf(stderr, "calibration-rig drive: %s\n", e.c_str());
    return 1;
  };
  auto model = LoadRigModel(model_name, calibration_path);
  if (!model) return fail(model.error());
  std::optional<grid::OccupancyGrid> floor_plan;
  if (survey) {
    auto plan = io::LoadRosMap(floor_plan_path);
    if (!plan) return fail(plan.error());
    floor_plan = std::move(plan->grid);
  }
  std::optional<robot::RobotModel> truth;
  if (!world_name.empty()) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(world_name), {sim::DefaultRobotsDir()});
    if (!world) return fail(world.error());
    for (const auto& r : world->robots)
      if (r.id == robot_id) truth = r.truth;
    if (!truth) return fail("world '" + world_name + "' has no robot '" + robot_id + "'");
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail("cannot create " + out_dir + ": " + ec.message());
  const std::string log_path = out_dir + (survey ? "/survey.lcmlog" : "/calibration.lcmlog");
  auto log = std::make_unique<lcm::LogFile>(log_path, "w");
  if (!log->good()) return fail(log_path + ": cannot write LCM log");

  lcm::LCM lcm(url);
  if (!lcm.good()) return fail("cannot open LCM (url '" + url + "')");
  auto& stop = bridge::InstallStopSignalHandlers();
  OnlineRigNode node(lcm, *model, options, log.get(), floor_plan ? &*floor_plan : nullptr);
  std::fprintf(stderr, "calibration-rig drive: %s %s (model %s) from (%.2f, %.2f, %.1f deg), recording %s\n",
               survey ? "surveying with" : "calibrating", robot_id.c_str(), model->name.c_str(), start->x, start->y, start->theta / kDeg, log_path.c_str());
  const auto wall_start = Clock::now();
  auto last_print = wall_start, last_tick = wall_start;
  std::string last_line;
  while (!stop.load() && !node.finished()) {
    lcm.handleTimeout(wall_clock ? 10 : 50);
    const auto now = Clock::now();
    if (wall_clock && std::chrono::duration<double>(now - last_tick).count() >= 0.05) {
      node.Tick(bridge::WallUtime());
      last_tick = now;
    }
    if (node.phase() == OnlineRigNode::Phase::kWaiting &&
        std::chrono::duration<double>(now - wall_start).count() > wait_s) {
      return fail("nothing from robot '" + robot_id + "' (ODOM_, LASER_" + (wall_clock ? "" : ", SIM_CLOCK") +
                  ") after " + Num(wait_s) + " s: is the robot (fleet-sim) running?");
    }
    if (progress && std::chrono::duration<double>(now - last_print).count() > 0.5) {
      const std::string line = node.ProgressLine();
      if (line != last_line) std::fprintf(stderr, "\r%s   ", line.c_str());
      last_line = line;
      last_print = now;
    }
  }
  const double drive_wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (progress) std::fprintf(stderr, "\r%s   \n", node.ProgressLine().c_str());
  log.reset();  // flush and close the recording
  if (!node.finished()) return fail("stopped during the drive (" + std::string(PhaseName(node.phase())) + ")");
  std::fprintf(stderr, "calibration-rig drive: drive %s after %.0f s of robot time (%.0f s wall), %d scans, %d degenerate, %d poor%s%s\n",
               node.phase() == OnlineRigNode::Phase::kDone ? "finished" : "FAILED", node.sim_s(), drive_wall_s,
               node.num_scans(), node.num_degenerate(), node.num_poor(),
               node.rejected().Total() > 0 ? ", rejected: " : "",
               node.rejected().Total() > 0 ? node.rejected().ToString().c_str() : "");
  if (node.phase() == OnlineRigNode::Phase::kFailed) {
    std::fprintf(stderr, "calibration-rig drive: REFUSED: %s\n", node.error().c_str());
    std::printf("{\"mode\": \"%s\", \"ok\": false, \"error\": \"%s\", \"sim_s\": %s}\n", mode.c_str(),
                node.error().c_str(), Num(node.sim_s()).c_str());
    return 1;
  }
  const std::string online_path = out_dir + "/online-trajectory.txt";
  if (auto s = io::SaveTrajectory(online_path, node.online_trajectory(), "calibration-rig drive: the SLAM pose it steered on");
      !s.ok())
    return fail(s.error());

  // The offline chain on the recording, as scripts/lib/rig_pipeline.sh runs it.
  const auto chain_start = Clock::now();
  const SlamReferenceOptions reference_options = calibrated ? SurveySlamReferenceOptions() : SlamReferenceOptions();
  std::fprintf(stderr, "calibration-rig drive: laser SLAM over the recording%s\n",
               reference_options.walls_rigid_only ? " on the calibrated wheels, placed on the walls" : ", refined on the walls");
  auto reference = SlamReferenceFromLog(log_path, robot_id, model->kinematics, reference_options, *start);
  if (!reference) return fail(reference.error());
  if (survey) {
    return FinishSurvey(node, log_path, out_dir, robot_id, model_name, calibration_path, reference->trajectory,
                        drive_wall_s, chain_start);
  }
  const std::string trajectory_path = out_dir + "/calibration-trajectory.txt";
  if (auto s = io::SaveTrajectory(trajectory_path, reference->trajectory, "calibration-rig drive: SLAM refined on the walls");
      !s.ok())
    return fail(s.error());
  const std::string cal_path = out_dir + "/" + robot_id + ".calibration.yaml";
  std::vector<std::string> args = {"calibrate",    "--log",   log_path, "--trajectory", trajectory_path,
                                   "--robot",      robot_id,  "--model", model_name,    "--out",
                                   cal_path};
  if (!report_path.empty()) args.insert(args.end(), {"--report", report_path});
  if (!world_name.empty()) args.insert(args.end(), {"--world", world_name});
  const int rc = RunWith(RunCalibrate, args);
  const double chain_wall_s = std::chrono::duration<double>(Clock::now() - chain_start).count();

  // The summary line: with the truth, the errors as `scripts/eval calib-sim` reports them.
  double online_rms = NAN, reference_rms = NAN, online_scale = NAN, reference_scale = NAN;
  double wheel_err = NAN, baseline_err = NAN, pos_err = NAN, ang_err = NAN;
  int sonars_calibrated = 0;
  if (auto recorded = ReadCalibrationLog(log_path, robot_id); recorded && !recorded->ground_truth.empty()) {
    online_rms = RmsToTruth(node.online_trajectory(), recorded->ground_truth);
    reference_rms = RmsToTruth(reference->trajectory, recorded->ground_truth);
    online_scale = ScaleErrorPct(node.online_trajectory(), recorded->ground_truth);
    reference_scale = ScaleErrorPct(reference->trajectory, recorded->ground_truth);
  }
  auto cal = io::LoadCalibration(cal_path);
  if (cal) {
    sonars_calibrated = static_cast<int>(cal->sonars.size());
    if (truth && cal->kinematics) {
      const auto& k = *cal->kinematics;
      const auto& t = truth->kinematics;
      wheel_err = 100.0 * std::max(std::abs(k.wheel_radius_left_m / t.wheel_radius_left_m - 1.0),
                                   std::abs(k.wheel_radius_right_m / t.wheel_radius_right_m - 1.0));
      baseline_err = 100.0 * std::abs(k.baseline_m / t.baseline_m - 1.0);
    }
    if (truth && !cal->sonars.empty()) {
      pos_err = ang_err = 0.0;
      for (const auto& s : cal->sonars) {
        for (const auto& m : truth->sonar.mounts) {
          if (m.index != s.index) continue;
          pos_err = std::max(pos_err, (s.pose.translation() - m.pose.translation()).norm());
          ang_err = std::max(ang_err, std::abs(geometry::NormalizeAngle(s.pose.theta - m.pose.theta)) / kDeg);
        }
      }
    }
  }
  const Eigen::Vector2d room = node.room().max - node.room().min;
  std::fprintf(stderr, "calibration-rig drive: online SLAM pose vs truth %.4f m RMS (scale %+.3f %%), offline reference %.4f m "
               "(scale %+.3f %%); chain %.1f s wall\n", online_rms, online_scale, reference_rms, reference_scale, chain_wall_s);
  std::printf("{\"mode\": \"calibrate\", \"ok\": %s, \"wheel_radius_err_pct_max\": %s, \"baseline_err_pct\": %s, "
              "\"sonar_pos_err_m_max\": %s, \"sonar_ang_err_deg_max\": %s, \"sonars_calibrated\": %d, "
              "\"sim_s\": %s, \"drive_wall_s\": %s, \"chain_wall_s\": %s, \"scans\": %d, \"degenerate\": %d, \"poor\": %d, "
              "\"room_m\": [%s, %s], \"online_pose_rms_m\": %s, \"reference_rms_m\": %s, \"online_scale_err_pct\": %s, "
              "\"reference_scale_err_pct\": %s}\n",
              rc == 0 ? "true" : "false", Num(wheel_err).c_str(), Num(baseline_err).c_str(), Num(pos_err).c_str(),
              Num(ang_err).c_str(), sonars_calibrated, Num(node.sim_s()).c_str(), Num(drive_wall_s).c_str(),
              Num(chain_wall_s).c_str(), node.num_scans(), node.num_degenerate(), node.num_poor(), Num(room.x()).c_str(),
              Num(room.y()).c_str(), Num(online_rms).c_str(), Num(reference_rms).c_str(), Num(online_scale).c_str(),
              Num(reference_scale).c_str());
  return rc;
}

}  // namespace sonarfleet::rig
