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

}  // namespace

LocalizationRunResult RunLocalization(const World& world, std::shared_ptr<const localization::SonarRangeTable> table,
                                      const LocalizationRunOptions& o) {
  World w = world;
  WorldRobot robot = w.robots.at(o.robot);
  std::mt19937_64 rng(o.seed * 7919 + 17);
  if (o.random_start) robot.start = RandomFreePose(*table, rng);
  w.robots = {robot};
  FleetSimulatorOptions so;
  so.seed = o.seed;
  FleetSimulator sim(std::move(w), so);
  control::Wander wander(o.wander, robot.nominal.sonar.mounts, o.seed + 101);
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
  localization::SonarLocalizer localizer(table, robot.nominal, o.localizer, o.seed + 202);
  const localization::SonarMcl& mcl = localizer.mcl();

  LocalizationRunResult r;
  r.snapshots.emplace_back(0.0, mcl.particles());
  double sum_sq_xy = 0, sum_sq_th = 0, update_ms = 0;
  int n_err = 0, streak = 0, kidnap_streak = 0;
  double candidate_travel = -1, kidnap_travel = -1;
  StepOutput out;
  for (int64_t step = 0;; ++step) {
    const double travel = sim.state(0).distance_travelled_m;
    if (travel > o.max_travel_m) break;
    if ((sim.utime() - so.start_utime) * 1e-6 > o.max_sim_time_s) break;
    if (r.kidnapped && (r.kidnap_recovered || travel - kidnap_travel > o.kidnap_recover_within_m)) break;
    if (!o.kidnap && r.converged && travel > r.travel_to_converge_m + o.kidnap_after_m) break;
    if (r.converged && o.kidnap && !r.kidnapped && travel > r.travel_to_converge_m + o.kidnap_after_m) {
      const geometry::Pose2 here = sim.state(0).pose;
      sim.SetPose(0, RandomFreePose(*table, rng, &here));
      r.kidnapped = true;
      kidnap_travel = travel;
    }
    if (step % 5 == 0) {
      if (driver) {
        localization::MclEstimate truth_estimate;
        truth_estimate.pose = sim.state(0).pose;
        truth_estimate.state = localization::MclState::kLocalized;
        if (!driver->goal()) next_goal(sim.state(0).pose);
        const auto nav = driver->Step(sim.utime(), truth_estimate, sim.state(0).twist, 0.05);
        if (nav.state == navigation::NavState::kArrived) ++r.goals_reached;
        sim.SetCommand(0, nav.twist);
      } else {
        sim.SetCommand(0, wander.Command(sim.utime()));
      }
    }
    out.Clear();
    sim.Step(&out);
    for (const auto& e : out.events)
      r.collisions += e.type == SimEvent::Type::kCollisionWall || e.type == SimEvent::Type::kCollisionRobot;
    for (const auto& [i, scan] : out.sonar) {
      if (driver) driver->OnSonar(scan);
      wander.OnSonar(scan);
      localizer.OnSonar(scan);
    }
    for (const auto& [i, odom] : out.odometry) {
      if (driver) driver->OnOdometry(odom);
      wander.OnOdometry(odom);
      localizer.OnOdometry(odom);
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (!localizer.Update(sim.utime())) continue;
    update_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++r.updates;

    const geometry::Pose2 truth = sim.state(0).pose;
    const auto& est = mcl.estimate();
    const double err_xy = (est.pose.translation() - truth.translation()).norm();
    const double err_th = std::abs(geometry::NormalizeAngle(est.pose.theta - truth.theta));
    const bool localized = est.state == localization::MclState::kLocalized;
    const bool within = localized && err_xy <= o.converged_xy_m && err_th <= o.converged_theta_rad;
    if (localized && err_xy > o.false_localized_xy_m) ++r.false_localized_updates;
    if (!r.kidnapped) {
      ++r.updates_before_kidnap;
      if (localized && err_xy > o.false_localized_xy_m) ++r.false_localized_before_kidnap;
    }
    r.samples.push_back({sim.utime() * 1e-6, travel, truth, est.pose, est.state, est.num_particles});

    if (!r.converged) {
      if (within) {
        if (streak++ == 0) candidate_travel = travel;
        if (streak >= kConfirmUpdates) {
          r.converged = true;
          r.travel_to_converge_m = candidate_travel;
          r.snapshots.emplace_back(travel, mcl.particles());
        }
      } else {
        streak = 0;
      }
    } else if (!r.kidnapped) {
      sum_sq_xy += err_xy * err_xy;
      sum_sq_th += err_th * err_th;
      ++n_err;
    } else if (!r.kidnap_recovered) {
      kidnap_streak = within ? kidnap_streak + 1 : 0;
      if (kidnap_streak >= kConfirmUpdates) {
        r.kidnap_recovered = true;
        r.travel_to_recover_m = travel - kidnap_travel;
        r.snapshots.emplace_back(travel, mcl.particles());
      }
    }
  }
  if (n_err > 0) {
    r.rmse_m = std::sqrt(sum_sq_xy / n_err);
    r.rmse_deg = std::sqrt(sum_sq_th / n_err) * 180.0 / M_PI;
  }
  r.update_ms_mean = r.updates > 0 ? update_ms / r.updates : 0.0;
  r.snapshots.emplace_back(sim.state(0).distance_travelled_m, mcl.particles());
  return r;
}

}  // namespace sonarfleet::sim
