#include "sim/engine/localization_run.h"

#include <chrono>
#include <cmath>
#include <map>
#include <random>

namespace sonarfleet::sim {

namespace {

constexpr int kConfirmUpdates = 20;  // "and stays": this many updates in a row within bounds

geometry::Pose2 RandomFreePose(const localization::SonarRangeTable& table, std::mt19937_64& rng,
                               const geometry::Pose2* far_from = nullptr) {
  const auto& cells = table.robot_cells();
  const auto& g = table.geometry();
  std::uniform_int_distribution<size_t> pick(0, cells.size() - 1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int attempt = 0;; ++attempt) {
    const int c = cells[pick(rng)];
    const Eigen::Vector2d p = g.CellCenter(c % g.width, c / g.width);
    // Prefer starts with a little room around (a robot is rarely parked touching a wall).
    bool roomy = true;
    for (int dx = -1; dx <= 1 && roomy; ++dx)
      for (int dy = -1; dy <= 1 && roomy; ++dy)
        roomy = std::binary_search(cells.begin(), cells.end(), c + dy * g.width + dx);
    if (!roomy && attempt < 100) continue;
    if (far_from && (p - far_from->translation()).norm() < 3.0 && attempt < 100) continue;
    return {p.x(), p.y(), u(rng)};
  }
}

// Scores one filter's updates against the truth (sonar and laser alike).
class Scorer {
 public:
  enum class Event { kNone, kConverged, kRecovered };
  Scorer(const LocalizationRunOptions& o, LocalizationScore* score) : o_(o), s_(*score) {}

  // The kidnapping happened: it counts for this filter only if it had converged.
  void Kidnapped(double travel) {
    if (!s_.converged) return;
    s_.kidnapped = true;
    kidnap_travel_ = travel;
  }
  // Done: recovered or given up after a kidnapping, or enough travel after convergence
  // without one (`kidnap_pending`: one is still to come).
  bool Done(double travel, bool kidnap_pending) const {
    if (s_.kidnapped) return s_.kidnap_recovered || travel - kidnap_travel_ > o_.kidnap_recover_within_m;
    return !kidnap_pending && s_.converged && travel > s_.travel_to_converge_m + o_.kidnap_after_m;
  }
  Event Add(const geometry::Pose2& truth, const localization::MclEstimate& est, double travel, double update_ms) {
    update_ms_ += update_ms;
    ++s_.updates;
    const double err_xy = (est.pose.translation() - truth.translation()).norm();
    const double err_th = std::abs(geometry::NormalizeAngle(est.pose.theta - truth.theta));
    const bool localized = est.state == localization::MclState::kLocalized;
    const bool right = err_xy <= o_.converged_xy_m && err_th <= o_.converged_theta_rad;
    const bool within = localized && right;
    const bool was_localized = was_localized_;
    was_localized_ = localized;
    if (localized && err_xy > o_.false_localized_xy_m) ++s_.false_localized_updates;
    if (!s_.kidnapped) {
      ++s_.updates_before_kidnap;
      if (localized && err_xy > o_.false_localized_xy_m) ++s_.false_localized_before_kidnap;
    }
    if (!s_.converged) {
      if (within) {
        if (streak_++ == 0) candidate_travel_ = travel;
        if (streak_ >= kConfirmUpdates) {
          s_.converged = true;
          s_.travel_to_converge_m = candidate_travel_;
          return Event::kConverged;
        }
      } else {
        streak_ = 0;
      }
    } else if (!s_.kidnapped) {
      if (was_localized && !localized && right) {
        ++s_.needless_lost;
        ++s_.needless_lost_by_reason[static_cast<int>(est.lost_reason)];
      }
      s_.tracked_m = travel - s_.travel_to_converge_m;
      sum_sq_xy_ += err_xy * err_xy;
      sum_sq_th_ += err_th * err_th;
      ++n_err_;
      if (localized) {
        loc_sq_xy_ += err_xy * err_xy;
        loc_sq_th_ += err_th * err_th;
        ++s_.localized_updates_tracked;
      }
    } else if (!s_.kidnap_recovered) {
      kidnap_streak_ = within ? kidnap_streak_ + 1 : 0;
      if (kidnap_streak_ >= kConfirmUpdates) {
        s_.kidnap_recovered = true;
        s_.travel_to_recover_m = travel - kidnap_travel_;
        return Event::kRecovered;
      }
    }
    return Event::kNone;
  }
  void Finish() {
    if (n_err_ > 0) {
      s_.rmse_m = std::sqrt(sum_sq_xy_ / n_err_);
      s_.rmse_deg = std::sqrt(sum_sq_th_ / n_err_) * 180.0 / M_PI;
    }
    if (const int n = s_.localized_updates_tracked; n > 0) {
      s_.rmse_localized_m = std::sqrt(loc_sq_xy_ / n);
      s_.rmse_localized_deg = std::sqrt(loc_sq_th_ / n) * 180.0 / M_PI;
    }
    s_.update_ms_mean = s_.updates > 0 ? update_ms_ / s_.updates : 0.0;
  }

 private:
  const LocalizationRunOptions& o_;
  LocalizationScore& s_;
  double sum_sq_xy_ = 0, sum_sq_th_ = 0, update_ms_ = 0;
  double loc_sq_xy_ = 0, loc_sq_th_ = 0;  // over the localized updates among those
  bool was_localized_ = false;
  int n_err_ = 0, streak_ = 0, kidnap_streak_ = 0;
  double candidate_travel_ = -1, kidnap_travel_ = -1;
};

}  // namespace

LocalizationRunResult RunLocalization(const World& world, std::shared_ptr<const localization::SonarRangeTable> table,
                                      const LocalizationRunOptions& o) {
  World w = world;
  WorldRobot robot = w.robots.at(o.robot);
  std::mt19937_64 rng(o.seed * 7919 + 17);
  if (o.random_start) robot.start = RandomFreePose(*table, rng);
  w.robots = {robot};
  for (int b = 0; b < o.bystanders; ++b) {
    WorldRobot other = robot;
    other.id = robot.id + "-bystander" + std::to_string(b);
    for (int attempt = 0; attempt < 200; ++attempt) {
      other.start = RandomFreePose(*table, rng);
      bool clear = true;
      for (const auto& placed : w.robots)
        clear = clear && (placed.start.translation() - other.start.translation()).norm() > 1.0;
      if (clear) break;
    }
    w.robots.push_back(other);
  }
  FleetSimulatorOptions so;
  so.seed = o.seed;
  FleetSimulator sim(std::move(w), so);
  control::Wander wander(o.wander, robot.nominal.sonar.mounts, o.seed + 101);
  std::vector<control::Wander> bystanders;
  for (int b = 0; b < o.bystanders; ++b) bystanders.emplace_back(o.wander, robot.nominal.sonar.mounts, o.seed + 401 + b);
  // The goal-directed driver plans on the map the robot is localized on (the table's).
  std::unique_ptr<navigation::Navigator> driver;
  if (o.goal_directed) driver = std::make_unique<navigation::Navigator>(world.map, robot.nominal, o.navigator, o.seed + 303);
  auto next_goal = [&](const geometry::Pose2& from) {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const geometry::Pose2 g = RandomFreePose(*table, rng);
      if ((g.translation() - from.translation()).norm() < o.min_goal_distance_m) continue;
      navigation::Goal goal;
      goal.id = "explore";
      goal.pose = g;
      goal.xy_tolerance_m = 0.3;
      if (driver->SetGoal(goal) == navigation::NavFailure::kNone) return;
    }
  };
  robot::RobotModel filter_model = robot.nominal;
  if (o.filter_uses_truth) {
    filter_model.kinematics = robot.truth.kinematics;
    filter_model.sonar.mounts = robot.truth.sonar.mounts;
  }
  if (o.filter_model) filter_model = *o.filter_model;
  const bool own_odometry = o.filter_uses_truth || o.filter_model.has_value();
  kinematics::TickOdometry calibrated_odometry(filter_model.kinematics);
  localization::SonarLocalizer localizer(table, filter_model, o.localizer, o.seed + 202);
  const localization::SonarMcl& mcl = localizer.mcl();

  LocalizationRunResult r;
  r.snapshots.emplace_back(0.0, mcl.particles());
  Scorer sonar(o, &r);
  // The laser comparison: its own filter, scans and noise; none of it touches the sonar run.
  std::unique_ptr<localization::LaserLocalizer> laser;
  std::unique_ptr<Scorer> laser_score;
  std::mt19937_64 laser_rng(o.seed * 104729 + 7);
  int64_t next_laser_utime = sim.utime();
  if (o.laser_field) {
    laser = std::make_unique<localization::LaserLocalizer>(table, o.laser_field, robot.nominal, o.localizer,
                                                           o.seed + 202);
    r.laser.emplace();
    laser_score = std::make_unique<Scorer>(o, &*r.laser);
  }
  bool sonar_done = false;
  auto finish_sonar = [&] {
    sonar_done = true;
    r.snapshots.emplace_back(sim.state(0).distance_travelled_m, mcl.particles());
  };
  StepOutput out;
  for (int64_t step = 0;; ++step) {
    const double travel = sim.state(0).distance_travelled_m;
    if (travel > o.max_travel_m) break;
    if ((sim.utime() - so.start_utime) * 1e-6 > o.max_sim_time_s) break;
    const bool kidnap_pending = o.kidnap && !r.kidnapped;
    if (!sonar_done && sonar.Done(travel, kidnap_pending)) finish_sonar();
    if (sonar_done && (!laser || laser_score->Done(travel, kidnap_pending))) break;
    if (r.converged && o.kidnap && !r.kidnapped && travel > r.travel_to_converge_m + o.kidnap_after_m) {
      const geometry::Pose2 here = sim.state(0).pose;
      sim.SetPose(0, RandomFreePose(*table, rng, &here));
      sonar.Kidnapped(travel);
      if (laser_score) laser_score->Kidnapped(travel);
    }
    if (step % 5 == 0) {
      if (driver) {
        localization::MclEstimate drive_estimate = localizer.estimate();
        if (!o.drive_on_estimate) {
          drive_estimate.pose = sim.state(0).pose;
          drive_estimate.state = localization::MclState::kLocalized;
        }
        const bool localized = drive_estimate.state == localization::MclState::kLocalized;
        if (localized && !driver->goal()) next_goal(drive_estimate.pose);
        const auto nav = driver->Step(sim.utime(), drive_estimate, sim.state(0).twist, 0.05);
        if (nav.state == navigation::NavState::kArrived && !sonar_done) ++r.goals_reached;
        sim.SetCommand(0, nav.twist);
      } else {
        sim.SetCommand(0, wander.Command(sim.utime()));
      }
      for (int b = 0; b < o.bystanders; ++b) sim.SetCommand(b + 1, bystanders[b].Command(sim.utime()));
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      r.collisions += !sonar_done && e.robot == 0 &&
                      (e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot);
    for (const auto& [i, scan] : out.sonar) {
      if (i > 0) {
        bystanders[i - 1].OnSonar(scan);
        continue;
      }
      if (driver) driver->OnSonar(scan);
      wander.OnSonar(scan);
      localizer.OnSonar(scan);
    }
    for (const auto& [i, odom] : out.odometry) {
      if (i > 0) {
        bystanders[i - 1].OnOdometry(odom);
        continue;
      }
      if (driver) driver->OnOdometry(odom);
      wander.OnOdometry(odom);
      if (own_odometry) {
        sensors::OdometryMeasurement calibrated = odom;
        calibrated.pose = calibrated_odometry.Update(odom.left_ticks, odom.right_ticks);
        localizer.OnOdometry(calibrated);
      } else {
        localizer.OnOdometry(odom);
      }
      if (laser) laser->OnOdometry(odom);
    }
    const geometry::Pose2 truth = sim.state(0).pose;
    if (laser && !laser_score->Done(travel, kidnap_pending)) {
      if (sim.utime() >= next_laser_utime) {
        sensors::LaserScan scan;
        scan.utime = sim.utime();
        scan.angle_min_rad = o.laser.model.angle_min_rad;
        scan.angle_increment_rad = o.laser.model.angle_increment_rad;
        scan.range_min_m = o.laser.model.range_min_m;
        scan.range_max_m = o.laser.model.range_max_m;
        scan.mount = o.laser.pose;
        scan.ranges = sensors::SimulateLaserScan(sim.scene(), truth * o.laser.pose, o.laser.model, laser_rng, 0);
        laser->OnLaser(scan);
        next_laser_utime += static_cast<int64_t>(std::llround(1e6 / o.laser.model.rate_hz));
      }
      const auto t0 = std::chrono::steady_clock::now();
      if (laser->Update(sim.utime())) {
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        laser_score->Add(truth, laser->estimate(), travel, ms);
      }
    }
    if (sonar_done) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const int audits_before = localizer.audit_counts().audits;
    if (o.bystanders_known && o.bystanders > 0) {
      std::vector<localization::KnownRobot> known;
      for (int b = 1; b <= o.bystanders; ++b) known.push_back({sim.state(b).pose.translation(), robot.nominal.radius_m});
      localizer.SetKnownRobots(std::move(known));
    }
    if (!localizer.Update(sim.utime())) continue;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const localization::MclEstimate est = localizer.estimate();
    if (o.print_audits && localizer.audit_counts().audits != audits_before) {
      const auto& a = localizer.last_audit();
      std::fprintf(stderr, "  audit t=%.1f travel %.1f m: truth (%.2f, %.2f, %.0f) estimate (%.2f, %.2f, %.0f) %.1f", sim.utime() * 1e-6,
                   travel, truth.x, truth.y, truth.theta * 180 / M_PI, a.estimate.x, a.estimate.y,
                   a.estimate.theta * 180 / M_PI, a.estimate_log_likelihood);
      if (a.rival)
        std::fprintf(stderr, " rival (%.2f, %.2f, %.0f) margin %.1f", a.rival->x, a.rival->y, a.rival->theta * 180 / M_PI,
                     a.margin());
      std::fprintf(stderr, " -> %s\n", localization::MclStateName(est.state));
    }
    r.samples.push_back(
        {sim.utime() * 1e-6, travel, truth, est.pose, est.state, est.num_particles, est.lost_reason, est.evidence,
         est.injection_fraction});
    if (sonar.Add(truth, est, travel, ms) != Scorer::Event::kNone) r.snapshots.emplace_back(travel, mcl.particles());
  }
  sonar.Finish();
  if (laser_score) laser_score->Finish();
  if (!sonar_done) r.snapshots.emplace_back(sim.state(0).distance_travelled_m, mcl.particles());
  return r;
}

}  // namespace sonarfleet::sim
