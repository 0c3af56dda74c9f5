#pragma once
// One closed-loop localization experiment in the simulator: a robot wanders on its
// sonars while SonarMcl localizes it from a uniform prior; optionally the robot is
// kidnapped once converged. Pure: runs the engine in-process on sim time.
#include <memory>
#include <vector>

#include <optional>

#include "core/control/wander.h"
#include "core/localization/laser_localizer.h"
#include "core/localization/sonar_localizer.h"
#include "core/navigation/navigator.h"
#include "sim/engine/fleet_simulator.h"

namespace sonarfleet::sim {

struct LocalizationRunOptions {
  uint64_t seed = 1;
  int robot = 0;                      // which world robot drives (the others are removed)
  // Other robots of the same model wandering on their sonars (control::Wander) from random
  // free starts: unmapped moving obstacles in front of the sonars, as in a classroom fleet.
  int bystanders = 0;
  // The filter is told where the bystanders are (SonarLocalizer::SetKnownRobots), as a
  // fleet robot hears its peers' poses.
  bool bystanders_known = false;
  bool random_start = true;           // start anywhere the robot fits (seeded), not at the world's start
  // How the robot moves, independently of the filter under test: true = to random goals
  // through the building (a navigator fed with the TRUE pose), false = sonar wandering.
  bool goal_directed = true;
  // With goal_directed: the navigator drives on the FILTER's estimate, as fleet-agent does
  // (it explores on its sonars until localized, then goes to random goals from where it
  // believes it is). This measures the whole agent loop, exploration included; false
  // measures the filter alone on a drive through the building.
  bool drive_on_estimate = false;
  double min_goal_distance_m = 4.0;
  double max_travel_m = 40.0;         // give up after this much travel...
  double max_sim_time_s = 600.0;      // ...or this much time (a robot that cannot move)
  // Converged: localized and within these bounds of the truth, and it stays.
  double converged_xy_m = 0.3;
  double converged_theta_rad = 10.0 * M_PI / 180.0;
  double false_localized_xy_m = 1.0;
  bool kidnap = true;
  double kidnap_after_m = 5.0;        // travel after convergence before the kidnapping
  double kidnap_recover_within_m = 20.0;
  localization::SonarLocalizerOptions localizer;
  bool print_audits = false;  // each rival audit to stderr, with the truth
  // The filter uses the robot's TRUE wheels and sonar mounts (a perfect calibration; the rig's
  // is within 0.1 % / 4 mm / 0.4 deg of it) and dead-reckons from the encoder ticks with them,
  // as fleet-agent does once calibrated. false: the nominal model and the driver's odometry.
  bool filter_uses_truth = false;
  // The filter uses this model instead (e.g. the nominal one with the rig's calibration of
  // the robot applied: io::ApplyCalibration) and dead-reckons from the ticks with it, as
  // with filter_uses_truth. Takes precedence over it.
  std::optional<robot::RobotModel> filter_model;
  // Laser comparison (off when laser_field is null): a LaserLocalizer with the same
  // filter options runs on the same run (trajectory, odometry, kidnapping), on scans of
  // `laser` simulated from the true pose with their own seeded noise, so the sonar
  // results stay exactly what they are without it. The run goes on (sonar results
  // frozen) until the laser filter is done too.
  std::shared_ptr<const localization::LaserLikelihoodField> laser_field;
  robot::LaserMount laser;
  control::WanderOptions wander;
  navigation::NavigatorOptions navigator;
};

struct LocalizationSample {
  double t_s, travel_m;
  geometry::Pose2 truth, estimate;
  localization::MclState state;
  int particles;
  localization::MclLostReason lost_reason;  // the filter's last localized -> lost transition
  double evidence;                          // the readings' evidence against the estimate (MclEstimate)
  double injection;                         // the fraction of random particles the update drew
};

// How one filter did on a run.
struct LocalizationScore {
  bool converged = false;
  double travel_to_converge_m = -1.0;
  // After convergence (and before any kidnapping): errors of every update.
  double rmse_m = 0.0, rmse_deg = 0.0;
  // The same over the updates where the filter said it was localized (what a robot acting
  // on its estimate gets); rmse_m also counts updates that honestly say "not localized".
  double rmse_localized_m = 0.0, rmse_localized_deg = 0.0;
  int localized_updates_tracked = 0;
  int updates = 0, false_localized_updates = 0;
  int updates_before_kidnap = 0, false_localized_before_kidnap = 0;
  // After convergence, before any kidnapping: a localized filter that stopped saying so
  // while its estimate was still right (within the converged bounds) - a robot that
  // leaves its task to re-localize for nothing.
  int needless_lost = 0;
  int needless_lost_by_reason[localization::kNumMclLostReasons] = {};  // by localization::MclLostReason
  double tracked_m = 0.0;  // travel over which needless_lost was counted
  bool kidnapped = false, kidnap_recovered = false;
  double travel_to_recover_m = -1.0;
  double update_ms_mean = 0.0;
};

// The sonar filter's score, and the laser filter's with the comparison on.
struct LocalizationRunResult : LocalizationScore {
  std::optional<LocalizationScore> laser;
  int goals_reached = 0, collisions = 0;
  std::vector<LocalizationSample> samples;
  std::vector<std::pair<double, std::vector<localization::Particle>>> snapshots;  // travel_m, cloud
};

// `table` must be built from `world.map` with the robot's sonar options.
LocalizationRunResult RunLocalization(const World& world, std::shared_ptr<const localization::SonarRangeTable> table,
                                      const LocalizationRunOptions& options);

}  // namespace sonarfleet::sim
