#include "sim/engine/fleet_simulator.h"

#include <algorithm>
#include <cmath>

#include "core/kinematics/velocity_limits.h"

namespace sonarfleet::sim {

namespace {

int64_t SecondsToUs(double s) { return static_cast<int64_t>(std::llround(s * 1e6)); }

constexpr double kContactHysteresisM = 0.01;  // contact ends this far from the obstacle
constexpr double kCreepToleranceM = 1e-4;     // per step: slip while turning in place
constexpr double kMaxPenetrationM = 0.005;    // never closer than this into an obstacle

int64_t FloorDiv(double value) { return static_cast<int64_t>(std::floor(value)); }

}  // namespace

void StepOutput::Clear() {
  odometry.clear();
  sonar.clear();
  laser.clear();
  ground_truth.clear();
  events.clear();
}

FleetSimulator::FleetSimulator(World world, const FleetSimulatorOptions& options)
    : world_(std::move(world)), options_(options), scene_(WorldScene(world_)) {
  utime_ = options_.start_utime;
  dt_us_ = SecondsToUs(options_.physics_dt_s);
  next_odometry_utime_ = utime_;
  next_ground_truth_utime_ = utime_;
  for (size_t i = 0; i < world_.robots.size(); ++i) {
    const WorldRobot& r = world_.robots[i];
    SimRobotState s;
    s.pose = r.start;
    s.next_sonar_utime = utime_;
    s.next_laser_utime = utime_;
    states_.push_back(s);
    odometry_.emplace_back(r.nominal.kinematics);
    // Decorrelated per-robot streams derived from one seed.
    std::seed_seq seq{options_.seed, static_cast<uint64_t>(i), uint64_t{0x5eed}};
    rngs_.emplace_back(seq);
  }
  UpdateDiscs();
}

int FleetSimulator::RobotIndex(const std::string& id) const {
  for (size_t i = 0; i < world_.robots.size(); ++i)
    if (world_.robots[i].id == id) return static_cast<int>(i);
  return -1;
}

void FleetSimulator::SetPose(int robot, const geometry::Pose2& pose) {
  states_[robot].pose = pose;
  UpdateDiscs();
}

bool FleetSimulator::SetCommand(int robot, const kinematics::Twist& command) {
  if (!std::isfinite(command.v_mps) || !std::isfinite(command.omega_radps)) return false;
  SimRobotState& s = states_[robot];
  s.command = command;
  s.command_utime = utime_;
  return true;
}

void FleetSimulator::UpdateDiscs() {
  std::vector<sensors::Disc> discs;
  for (size_t i = 0; i < states_.size(); ++i)
    discs.push_back({states_[i].pose.translation(), world_.robots[i].truth.radius_m, static_cast<int>(i)});
  scene_.SetDiscs(std::move(discs));
}

double FleetSimulator::WallClearance(const Eigen::Vector2d& p) const {
  // The distance field is measured between cell centres; the wall surface is half a cell nearer.
  double clearance = scene_.walls().At(p) - 0.5 * scene_.walls().geometry().resolution_m;
  // Glass is invisible to the laser (so it is not in the map) but just as solid; so are
  // the table tops' edges (a desk's legs, bars and bags keep a small robot from driving
  // under it, and a robot under a desk would be boxed in by its sonar echoes).
  for (const auto* list : {&world_.glass, &world_.tables})
  for (const sensors::Segment& g : *list) {
    const Eigen::Vector2d e = g.b - g.a;
    const double t = e.squaredNorm() > 0 ? std::clamp((p - g.a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    clearance = std::min(clearance, (p - (g.a + t * e)).norm());
  }
  return clearance;
}

int FleetSimulator::CollidingRobot(int i, const geometry::Pose2& pose) const {
  return CollidingRobotWithin(i, pose, 0.0);
}

int FleetSimulator::CollidingRobotWithin(int i, const geometry::Pose2& pose, double margin_m) const {
  for (size_t j = 0; j < states_.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const double min_d = world_.robots[i].truth.radius_m + world_.robots[j].truth.radius_m + margin_m;
    if ((states_[j].pose.translation() - pose.translation()).squaredNorm() < min_d * min_d)
      return static_cast<int>(j);
  }
  return -1;
}

void FleetSimulator::MoveRobot(int i, StepOutput* out) {
  SimRobotState& s = states_[i];
  const WorldRobot& r = world_.robots[i];
  const double dt = options_.physics_dt_s;

  const bool expired =
      s.command_utime < 0 || utime_ - s.command_utime > SecondsToUs(options_.watchdog_timeout_s);
  if (expired != s.watchdog_stopped) {
    s.watchdog_stopped = expired;
    out->events.push_back({utime_, i,
                           expired ? SimEvent::Type::kWatchdogStop : SimEvent::Type::kWatchdogResume, -1,
                           s.pose});
  }
  const kinematics::Twist target = expired ? kinematics::Twist{} : s.command;
  s.twist = kinematics::LimitTwist(r.truth.limits, s.twist, target, dt);

  // The firmware turns the twist into wheel speeds with the NOMINAL parameters; the
  // ground moves the robot with the TRUE ones, plus slip.
  const kinematics::WheelSpeeds w = kinematics::ToWheelSpeeds(r.nominal.kinematics, s.twist);
  const double dphi_l = w.left_radps * dt, dphi_r = w.right_radps * dt;
  std::normal_distribution<double> slip(0.0, r.truth.slip_std_fraction);
  const double slip_l = 1.0 + slip(rngs_[i]), slip_r = 1.0 + slip(rngs_[i]);
  const geometry::Pose2 next =
      kinematics::IntegrateWheels(s.pose, r.truth.kinematics, dphi_l * slip_l, dphi_r * slip_r);

  const bool moving = std::abs(dphi_l) + std::abs(dphi_r) > 0.0;
  // A move is blocked when it brings the footprint into contact and closer; turning in
  // place (which only changes the clearance by slip) is not.
  const double clear_now = WallClearance(s.pose.translation());
  const double clear_next = WallClearance(next.translation());
  const double radius = r.truth.radius_m;
  const bool wall = moving && clear_next < radius &&
                    (clear_next < clear_now - kCreepToleranceM || clear_next < radius - kMaxPenetrationM);
  int other = -1;
  if (moving && !wall) {
    other = CollidingRobot(i, next);
    if (other >= 0) {
      const double min_d = radius + world_.robots[other].truth.radius_m;
      const double before = (states_[other].pose.translation() - s.pose.translation()).norm();
      const double after = (states_[other].pose.translation() - next.translation()).norm();
      if (after >= before - kCreepToleranceM && after > min_d - kMaxPenetrationM) other = -1;  // separating or turning
    }
  }
  if (wall || other >= 0) {
    // Bumper hit: the robot stops, the wheels don't turn.
    if (!s.in_collision) {
      out->events.push_back({utime_, i,
                             wall ? SimEvent::Type::kCollisionWall : SimEvent::Type::kCollisionRobot, other,
                             s.pose});
      ++s.num_collisions;
    }
    s.in_collision = true;
    s.twist = {};
    return;
  }
  // Contact ends (and a new collision may be reported) only once the robot is clearly
  // away from what it hit, so creeping against a wall is one collision, not many.
  if (s.in_collision) {
    const double clearance = WallClearance(next.translation());
    const int near_robot = CollidingRobotWithin(i, next, kContactHysteresisM);
    if (clearance > r.truth.radius_m + kContactHysteresisM && near_robot < 0) s.in_collision = false;
  }
  s.distance_travelled_m += (next.translation() - s.pose.translation()).norm();
  s.pose = next;
  s.wheel_angle_left_rad += dphi_l;
  s.wheel_angle_right_rad += dphi_r;
}

void FleetSimulator::Sense(int i, StepOutput* out) {
  SimRobotState& s = states_[i];
  const WorldRobot& r = world_.robots[i];
  const robot::SonarRing& ring = r.truth.sonar;
  if (utime_ >= s.next_sonar_utime && !ring.mounts.empty()) {
    sensors::SonarScan scan;
    scan.utime = utime_;
    scan.min_range_m = ring.model.min_range_m;
    scan.max_range_m = ring.model.max_range_m;
    scan.half_angle_rad = ring.model.half_angle_rad;
    for (const robot::SonarMount& m : ring.mounts) {
      if (m.group != s.next_sonar_group) continue;
      const sensors::SonarEcho e = sensors::SimulateSonarEcho(scene_, s.pose * m.pose, ring.model, rngs_[i], i);
      scan.readings.push_back({m.index, e.range_m, e.status, utime_});
    }
    // Crosstalk: a sonar may hear a neighbour of its group first.
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    if (ring.crosstalk_probability > 0.0 && scan.readings.size() > 1) {
      const auto original = scan.readings;
      for (size_t k = 0; k < scan.readings.size(); ++k) {
        if (u01(rngs_[i]) >= ring.crosstalk_probability) continue;
        const auto& other = original[(k + 1) % original.size()];
        if (other.status == sensors::SonarStatus::kValid &&
            (scan.readings[k].status != sensors::SonarStatus::kValid || other.range_m < scan.readings[k].range_m)) {
          scan.readings[k].range_m = other.range_m;
          scan.readings[k].status = other.status;
        }
      }
    }
    if (!scan.readings.empty()) out->sonar.emplace_back(i, std::move(scan));
    s.next_sonar_group = (s.next_sonar_group + 1) % std::max(1, ring.num_groups());
    s.next_sonar_utime += SecondsToUs(ring.group_period_s);
  }
  if (r.truth.laser && utime_ >= s.next_laser_utime) {
    const robot::LaserMount& lm = *r.truth.laser;
    sensors::LaserScan scan;
    scan.utime = utime_;
    scan.angle_min_rad = lm.model.angle_min_rad;
    scan.angle_increment_rad = lm.model.angle_increment_rad;
    scan.range_min_m = lm.model.range_min_m;
    scan.range_max_m = lm.model.range_max_m;
    scan.mount = r.nominal.laser ? r.nominal.laser->pose : lm.pose;
    scan.ranges = sensors::SimulateLaserScan(scene_, s.pose * lm.pose, lm.model, rngs_[i], i);
    out->laser.emplace_back(i, std::move(scan));
    s.next_laser_utime += SecondsToUs(1.0 / lm.model.rate_hz);
  }
}

void FleetSimulator::Step(StepOutput* out) {
  for (int i = 0; i < num_robots(); ++i) MoveRobot(i, out);
  utime_ += dt_us_;
  ++step_count_;
  UpdateDiscs();
  for (int i = 0; i < num_robots(); ++i) Sense(i, out);

  if (utime_ >= next_odometry_utime_) {
    for (int i = 0; i < num_robots(); ++i) {
      const SimRobotState& s = states_[i];
      const WorldRobot& r = world_.robots[i];
      const int tpr = r.nominal.kinematics.ticks_per_revolution;
      sensors::OdometryMeasurement m;
      m.utime = utime_;
      m.ticks_per_revolution = tpr;
      m.left_ticks = FloorDiv(s.wheel_angle_left_rad * tpr / (2.0 * M_PI));
      m.right_ticks = FloorDiv(s.wheel_angle_right_rad * tpr / (2.0 * M_PI));
      m.pose = odometry_[i].Update(m.left_ticks, m.right_ticks);
      // What the firmware reports: the twist it is executing.
      m.v_mps = s.twist.v_mps;
      m.omega_radps = s.twist.omega_radps;
      out->odometry.emplace_back(i, m);
    }
    next_odometry_utime_ += SecondsToUs(options_.odometry_period_s);
  }
  if (utime_ >= next_ground_truth_utime_) {
    for (int i = 0; i < num_robots(); ++i) {
      const SimRobotState& s = states_[i];
      out->ground_truth.emplace_back(
          i, sensors::GroundTruth{utime_, s.pose, s.twist.v_mps, s.twist.omega_radps, s.in_collision});
    }
    next_ground_truth_utime_ += SecondsToUs(options_.ground_truth_period_s);
  }
}

}  // namespace sonarfleet::sim
