#pragma once
// `calibration-rig slam`: runs the laser SLAM front end offline over a CARMEN log or an LCM
// log, writes the trajectory and an optional JSON report, and scores it against the
// corrected poses of a CARMEN corrected log. The run and scoring functions are shared with
// slam-eval (scripts/eval slam-real).
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "calibration-rig/node/slam_inputs.h"
#include "core/common/result.h"
#include "core/slam/loop_closer.h"
#include "core/slam/slam_front_end.h"
#include "core/slam/trajectory_metrics.h"

namespace sonarfleet::rig {

struct SlamRun {
  std::vector<double> timestamps_s;
  std::vector<geometry::Pose2> poses;
  std::vector<slam::SlamUpdate> updates;
  std::vector<double> ms_per_scan;  // wall time of each AddScan (match + map update)
  int num_degenerate = 0;
  int num_poor = 0;
  int num_fallback = 0;
  int num_map_updates = 0;
  bool loop_closure = false;
  slam::LoopCloserStats loop;  // when loop_closure
  double loop_ms = 0;          // wall time in the loop closer, all scans
};

// Runs every scan through a SlamFrontEnd; with use_odometry false the odometry is ignored.
// With loop_closure (nullptr: off) the front end's poses go through a slam::LoopCloser and
// the run's poses are the optimised ones. Progress lines go to `progress` (nullptr: none).
// Fails on the front end's first error, naming the scan.
Result<SlamRun> RunSlam(const std::vector<SlamInputScan>& scans, const slam::SlamFrontEndOptions& options,
                        bool use_odometry, std::FILE* progress, const slam::LoopCloserOptions* loop_closure = nullptr);

struct SlamScores {
  slam::RelativePoseError rpe1, rpe5, rpe20;
  slam::AbsoluteTrajectoryError ate;
  double ms_per_scan_median = 0;
};

// Scores a run against the scans' reference poses (paired by index). Fails when a scan has
// no reference or the run is too short for 20-scan pairs.
Result<SlamScores> ScoreSlam(const SlamRun& run, const std::vector<SlamInputScan>& scans);

double Median(std::vector<double> values);

// {"rpe1_trans_m": ..., "rpe1_rot_deg": ..., "rpe5_trans_m": ..., "rpe20_trans_m": ...,
//  "ate_rmse_m": ..., "ms_per_scan_median": ...} plus the run's counts.
std::string SlamScoresJson(const SlamScores& scores, const SlamRun& run);

// "X,Y,THETA_DEG" (the --start flag) -> pose; nullopt when it is not three finite numbers.
std::optional<geometry::Pose2> ParseStart(const std::string& text);

int RunSlamCommand(int argc, char** argv);

}  // namespace sonarfleet::rig
