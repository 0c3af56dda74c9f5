#include "calibration-rig/node/slam_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "calibration-rig/node/rig_model.h"
#include "calibration-rig/node/slam_reference.h"
#include "core/common/flags.h"
#include "core/io/trajectory_io.h"

namespace sonarfleet::rig {

Result<SlamRun> RunSlam(const std::vector<SlamInputScan>& scans, const slam::SlamFrontEndOptions& options,
                        bool use_odometry, std::FILE* progress, const slam::LoopCloserOptions* loop_closure) {
  slam::SlamFrontEnd front_end(options);
  std::optional<slam::LoopCloser> closer;
  if (loop_closure != nullptr) closer.emplace(*loop_closure);
  SlamRun run;
  const size_t n = scans.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& in = scans[i];
    const auto t0 = std::chrono::steady_clock::now();
    auto up = front_end.AddScan(in.scan, use_odometry ? in.odometry : std::nullopt);
    const auto t1 = std::chrono::steady_clock::now();
    if (!up) return Result<SlamRun>::Failure("scan " + std::to_string(i) + ": " + up.error());
    if (closer)
      closer->AddScan(up->pose, up->covariance, front_end.ScanPoints(in.scan, nullptr), in.scan.mount.translation(),
                      up->degenerate);
    const auto t2 = std::chrono::steady_clock::now();
    run.ms_per_scan.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    run.loop_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    run.timestamps_s.push_back(in.timestamp_s);
    run.poses.push_back(up->pose);
    run.num_fallback += up->used_fallback ? 1 : 0;
    run.updates.push_back(*up);
    if (progress != nullptr && (i + 1 == n || (i + 1) % std::max<size_t>(1, n / 10) == 0))
      std::fprintf(progress, "slam: %zu/%zu scans (%.0f%%)\n", i + 1, n, 100.0 * (i + 1) / n);
  }
  run.num_degenerate = front_end.num_degenerate();
  run.num_poor = front_end.num_poor();
  run.num_map_updates = front_end.num_map_updates();
  if (closer) {
    closer->Finish();
    run.poses = closer->CorrectedPoses();
    run.loop_closure = true;
    run.loop = closer->stats();
  }
  return run;
}

double Median(std::vector<double> values) {
  if (values.empty()) return NAN;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

Result<SlamScores> ScoreSlam(const SlamRun& run, const std::vector<SlamInputScan>& scans) {
  std::vector<geometry::Pose2> reference;
  for (size_t i = 0; i < scans.size(); ++i) {
    if (!scans[i].reference) return Result<SlamScores>::Failure("scan " + std::to_string(i) + " has no reference pose");
    reference.push_back(*scans[i].reference);
  }
  SlamScores s;
  for (auto [delta, out] : {std::pair{1, &s.rpe1}, std::pair{5, &s.rpe5}, std::pair{20, &s.rpe20}}) {
    auto r = slam::ComputeRelativePoseError(run.poses, reference, delta);
    if (!r) return Result<SlamScores>::Failure(r.error());
    *out = *r;
  }
  auto ate = slam::ComputeAbsoluteTrajectoryError(run.poses, reference);
  if (!ate) return Result<SlamScores>::Failure(ate.error());
  s.ate = *ate;
  s.ms_per_scan_median = Median(run.ms_per_scan);
  return s;
}

namespace {

std::string Num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string RunJson(const SlamRun& run) {
  return "\"scans\": " + std::to_string(run.poses.size()) + ", \"degenerate\": " + std::to_string(run.num_degenerate) +
         ", \"poor\": " + std::to_string(run.num_poor) + ", \"fallback\": " + std::to_string(run.num_fallback) +
         ", \"map_updates\": " + std::to_string(run.num_map_updates) +
         (run.loop_closure ? ", \"loop_closures\": " + std::to_string(run.loop.closures_added - run.loop.closures_rejected) +
                                 ", \"loop_rejected\": " + std::to_string(run.loop.closures_rejected) +
                                 ", \"loop_candidates\": " + std::to_string(run.loop.candidates_tested) +
                                 ", \"loop_verified\": " + std::to_string(run.loop.matches_verified) +
                                 ", \"keyframes\": " + std::to_string(run.loop.keyframes) +
                                 ", \"loop_s\": " + Num(run.loop_ms / 1000, 2)
                           : std::string(", \"loop_closures\": null"));
}

}  // namespace

std::string SlamScoresJson(const SlamScores& s, const SlamRun& run) {
  return "{\"rpe1_trans_m\": " + Num(s.rpe1.mean_translation_m) + ", \"rpe1_rot_deg\": " +
         Num(s.rpe1.mean_rotation_deg, 3) + ", \"rpe5_trans_m\": " + Num(s.rpe5.mean_translation_m) +
         ", \"rpe20_trans_m\": " + Num(s.rpe20.mean_translation_m) + ", \"ate_rmse_m\": " + Num(s.ate.rmse_m) +
         ", \"ms_per_scan_median\": " + Num(s.ms_per_scan_median, 3) + ", " + RunJson(run) + "}";
}

std::optional<geometry::Pose2> ParseStart(const std::string& text) {
  double x, y, deg;
  char tail;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &deg, &tail) != 3) return std::nullopt;
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(deg)) return std::nullopt;
  return geometry::Pose2(x, y, geometry::NormalizeAngle(deg * M_PI / 180.0));
}

namespace {

// The JSON report, if one was asked for; false (said on stderr) when it cannot be written.
bool WriteReport(const std::string& path, const std::string& json) {
  if (path.empty()) return true;
  std::ofstream r(path);
  r << json << "\n";
  if (!r) std::fprintf(stderr, "calibration-rig slam: cannot write %s\n", path.c_str());
  return static_cast<bool>(r);
}

int RunRigSlam(Flags& flags, const std::string& log, const std::string& carmen, const std::string& robot,
               const std::string& trajectory, const std::string& report) {
  const std::string model_arg = flags.String("model", "reference");
  const std::string calibration = flags.String("calibration", "");
  const std::string start_text = flags.String("start", "0,0,0");
  // Calibrated wheels: the survey's firmer odometry prior, placed (not bent) by the wall refinement (slam_reference.h).
  SlamReferenceOptions options = calibration.empty() ? SlamReferenceOptions() : SurveySlamReferenceOptions();
  const bool no_walls = flags.Bool("no-wall-refinement"), full_walls = flags.Bool("full-wall-refinement");
  if (no_walls) options.refine_on_walls = false;
  if (full_walls) options.walls_rigid_only = false;
  options.loop_closure = flags.Bool("loop-closure");
  std::string errors = flags.Errors();
  if (errors.empty() && full_walls && no_walls)
    errors = "--full-wall-refinement and --no-wall-refinement contradict each other";
  const auto start = ParseStart(start_text);
  if (errors.empty() && (log.empty() || !carmen.empty())) errors = "--rig needs --log IN.lcmlog (and no --carmen)";
  if (errors.empty() && trajectory.empty()) errors = "--trajectory OUT is required";
  if (errors.empty() && !start) errors = "--start '" + start_text + "' is not X,Y,THETA_DEG";
  if (!errors.empty()) {
    std::fprintf(stderr, "calibration-rig slam: %s (--help for usage)\n", errors.c_str());
    return 2;
  }
  auto model = LoadRigModel(model_arg, calibration);
  if (!model) {
    std::fprintf(stderr, "calibration-rig slam: %s\n", model.error().c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto run = SlamReferenceFromLog(log, robot, model->kinematics, options, *start);
  const double cpu_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!run) {
    std::fprintf(stderr, "calibration-rig slam: %s\n", run.error().c_str());
    return 1;
  }
  if (auto saved = io::SaveTrajectory(trajectory, run->trajectory, "calibration-rig slam --rig " + log); !saved) {
    std::fprintf(stderr, "calibration-rig slam: %s\n", saved.error().c_str());
    return 1;
  }
  const auto& st = run->stats;
  char json[512];
  std::snprintf(json, sizeof json,
                "{\"scans\": %d, \"poses\": %zu, \"degenerate\": %d, \"poor\": %d, \"failed\": %d, \"walls\": %d, "
                "\"wall_refinement\": \"%s\", \"loop_closure\": %s, \"loop_closures\": %d, \"loop_rejected\": %d, "
                "\"keyframes\": %d, \"rejected_messages\": %lld, \"wall_s\": %.2f}",
                st.scans, run->trajectory.size(), st.degenerate, st.poor, st.failed, st.walls.walls,
                !options.refine_on_walls ? "off" : options.walls_rigid_only ? "rigid" : "full",
                options.loop_closure ? "true" : "false",
                st.loop.closures_added - st.loop.closures_rejected, st.loop.closures_rejected, st.loop.keyframes, static_cast<long long>(run->rejected_messages), cpu_s);
  if (!WriteReport(report, json)) return 1;
  std::fprintf(stderr,
               "slam: %zu poses from %d scans (%d degenerate, %d poor, %d failed), %d walls, %d loop closures, %.1f s -> %s\n",
               run->trajectory.size(), st.scans, st.degenerate, st.poor, st.failed, st.walls.walls,
               st.loop.closures_added - st.loop.closures_rejected, cpu_s,
               trajectory.c_str());
  std::printf("%s\n", json);
  return 0;
}

}  // namespace

int RunSlamCommand(int argc, char** argv) {
  Flags flags(argc, argv, {"no-odometry", "rig", "no-wall-refinement", "full-wall-refinement", "no-loop-closure", "loop-closure", "help"});
  if (flags.Bool("help")) {
    std::printf(
        "usage: calibration-rig slam --carmen IN | --log IN.lcmlog [--robot ID] --trajectory OUT\n"
        "                            [--report FILE.json] [--no-odometry] [--no-loop-closure]\n"
        "       calibration-rig slam --rig --log IN.lcmlog [--robot ID] --trajectory OUT [--model NAME|PATH]\n"
        "                            [--calibration CAL.yaml] [--start X,Y,THETA_DEG]\n"
        "                            [--no-wall-refinement | --full-wall-refinement]\n"
        "                            [--loop-closure] [--report FILE.json]\n"
        "Laser SLAM over a recorded log: the front end, then the pose graph back end with loop\n"
        "closures (off with --no-loop-closure; docs/loop-closure.md; with --rig it is off unless\n"
        "--loop-closure: it made the office survey's map worse). OUT: one line per scan,\n"
        "`timestamp x y theta`, the optimised poses.\n"
        "With --carmen the report scores the run against the log's corrected poses.\n"
        "--rig: the reference robot's own log (10 Hz scans, encoder ticks): the ticks dead reckoned\n"
        "with the model's wheels are the prior, and --start (default 0,0,0) is the rig's pose at its\n"
        "first scan in the map frame. Without --calibration (the calibration drive, nominal wheels)\n"
        "the trajectory is refined on the room's walls; with it (the survey) the calibrated\n"
        "odometry is trusted far more and the refinement only places the trajectory as a whole\n"
        "(--full-wall-refinement: bends it too; docs/slam.md). This is the trajectory `calibrate`\n"
        "and `map` take.\n");
    return 0;
  }
  const std::string carmen = flags.String("carmen", ""), lcm_log = flags.String("log", "");
  const std::string robot = flags.String("robot", "r0");
  const std::string trajectory = flags.String("trajectory", ""), report = flags.String("report", "");
  const bool no_odometry = flags.Bool("no-odometry");
  const bool rig = flags.Bool("rig");
  const bool loop_closure = !flags.Bool("no-loop-closure");
  if (rig) return RunRigSlam(flags, lcm_log, carmen, robot, trajectory, report);
  std::string errors = flags.Errors();
  if (errors.empty() && carmen.empty() == lcm_log.empty()) errors = "give exactly one of --carmen IN or --log IN";
  if (errors.empty() && trajectory.empty()) errors = "--trajectory OUT is required";
  if (!errors.empty()) {
    std::fprintf(stderr, "calibration-rig slam: %s (--help for usage)\n", errors.c_str());
    return 2;
  }
  int rejected = 0;
  auto scans = carmen.empty() ? LoadLcmScans(lcm_log, robot, &rejected) : LoadCarmenScans(carmen);
  if (!scans) {
    std::fprintf(stderr, "calibration-rig slam: %s\n", scans.error().c_str());
    return 1;
  }
  if (rejected > 0) std::fprintf(stderr, "slam: %d undecodable or malformed messages skipped\n", rejected);
  const slam::LoopCloserOptions loop;
  auto run = RunSlam(*scans, slam::SlamFrontEndOptions(), !no_odometry, stderr, loop_closure ? &loop : nullptr);
  if (!run) {
    std::fprintf(stderr, "calibration-rig slam: %s\n", run.error().c_str());
    return 1;
  }
  std::ofstream out(trajectory);
  for (size_t i = 0; i < run->poses.size(); ++i) {
    const auto& p = run->poses[i];
    char line[160];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f\n", run->timestamps_s[i], p.x, p.y, p.theta);
    out << line;
  }
  out.close();
  if (!out) {
    std::fprintf(stderr, "calibration-rig slam: cannot write %s\n", trajectory.c_str());
    return 1;
  }
  std::string json;
  if (!carmen.empty()) {
    auto scores = ScoreSlam(*run, *scans);
    if (scores) json = SlamScoresJson(*scores, *run);
    else std::fprintf(stderr, "slam: not scored: %s\n", scores.error().c_str());
  }
  if (json.empty())
    json = "{\"ms_per_scan_median\": " + Num(Median(run->ms_per_scan), 3) + ", " + RunJson(*run) + "}";
  if (!WriteReport(report, json)) return 1;
  std::fprintf(stderr, "slam: %zu scans, %d degenerate, %d poor, %d map updates -> %s\n", run->poses.size(),
               run->num_degenerate, run->num_poor, run->num_map_updates, trajectory.c_str());
  std::printf("%s\n", json.c_str());
  return 0;
}

}  // namespace sonarfleet::rig
