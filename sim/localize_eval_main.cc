// localize-eval [--worlds classroom,office,willow] [--runs N] [--seed S] [--no-kidnap]
//               [--kidnap-after-m M]   (travel tracked after convergence, before the kidnapping)
//               [--map MAP.yaml]   (localize on this map, e.g. the rig's sonar map; one world)
//               [--drive-on-estimate]   (the navigator drives on the filter's estimate and
//                 explores until localized, as fleet-agent does; default: on the true pose)
//               [--start-robot ID]   (every run starts at that world robot's start)
//               [--explore-heading-gain G]   (exploring: heading hold gain, 1/s; 0: random curvature)
//               [--explore-front-deg A] [--explore-diagonal-stop M]   (exploring: which sonars stop
//               it, and the diagonals' stop distance; WanderOptions::front_half_angle_deg,
//               diagonal_stop_distance_m)
//               [--explore-wall-after S]   (exploring: follow a wall after S s of wandering; 0: never)
//               [--explore-plan-after S]   (exploring: plan to a far place after S s not localized; 0: never)
//               [--png-dir DIR]   (a picture of every run: trajectories and particle clouds)
//               [--samples-dir DIR]   (every run's updates as CSV: t, travel, truth, estimate, state)
//               [--compare-laser [--laser-sigma M] [--laser-exponent E] [--laser-beams N]]
//                 (a laser likelihood-field localizer on the same runs: extra laser_* keys)
//               [--true-like WORLD:ROBOT] [--filter-truth]   (robots with ROBOT's true wheels and
//                 mounts; the filter on the nominal model, or with --filter-truth on the true one)
//               [--calibration CAL.yaml]   (the filter on the nominal model with this calibration
//                 applied, e.g. the rig's of the robot: a deployed robot; not with --filter-truth)
// Global sonar localization in the simulator: for each world, N seeded runs from a
// uniform prior (random start), then a kidnapping. Prints a table to stderr and, as the
// last stdout line, one JSON object keyed by world (scripts/eval localize-sim).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "core/common/flags.h"
#include "core/common/split.h"
#include "core/io/calibration_io.h"
#include "core/io/map_io.h"
#include "core/io/robot_model_io.h"
#include "core/viz/localization_render.h"
#include "sim/engine/localization_run.h"

using namespace sonarfleet;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// One filter's results over the runs of a world.
struct Tally {
  std::vector<double> travel, rmse_m, rmse_deg, update_ms;
  std::vector<double> rmse_localized_m, rmse_localized_deg;  // runs with localized updates after convergence
  int runs = 0, converged = 0, kidnapped = 0, recovered = 0, updates = 0, false_loc = 0;
  int updates_before = 0, false_before = 0, needless_lost = 0, by_reason[localization::kNumMclLostReasons] = {};
  double tracked_m = 0.0;
  void Add(const sim::LocalizationScore& r) {
    ++runs;
    needless_lost += r.needless_lost;
    for (int i = 0; i < localization::kNumMclLostReasons; ++i) by_reason[i] += r.needless_lost_by_reason[i];
    tracked_m += r.tracked_m;
    converged += r.converged;
    if (r.converged) {
      travel.push_back(r.travel_to_converge_m);
      rmse_m.push_back(r.rmse_m);
      rmse_deg.push_back(r.rmse_deg);
      if (r.localized_updates_tracked > 0) {
        rmse_localized_m.push_back(r.rmse_localized_m);
        rmse_localized_deg.push_back(r.rmse_localized_deg);
      }
    }
    kidnapped += r.kidnapped;
    recovered += r.kidnap_recovered;
    updates += r.updates;
    false_loc += r.false_localized_updates;
    updates_before += r.updates_before_kidnap;
    false_before += r.false_localized_before_kidnap;
    update_ms.push_back(r.update_ms_mean);
  }
  // RMSE over runs: root of the mean of the per-run mean squares.
  double Rmse(const std::vector<double>& per_run) const {
    double ms = 0;
    for (double v : per_run) ms += v * v;
    return std::sqrt(ms / std::max<size_t>(1, per_run.size()));
  }
  double ConvergedRate() const { return static_cast<double>(converged) / runs; }
  // Converged within the 15 m of travel (ConvergedRate counts the whole run).
  double ConvergedWithinRate(double travel_m) const {
    return static_cast<double>(std::count_if(travel.begin(), travel.end(), [&](double t) { return t <= travel_m; })) / runs;
  }
  double FalseRate() const { return updates ? static_cast<double>(false_loc) / updates : 0.0; }
  double FalseRateBeforeKidnap() const {
    return updates_before ? static_cast<double>(false_before) / updates_before : 0.0;
  }
  double NeedlessLostPer100m() const { return tracked_m > 0 ? 100.0 * needless_lost / tracked_m : 0.0; }
  double RecoveredRate() const { return kidnapped ? static_cast<double>(recovered) / kidnapped : 0.0; }
};

// One line per update: t_s, travel_m, true x y theta, estimated x y theta, MCL state.
bool WriteSamples(const std::string& path, const std::vector<sim::LocalizationSample>& samples) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "t_s,travel_m,x,y,theta,est_x,est_y,est_theta,state,particles,lost_reason,evidence,injection\n");
  for (const auto& s : samples)
    std::fprintf(f, "%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.4f,%s,%d,%s,%.3f,%.3f\n", s.t_s, s.travel_m, s.truth.x, s.truth.y,
                 s.truth.theta, s.estimate.x, s.estimate.y, s.estimate.theta, localization::MclStateName(s.state),
                 s.particles, localization::MclLostReasonName(s.lost_reason), s.evidence, s.injection);
  return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"no-kidnap", "drive-on-estimate", "wander", "compare-laser", "filter-truth", "evidence-scatter-only", "no-rival-audit", "print-audits", "no-suspicion-doubt",
                           "bystanders-known", "misfit-without-evidence"});
  const auto worlds = Split(flags.String("worlds", "classroom,office,willow"));
  const int runs = static_cast<int>(flags.Int("runs", 20));
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const bool kidnap = !flags.Bool("no-kidnap");
  // Travel after convergence before the kidnapping (or the end): how long tracking is tested.
  const double kidnap_after_m = flags.Double("kidnap-after-m", sim::LocalizationRunOptions{}.kidnap_after_m);
  const std::string png_dir = flags.String("png-dir", "");
  const std::string samples_dir = flags.String("samples-dir", "");
  const bool wander = flags.Bool("wander");
  // --drive-on-estimate: the navigator drives on the filter's estimate (explores until
  // localized), as fleet-agent does; without it, on the true pose.
  const bool drive_on_estimate = flags.Bool("drive-on-estimate");
  // --start-robot ID: every run starts at that world robot's start (not a random free pose).
  const std::string start_robot = flags.String("start-robot", "");
  // --explore-heading-gain G: the exploring navigator's WanderOptions::heading_hold_gain (0: off).
  // --explore-wall-after S: the exploring navigator's WanderOptions::wall_follow_after_s (0: never).
  const double explore_wall_after_s =
      flags.Double("explore-wall-after", navigation::NavigatorOptions{}.explore.wall_follow_after_s);
  // --explore-plan-after S: NavigatorOptions::explore_plan_after_s (0: wander only).
  const double explore_plan_after_s = flags.Double("explore-plan-after", navigation::NavigatorOptions{}.explore_plan_after_s);
  const double explore_heading_gain =
      flags.Double("explore-heading-gain", navigation::NavigatorOptions{}.explore.heading_hold_gain);
  const double explore_front_deg =
      flags.Double("explore-front-deg", navigation::NavigatorOptions{}.explore.front_half_angle_deg);
  const double explore_diagonal_stop =
      flags.Double("explore-diagonal-stop", navigation::NavigatorOptions{}.explore.diagonal_stop_distance_m);
  // --bystanders N: N more robots wander in the world (unmapped obstacles in front of the sonars).
  const int bystanders = static_cast<int>(flags.Int("bystanders", 0));
  // --bystanders-known: the filter hears where they are (as a fleet robot hears its peers).
  const bool bystanders_known = flags.Bool("bystanders-known");
  const bool print_audits = flags.Bool("print-audits");  // each rival audit, with the truth
  // The laser comparison: the reference robot's laser (config/robots/reference.yaml) on
  // the same runs, through the same filter with a likelihood field (extra laser_* keys).
  const bool compare_laser = flags.Bool("compare-laser");
  localization::LaserLikelihoodFieldOptions field_options;
  field_options.sigma_hit_m = flags.Double("laser-sigma", field_options.sigma_hit_m);
  field_options.max_beams = static_cast<int>(flags.Int("laser-beams", field_options.max_beams));
  field_options.likelihood_exponent = flags.Double("laser-exponent", field_options.likelihood_exponent);
  localization::SonarLocalizerOptions localizer;
  localization::MclOptions& mcl = localizer.mcl;
  mcl.max_particles = static_cast<int>(flags.Int("max-particles", mcl.max_particles));
  mcl.localized_updates = static_cast<int>(flags.Int("localized-updates", mcl.localized_updates));
  mcl.localized_min_travel_m = flags.Double("localized-min-travel", mcl.localized_min_travel_m);
  mcl.likelihood_exponent = flags.Double("likelihood-exponent", mcl.likelihood_exponent);
  mcl.max_injection_fraction = flags.Double("max-injection", mcl.max_injection_fraction);
  mcl.min_particles = static_cast<int>(flags.Int("min-particles", mcl.min_particles));
  mcl.lost_injection_updates = static_cast<int>(flags.Int("lost-injection-updates", mcl.lost_injection_updates));
  mcl.fit_readings = flags.Double("fit-readings", mcl.fit_readings);
  mcl.alpha_slow = flags.Double("alpha-slow", mcl.alpha_slow);
  mcl.lost_injection_fraction = flags.Double("lost-injection-fraction", mcl.lost_injection_fraction);
  mcl.localized_min_consistency = flags.Double("min-consistency", mcl.localized_min_consistency);
  mcl.lost_min_consistency = flags.Double("lost-consistency", mcl.lost_min_consistency);
  mcl.lost_global_particles = static_cast<int>(flags.Int("lost-global-particles", mcl.lost_global_particles));
  mcl.lost_confirm_updates = static_cast<int>(flags.Int("lost-confirm-updates", mcl.lost_confirm_updates));
  mcl.consistency_near_m = flags.Double("consistency-near", mcl.consistency_near_m);
  mcl.consistency_alpha = flags.Double("consistency-alpha", mcl.consistency_alpha);
  mcl.lost_evidence = flags.Double("lost-evidence", mcl.lost_evidence);
  mcl.lost_taboo_m = flags.Double("lost-taboo", mcl.lost_taboo_m);
  mcl.evidence_scatter_only = flags.Bool("evidence-scatter-only");
  // --hold-below-travel M: a localized robot that moved less than M only measures its
  // readings (SonarLocalizerOptions::hold_below_travel_m; 0: every update weighs).
  localizer.hold_below_travel_m = flags.Double("hold-below-travel", localizer.hold_below_travel_m);
  localizer.audit = !flags.Bool("no-rival-audit");
  localizer.audit_confirm_margin = flags.Double("audit-confirm-margin", localizer.audit_confirm_margin);
  localizer.audit_switch_margin = flags.Double("audit-switch-margin", localizer.audit_switch_margin);
  localizer.audit_second_opinion_below =
      flags.Double("audit-second-opinion-below", localizer.audit_second_opinion_below);
  localizer.audit_period_m = flags.Double("audit-period", localizer.audit_period_m);
  localizer.audit_options.history_m = flags.Double("audit-history", localizer.audit_options.history_m);
  localizer.audit_delay_s = flags.Double("audit-delay", localizer.audit_delay_s);
  localizer.audit_suspicion_evidence = flags.Double("audit-suspicion", localizer.audit_suspicion_evidence);
  localizer.audit_suspicion_min_m = flags.Double("audit-suspicion-min", localizer.audit_suspicion_min_m);
  localizer.audit_suspicion_margin = flags.Double("audit-suspicion-margin", localizer.audit_suspicion_margin);
  localizer.audit_suspicion_doubts = !flags.Bool("no-suspicion-doubt");
  mcl.evidence_agree = flags.Double("evidence-agree", mcl.evidence_agree);
  mcl.evidence_silent = flags.Double("evidence-silent", mcl.evidence_silent);
  mcl.evidence_longer = flags.Double("evidence-longer", mcl.evidence_longer);
  mcl.evidence_shorter = flags.Double("evidence-shorter", mcl.evidence_shorter);
  mcl.misfit_needs_evidence = !flags.Bool("misfit-without-evidence");
  localizer.near_injection_std_xy_m = flags.Double("localized-injection-std-m", localizer.near_injection_std_xy_m);
  localizer.near_injection_std_theta_rad =
      flags.Double("localized-injection-std-rad", localizer.near_injection_std_theta_rad);
  const std::string map_path = flags.String("map", "");
  localization::SonarRangeTableOptions table_options;
  table_options.robust_echo_rays = static_cast<int>(flags.Int("robust-echo-rays", table_options.robust_echo_rays));
  mcl.evidence_fragile_weight = flags.Double("evidence-fragile-weight", mcl.evidence_fragile_weight);
  mcl.evidence_fragile_silent = flags.Double("evidence-fragile-silent", mcl.evidence_fragile_silent);
  mcl.evidence_fragile_longer = flags.Double("evidence-fragile-longer", mcl.evidence_fragile_longer);
  // --true-like WORLD:ROBOT: every robot has ROBOT's true wheels and mounts (fleet-sim's flag);
  // --filter-truth: the filter uses them (a calibrated robot), else the nominal model.
  const std::string true_like = flags.String("true-like", "");
  const bool filter_truth = flags.Bool("filter-truth");
  const std::string calibration_path = flags.String("calibration", "");
  if (!map_path.empty() && worlds.size() != 1) {
    std::fprintf(stderr, "localize-eval: --map needs exactly one world in --worlds\n");
    return 2;
  }
  std::string errors = flags.Errors();
  if (errors.empty() && !(bystanders >= 0 && bystanders <= 20)) errors = "--bystanders must be 0..20";
  if (errors.empty() && filter_truth && !calibration_path.empty()) errors = "--calibration and --filter-truth exclude each other";
  std::optional<io::RobotCalibrationRecord> calibration;
  if (errors.empty() && !calibration_path.empty()) {
    auto c = io::LoadCalibration(calibration_path);
    if (c) calibration = *c;
    else errors = c.error();
  }
  if (errors.empty() && !(table_options.robust_echo_rays >= 1 && table_options.robust_echo_rays <= 11))
    errors = "--robust-echo-rays must be 1..11";
  if (!errors.empty()) {
    std::fprintf(stderr, "localize-eval: %s\n", errors.c_str());
    return 2;
  }
  std::optional<robot::LaserMount> laser;
  if (compare_laser) {
    const std::string path = sim::DefaultRobotsDir() + "/reference.yaml";
    auto reference = io::LoadRobotModel(path);
    if (!reference || !reference->laser) {
      std::fprintf(stderr, "localize-eval: %s\n", reference ? (path + ": no laser").c_str() : reference.error().c_str());
      return 1;
    }
    laser = reference->laser;
  }
  std::string json = "{";
  for (const std::string& name : worlds) {
    auto world = sim::LoadWorld(sim::ResolveWorldPath(name), {sim::DefaultRobotsDir()});
    if (!world) {
      std::fprintf(stderr, "localize-eval: %s\n", world.error().c_str());
      return 1;
    }
    if (!true_like.empty()) {
      const size_t colon = true_like.find(':');
      auto other = sim::LoadWorld(sim::ResolveWorldPath(true_like.substr(0, colon)), {sim::DefaultRobotsDir()});
      const std::string like_id = colon == std::string::npos ? "" : true_like.substr(colon + 1);
      const sim::WorldRobot* like = nullptr;
      if (other)
        for (const auto& r : other->robots)
          if (r.id == like_id) like = &r;
      if (like == nullptr) {
        std::fprintf(stderr, "localize-eval: --true-like %s: %s\n", true_like.c_str(),
                     other ? "no such robot (WORLD:ROBOT)" : other.error().c_str());
        return 2;
      }
      if (auto st = sim::GiveTrueParametersOf(*like, &*world); !st) {
        std::fprintf(stderr, "localize-eval: %s\n", st.error().c_str());
        return 1;
      }
    }
    int start_index = 0;
    if (!start_robot.empty()) {
      start_index = -1;
      for (size_t i = 0; i < world->robots.size(); ++i)
        if (world->robots[i].id == start_robot) start_index = static_cast<int>(i);
      if (start_index < 0) {
        std::fprintf(stderr, "localize-eval: --start-robot %s: world '%s' has no such robot\n", start_robot.c_str(),
                     name.c_str());
        return 2;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const robot::RobotModel& model = world->robots[0].nominal;
    std::optional<robot::RobotModel> calibrated;
    if (calibration) {
      auto m = io::ApplyCalibration(model, *calibration);
      if (!m) {
        std::fprintf(stderr, "localize-eval: --calibration %s: %s\n", calibration_path.c_str(), m.error().c_str());
        return 1;
      }
      calibrated = *m;
    }
    // The map a sonar robot would localize on: ground truth as sonar sees it (walls,
    // glass, table tops) until the rig's sonar mapping exists.
    // --map: the map the robots are given instead (the rig's).
    grid::OccupancyGrid sonar_map = sim::SonarGroundTruthMap(*world);
    if (!map_path.empty()) {
      auto loaded = io::LoadRosMap(map_path);
      if (!loaded) {
        std::fprintf(stderr, "localize-eval: %s\n", loaded.error().c_str());
        return 1;
      }
      sonar_map = std::move(loaded->grid);
    }
    auto table = std::make_shared<const localization::SonarRangeTable>(sonar_map, model.sonar.model, table_options);
    const double table_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::shared_ptr<const localization::LaserLikelihoodField> field;
    if (laser)
      field = std::make_shared<const localization::LaserLikelihoodField>(world->map, laser->model.range_max_m,
                                                                         field_options);
    Tally sonar_tally, laser_tally;
    for (int k = 0; k < runs; ++k) {
      sim::LocalizationRunOptions o;
      o.seed = seed + k;
      o.kidnap = kidnap;
      o.kidnap_after_m = kidnap_after_m;
      // Longer tracking before the kidnapping: as much travel left for the recovery.
      o.max_travel_m += std::max(0.0, kidnap_after_m - sim::LocalizationRunOptions{}.kidnap_after_m);
      o.localizer = localizer;
      o.filter_uses_truth = filter_truth;
      o.filter_model = calibrated;
      o.goal_directed = !wander;
      o.drive_on_estimate = drive_on_estimate;
      o.navigator.explore.heading_hold_gain = explore_heading_gain;
      o.navigator.explore.front_half_angle_deg = explore_front_deg;
      o.navigator.explore.diagonal_stop_distance_m = explore_diagonal_stop;
      o.navigator.explore.wall_follow_after_s = explore_wall_after_s;
      o.navigator.explore_plan_after_s = explore_plan_after_s;
      if (!start_robot.empty()) {
        o.random_start = false;
        o.robot = start_index;
      }
      o.bystanders = bystanders;
      o.bystanders_known = bystanders_known;
      o.print_audits = print_audits;
      o.laser_field = field;
      if (laser) o.laser = *laser;
      const auto r = sim::RunLocalization(*world, table, o);
      if (!png_dir.empty()) {
        viz::LocalizationRenderInput in;
        in.map = &sonar_map;
        for (const auto& smp : r.samples)
          in.frames.push_back({smp.truth, smp.estimate, smp.state == localization::MclState::kLocalized});
        const char* labels[] = {"start", "converged", "recovered", "end"};
        for (size_t c = 0; c < r.snapshots.size(); ++c) {
          char label[64];
          std::snprintf(label, sizeof(label), "%s (%.1f m)", c + 1 == r.snapshots.size() ? "end" : labels[std::min<size_t>(c, 2)],
                        r.snapshots[c].first);
          in.clouds.emplace_back(label, r.snapshots[c].second);
        }
        in.title = "sonar MCL, world '" + name + "', seed " + std::to_string(o.seed);
        const std::string path = png_dir + "/localize-" + name + "-" + std::to_string(o.seed) + ".png";
        if (!cv::imwrite(path, viz::RenderLocalization(in))) std::fprintf(stderr, "localize-eval: cannot write %s\n", path.c_str());
      }
      if (!samples_dir.empty()) {
        const std::string path = samples_dir + "/localize-" + name + "-" + std::to_string(o.seed) + ".csv";
        if (!WriteSamples(path, r.samples)) std::fprintf(stderr, "localize-eval: cannot write %s\n", path.c_str());
      }
      sonar_tally.Add(r);
      if (r.laser) {
        laser_tally.Add(*r.laser);
        std::fprintf(stderr, "%-10s run %2d: laser %s after %5.1f m, rmse %.3f m %.2f deg, false %d/%d (before kidnap %d/%d), kidnap %s (%.1f m), %.3f ms/update\n",
                     name.c_str(), k, r.laser->converged ? "converged" : "NOT converged", r.laser->travel_to_converge_m,
                     r.laser->rmse_m, r.laser->rmse_deg, r.laser->false_localized_updates, r.laser->updates,
                     r.laser->false_localized_before_kidnap, r.laser->updates_before_kidnap,
                     !r.laser->kidnapped ? "-" : r.laser->kidnap_recovered ? "recovered" : "NOT recovered",
                     r.laser->travel_to_recover_m, r.laser->update_ms_mean);
      }
      std::fprintf(stderr, "%-10s run %2d: %2d goals, %d collisions, %s after %5.1f m, rmse %.3f m %.2f deg, false %d/%d (before kidnap %d/%d), kidnap %s (%.1f m), %.3f ms/update\n",
                   name.c_str(), k, r.goals_reached, r.collisions, r.converged ? "converged" : "NOT converged", r.travel_to_converge_m, r.rmse_m,
                   r.rmse_deg, r.false_localized_updates, r.updates, r.false_localized_before_kidnap, r.updates_before_kidnap,
                   !r.kidnapped ? "-" : r.kidnap_recovered ? "recovered" : "NOT recovered", r.travel_to_recover_m,
                   r.update_ms_mean);
    }
    char buf[768];
    std::snprintf(buf, sizeof(buf),
                  "%s\"%s\": {\"runs\": %d, \"converged_rate\": %.3f, \"converged_within_15m_rate\": %.3f, "
                  "\"travel_to_converge_m_median\": %.2f, "
                  "\"rmse_m\": %.4f, \"rmse_deg\": %.3f, \"rmse_localized_m\": %.4f, \"rmse_localized_deg\": %.3f, "
                  "\"false_localized_rate\": %.4f, "
                  "\"false_localized_rate_before_kidnap\": %.4f, \"kidnap_recovered_rate\": %.3f, "
                  "\"needless_lost_per_100m\": %.2f, \"tracked_m\": %.1f, "
                  "\"update_ms_mean\": %.3f, \"table_build_s\": %.2f, \"table_mb\": %.2f",
                  json.size() > 1 ? ", " : "", name.c_str(), runs, sonar_tally.ConvergedRate(), sonar_tally.ConvergedWithinRate(15.0),
                  Median(sonar_tally.travel), sonar_tally.Rmse(sonar_tally.rmse_m), sonar_tally.Rmse(sonar_tally.rmse_deg),
                  sonar_tally.Rmse(sonar_tally.rmse_localized_m), sonar_tally.Rmse(sonar_tally.rmse_localized_deg),
                  sonar_tally.FalseRate(), sonar_tally.FalseRateBeforeKidnap(), sonar_tally.RecoveredRate(),
                  sonar_tally.NeedlessLostPer100m(), sonar_tally.tracked_m, Median(sonar_tally.update_ms), table_s, table->memory_bytes() / 1e6);
    json += buf;
    std::fprintf(stderr, "%-10s needless lost: %d in %.0f m tracked (spread %d, misfit %d, map disagrees %d)\n",
                 name.c_str(), sonar_tally.needless_lost, sonar_tally.tracked_m, sonar_tally.by_reason[static_cast<int>(localization::MclLostReason::kSpread)],
                 sonar_tally.by_reason[static_cast<int>(localization::MclLostReason::kMisfit)],
                 sonar_tally.by_reason[static_cast<int>(localization::MclLostReason::kDisagree)]);
    if (laser) {
      std::snprintf(buf, sizeof(buf),
                    ", \"laser_converged_rate\": %.3f, \"laser_travel_to_converge_m_median\": %.2f, "
                    "\"laser_rmse_m\": %.4f, \"laser_rmse_deg\": %.3f, \"laser_false_localized_rate\": %.4f, "
                    "\"laser_false_localized_rate_before_kidnap\": %.4f, \"laser_kidnap_recovered_rate\": %.3f, "
                    "\"laser_update_ms_mean\": %.3f",
                    laser_tally.ConvergedRate(), Median(laser_tally.travel), laser_tally.Rmse(laser_tally.rmse_m),
                    laser_tally.Rmse(laser_tally.rmse_deg), laser_tally.FalseRate(), laser_tally.FalseRateBeforeKidnap(),
                    laser_tally.RecoveredRate(),
                    Median(laser_tally.update_ms));
      json += buf;
    }
    json += "}";
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}
