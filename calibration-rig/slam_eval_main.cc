// slam-eval [--data DIR] [--logs a,b,...] [--no-odometry] [--no-loop-closure]
// Runs the laser SLAM front end on the real corrected CARMEN logs (DIR/<name>-corrected.log.gz)
// and prints ONE JSON object keyed by log name (scripts/eval slam-real).
#include <cmath>
#include <cstdio>
#include <string>

#include "calibration-rig/node/slam_command.h"
#include "core/common/flags.h"
#include "core/common/split.h"

int main(int argc, char** argv) {
  using namespace sonarfleet;
  Flags flags(argc, argv, {"no-odometry", "no-search", "no-loop-closure"});
  const std::string dir = flags.String("data", "../shared/data/carmen-corrected");
  const std::string logs = flags.String("logs", "intel,aces,freiburg-079,csail,freiburg-101");
  const bool no_odometry = flags.Bool("no-odometry");
  const std::string per_scan = flags.String("per-scan", "");  // prefix: writes <prefix><name>.txt
  // Tuning knobs (defaults: SlamFrontEndOptions).
  slam::SlamFrontEndOptions options;
  options.map_update_distance_m = flags.Double("map-update-m", options.map_update_distance_m);
  options.map_update_angle_rad = flags.Double("map-update-deg", options.map_update_angle_rad * 180 / M_PI) * M_PI / 180;
  options.matcher.prior_score_weight = flags.Double("prior-score-weight", options.matcher.prior_score_weight);
  options.matcher.prior_sigma_m = flags.Double("prior-sigma-m", options.matcher.prior_sigma_m);
  options.matcher.prior_sigma_rad = flags.Double("prior-sigma-deg", options.matcher.prior_sigma_rad * 180 / M_PI) * M_PI / 180;
  options.matcher.prior_translation_weight = flags.Double("prior-weight", options.matcher.prior_translation_weight);
  options.matcher.prior_rotation_weight = options.matcher.prior_translation_weight;
  options.matcher.num_candidates = static_cast<int>(flags.Int("candidates", options.matcher.num_candidates));
  options.matcher.search_level = static_cast<int>(flags.Int("search-level", options.matcher.search_level));
  options.matcher.search_angular_step_rad =
      flags.Double("search-step-deg", options.matcher.search_angular_step_rad * 180 / M_PI) * M_PI / 180;
  options.matcher.max_search_points = static_cast<int>(flags.Int("search-points", options.matcher.max_search_points));
  options.no_odometry_linear_window_m = flags.Double("no-odometry-window-m", options.no_odometry_linear_window_m);
  options.no_odometry_angular_window_rad =
      flags.Double("no-odometry-window-deg", options.no_odometry_angular_window_rad * 180 / M_PI) * M_PI / 180;
  options.map.log_odds_free = static_cast<float>(flags.Double("log-odds-free", options.map.log_odds_free));
  options.map.log_odds_occupied = static_cast<float>(flags.Double("log-odds-occupied", options.map.log_odds_occupied));
  options.map.finest_resolution_m = flags.Double("resolution-m", options.map.finest_resolution_m);
  options.map.num_levels = static_cast<int>(flags.Int("levels", options.map.num_levels));
  options.max_range_m = flags.Double("max-range-m", options.max_range_m);
  slam::LoopCloserOptions loop;  // the back end (core/slam/loop_closer.h); on unless --no-loop-closure
  const bool loop_closure = !flags.Bool("no-loop-closure");
  loop.min_score = flags.Double("loop-min-score", loop.min_score);
  loop.loop_sigma_m = flags.Double("loop-sigma-m", loop.loop_sigma_m);
  loop.loop_sigma_rad = flags.Double("loop-sigma-deg", loop.loop_sigma_rad * 180 / M_PI) * M_PI / 180;
  loop.max_search_radius_m = flags.Double("loop-radius-m", loop.max_search_radius_m);
  loop.max_search_window_m = flags.Double("loop-window-m", loop.max_search_window_m);
  loop.min_travel_m = flags.Double("loop-min-travel-m", loop.min_travel_m);
  loop.odometry_sigma_per_m = flags.Double("odometry-sigma-per-m", loop.odometry_sigma_per_m);
  loop.max_front_end_variance_m2 = flags.Double("front-end-variance-cap", loop.max_front_end_variance_m2);
  if (flags.Bool("no-search")) options.matcher.search_linear_window_m = options.matcher.search_angular_window_rad = 0;
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "slam-eval: %s\n", e.c_str());
    return 2;
  }
  std::string json = "{";
  for (const std::string& name : Split(logs, ',')) {
    const std::string path = dir + "/" + name + "-corrected.log.gz";
    auto scans = rig::LoadCarmenScans(path);
    if (!scans) {
      std::fprintf(stderr, "slam-eval: %s\n", scans.error().c_str());
      return 1;
    }
    auto run = rig::RunSlam(*scans, options, !no_odometry, nullptr, loop_closure ? &loop : nullptr);
    if (!run) {
      std::fprintf(stderr, "slam-eval: %s: %s\n", name.c_str(), run.error().c_str());
      return 1;
    }
    auto scores = rig::ScoreSlam(*run, *scans);
    if (!scores) {
      std::fprintf(stderr, "slam-eval: %s: %s\n", name.c_str(), scores.error().c_str());
      return 1;
    }
    if (!per_scan.empty()) {
      // index, reference step error of the prior and of the result (m, deg), score, flags
      std::FILE* f = std::fopen((per_scan + name + ".txt").c_str(), "w");
      for (size_t i = 1; f != nullptr && i < run->poses.size(); ++i) {
        const auto& u = run->updates[i];
        const auto ref = geometry::Between(*(*scans)[i - 1].reference, *(*scans)[i].reference);
        const auto e_prior = ref.Inverse() * geometry::Between(run->poses[i - 1], u.prior);
        const auto e_pose = ref.Inverse() * geometry::Between(run->poses[i - 1], u.pose);
        std::fprintf(f, "%zu %.4f %.3f %.4f %.3f %.3f %d %d %d %d %d\n", i, std::hypot(e_prior.x, e_prior.y),
                     e_prior.theta * 180 / M_PI, std::hypot(e_pose.x, e_pose.y), e_pose.theta * 180 / M_PI, u.score,
                     u.iterations, u.num_points, u.degenerate, u.poor, u.map_updated);
      }
      if (f != nullptr) std::fclose(f);
    }
    // Raw odometry against the same reference, for scale.
    std::vector<geometry::Pose2> odometry, reference;
    for (const auto& in : *scans) {
      odometry.push_back(in.odometry.value_or(geometry::Pose2()));
      reference.push_back(*in.reference);
    }
    auto odo = slam::ComputeRelativePoseError(odometry, reference, 1);
    std::string one = rig::SlamScoresJson(*scores, *run);
    if (odo) {
      char extra[160];
      std::snprintf(extra, sizeof extra, ", \"odometry_rpe1_trans_m\": %.4f, \"odometry_rpe1_rot_deg\": %.3f}",
                    odo->mean_translation_m, odo->mean_rotation_deg);
      one = one.substr(0, one.size() - 1) + extra;
    }
    std::fprintf(stderr, "%-13s %s\n", name.c_str(), one.c_str());
    json += (json.size() > 1 ? ", \"" : "\"") + name + "\": " + one;
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}
