#pragma once
// A reactive wandering behaviour on sonar alone (Braitenberg-style): cruise, slow down
// and turn away from close echoes, back up when the odometry says the robot is stuck.
// It is the demo's stand-in driver until the navigation stack (fleet-agent) exists.
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "core/kinematics/diff_drive.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::control {

struct WanderOptions {
  double cruise_v_mps = 0.22;     // slow enough to stop for what the cones see late (door jambs, desk legs)
  double turn_omega_radps = 1.2;
  double stop_distance_m = 0.45;   // front echo closer than this: turn in place
  // Guarded (Command's map_guarded: the map's obstacles near a converging estimate count in
  // the avoidance's stop law, as the navigator does), only the sonars within
  // front_half_angle_deg of straight ahead stop it and turn it in place at stop_distance_m;
  // the diagonals (45 deg) do so only under diagonal_stop_distance_m, and slow and steer it
  // like the others. Unguarded, every sonar within 50 deg stops it at stop_distance_m.
  // With the diagonals at stop_distance_m a robot in a 1 m aisle between desks (a diagonal
  // sees a desk 0.35-0.55 m off) kept turning on the spot and circled the aisle crossing it
  // started in for minutes (the demo's r3, 150 s inside 1 m). Unguarded the bolder rule drove
  // into desk-top corners no cone echoes from (NavigatorClosedLoop.
  // ExploresToLocalizeWithoutCollisions).
  double front_half_angle_deg = 20.0;
  double diagonal_stop_distance_m = 0.35;
  double slow_distance_m = 1.0;    // front echo closer than this: slow down
  double side_distance_m = 0.45;   // side echo closer than this: steer away
  double stuck_time_s = 1.5;       // commanded forward but no motion for this long
  double backup_time_s = 1.2;
  double wander_change_s = 2.0;    // how often the random curvature changes
  double wander_omega_radps = 0.3; // max random curvature
  // Heading hold (> 0, 1/s): instead of a random curvature, it steers back to a held
  // heading (odometry frame) at this gain, the heading taking a random step of up to
  // heading_jitter_rad every wander_change_s; after turning away from an obstacle or
  // backing up it holds the heading it then has. Straight legs, bouncing off what is in
  // the way, cover more ground than a random curvature (a robot exploring to localize
  // between desks circled in a 1 m square for minutes). Off by default: exploring to
  // localize with it (gain 1) converged more often in the office but was falsely localized
  // more often too (localize-eval --drive-on-estimate, 50 runs: 84 % / 6.6 % against
  // 80 % / 2.7 %; docs/exploring.md). 0: off.
  double heading_hold_gain = 0.0;
  double heading_jitter_rad = 0.35;
  // Wall following (> 0): after wandering this long (time spent in Command, s) it follows a
  // wall on a side drawn at random for wall_follow_s, keeping wall_distance_m between the
  // wall and its centre (from the side and diagonal sonars on that side, at
  // wall_gain_radps_per_m), turning away on the spot when the front sonar echoes closer than
  // stop_distance_m and toward the side when the wall ends: a wall leads round the room
  // and out through its door. Then it wanders again. A robot exploring to localize in a
  // small office wandered inside it for 40 m, and the offices along a corridor look alike
  // from inside. Off by default: exploring with it after 20 s converged more often in the
  // office (95 % against 85 %) but it rounds desk ends toward corners the cones do not see,
  // and hit one in NavigatorClosedLoop.ExploresToLocalizeWithoutCollisions (docs/exploring.md).
  // 0: never.
  double wall_follow_after_s = 0.0;
  double wall_follow_s = 40.0;
  double wall_distance_m = 0.45;
  double wall_gain_radps_per_m = 2.0;
};

class Wander {
 public:
  Wander(const WanderOptions& options, std::vector<robot::SonarMount> mounts, uint64_t seed);

  void OnSonar(const sensors::SonarScan& scan);
  void OnOdometry(const sensors::OdometryMeasurement& odometry);
  // The command for time `utime` (us); call at the control rate. map_guarded: the map's
  // obstacles guard the command (see WanderOptions::front_half_angle_deg).
  kinematics::Twist Command(int64_t utime, bool map_guarded = false);
  // The clock changed source (e.g. wall clock to a simulator's, far smaller): its timers
  // (a back-up, the stuck watch, the next random curvature) start afresh.
  void RestartClock();
  bool following_wall() const { return following_wall_; }
  int wall_side() const { return wall_side_; }  // +1: the wall on its left

 private:
  double Nearest(double min_angle_rad, double max_angle_rad) const;
  // Cruise speed, slowed linearly between slow_distance_m and stop_distance_m of the front echo.
  double CruiseSpeed(double front_m) const;
  kinematics::Twist FollowWall();

  WanderOptions options_;
  std::vector<robot::SonarMount> mounts_;
  double ring_m_ = 0.0;  // the farthest mount from the centre
  std::mt19937_64 rng_;
  std::map<int, double> range_m_;  // latest echo per sonar index (no echo = max range)
  geometry::Pose2 odom_;
  geometry::Pose2 progress_pose_;
  int64_t progress_utime_ = -1;
  int64_t backup_until_utime_ = -1;
  int64_t next_wander_utime_ = 0;
  double wander_omega_ = 0.0;
  int turn_direction_ = 0;  // latched while turning away from an obstacle
  // Wall following: command time (s), when the current mode began, the wall's side (+1 left).
  double clock_s_ = 0.0;
  int64_t last_command_utime_ = -1;
  double mode_start_s_ = 0.0;
  bool following_wall_ = false;
  int wall_side_ = 1;
  bool has_heading_ = false;
  double heading_ = 0.0;    // held heading, odometry frame (heading_hold_gain > 0)
  kinematics::Twist last_;
};

}  // namespace sonarfleet::control
