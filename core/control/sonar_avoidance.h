#pragma once
// Reactive sonar obstacle avoidance for what the map does not show (people, chairs,
// other robots). It sits between the path follower and the wheels:
//  - the latest readings of each sonar (two by default, so one dropout does not erase an
//    obstacle) become obstacle points in the base frame: the echo's range on the cone's
//    axis and, by default, on both cone edges, since the echo may come from anywhere in
//    the cone; no echo = free up to max range, too close = an obstacle at min range;
//    readings older than a timeout are dropped;
//  - the circular footprint (radius + margin) is swept along the commanded arc and the
//    speed is capped so the robot can stop before the first echo in that swept path,
//    v <= -a tau + sqrt((a tau)^2 + 2 a (d - d_stop)) (travel during the latency tau plus
//    braking at a fraction a of the acceleration limit), and is zero within d_stop;
//  - when the commanded arc stays obstructed for blocked_time_s it reports `blocked` (the
//    caller may replan around ObstaclePointsInMap()) and, when enabled, goes around: a
//    small dynamic-window sampling of arcs (Fox, Burgard, Thrun, "The dynamic window
//    approach to collision avoidance", IEEE RAM 1997) scored on progress toward a goal
//    point, heading, clearance and speed, admissible only if the robot can stop on them
//    and they keep a minimum clearance, plus turning on the spot. It remembers the echoes
//    that blocked it (they may fall between the cones as the robot turns), keeps clear of
//    the map's obstacles when given them, hands back to the desired command once its way
//    is clear, and gives up (stopped, still blocked) after a while.
// Sonar sees little: 8 cones of 30 deg leave 15 deg gaps, and surfaces inclined beyond the
// critical angle return nothing, so the go-around is a local manoeuvre that can pick the
// side that turns out narrow; a blocked report is the caller's cue to replan.
// Pure: readings, twists and time are arguments.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "core/control/known_obstacles.h"
#include "core/geometry/pose2.h"
#include "core/kinematics/diff_drive.h"
#include "core/kinematics/velocity_limits.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::control {

struct SonarAvoidanceOptions {
  double safety_margin_m = 0.05;  // added to the footprint radius in the swept-path check
  double stop_distance_m = 0.10;  // free travel below which the robot stops
  // The stop law brakes at this fraction of max_accel_mps2; the rest absorbs slip, range
  // noise and the control quantization.
  double braking_fraction = 0.5;
  double latency_s = 0.1;           // sonar period (50 ms) + control period (50 ms)
  double min_creep_v_mps = 0.02;    // an allowed speed below this counts as "stop"
  double horizon_s = 1.2;           // swept path length = max_v * horizon_s
  double sample_step_m = 0.01;      // along the swept path
  double reading_timeout_s = 0.15;  // readings older than this are dropped (3 periods at 20 Hz)
  int readings_per_sonar = 2;       // the latest N readings of each sonar count: one dropout
                                    // does not erase an obstacle
  int points_per_cone = 3;          // 1: on the axis only; 3: axis and both edges
  double blocked_time_s = 1.0;      // obstructed this long -> blocked (and go around)
  bool go_around = true;
  // Go-around candidates: go_around_num_v speeds up to go_around_max_v_mps times
  // go_around_num_omega turn rates across [-max_omega, max_omega].
  double go_around_max_v_mps = 0.25;
  int go_around_num_v = 3;
  int go_around_num_omega = 11;
  // A go-around arc keeps at least this much between the bare footprint and every echo
  // over the horizon, or the current clearance when that is already less.
  double go_around_min_clearance_m = 0.10;
  // Arcs are judged over the horizon but no further than this much turning: a tight arc
  // would otherwise circle back within the horizon, which the robot never drives (it
  // chooses again every period).
  double go_around_max_turn_rad = M_PI / 2;
  // Turning on the spot is a candidate too (facing an obstacle, every forward arc comes
  // nearer to it). Its direction is kept for the whole go-around, so the robot does not
  // swing back and forth, and after a full turn without finding a way it stops.
  double go_around_rotate_omega_radps = 1.0;
  double go_around_max_rotation_rad = 2.0 * M_PI;
  // A go-around that has not got the robot past within this long gives up: it stops and
  // stays blocked (the caller replans) until the way is clear again.
  double go_around_max_s = 15.0;
  double clearance_cap_m = 0.4;   // clearance beyond this scores no better
  double weight_progress = 1.0;   // toward the goal point, per max travel in the horizon
  double weight_heading = 0.3;    // final heading toward the goal point
  double weight_clearance = 0.6;  // smallest clearance along the arc
  double weight_speed = 0.1;
  // Going around ends when the desired arc (unless it is a turn on the spot) and the
  // straight lines toward the carrot and the goal point are clear this far (or up to them).
  double resume_clear_m = 0.8;
  // A turn on the spot is judged by how far the way ahead is clear after it, up to this.
  double go_around_open_check_m = 1.5;
  // When a go-around starts, the echoes within this distance are remembered for it, from
  // the sonars whose latest readings agree within go_around_confirm_m (the robot has been
  // standing still for blocked_time_s, so a one-off outlier does not agree and is left out).
  double go_around_memory_radius_m = 1.2;
  double go_around_confirm_m = 0.05;
  // Echo trail (AvoidanceRequest::remember_echoes, with a pose): every echo is remembered in the fixed frame
  // for echo_trail_s while within echo_trail_radius_m, and counts in every check. A thin
  // obstacle (a desk leg) seen ahead falls into the 15 deg gap between cones as the robot
  // closes in, and used to be forgotten just before contact. A remembered point is
  // dropped when a sonar whose cone holds it now echoes
  // more than echo_trail_clear_m beyond it: what moved away stops blocking. 0 s: off.
  // The echo_trail_s count only while the robot moves (its pose changes): a robot held in
  // front of a desk corner that only one sonar saw, in passing, used to forget the corner
  // while it stood there and then drive into it.
  double echo_trail_s = 2.0;
  double echo_trail_radius_m = 1.2;
  double echo_trail_clear_m = 0.10;
};

// What the avoidance filters; points in the base frame.
struct AvoidanceRequest {
  kinematics::Twist desired;  // e.g. the path follower's command
  kinematics::Twist current;  // the robot's twist (odometry)
  // The point the desired command steers for (the follower's lookahead point): a
  // go-around ends once the way there, and to goal_base, is clear.
  Eigen::Vector2d carrot_base = Eigen::Vector2d::Zero();
  // The point a go-around heads for (e.g. the follower's progress point, further along).
  Eigen::Vector2d goal_base = Eigen::Vector2d::Zero();
  // The robot's pose in any fixed frame (odometry or map). With it a go-around remembers
  // the echoes that blocked the robot, so an obstacle that falls between the cones (15 deg
  // gaps, and the critical angle narrows what a cone sees) while the robot turns is not
  // forgotten.
  std::optional<geometry::Pose2> pose;
  // Obstacles the map knows near the robot (base frame, e.g. MapObstaclesNear()): a
  // go-around keeps clear of them too (furniture legs and other thin things the sonars miss).
  std::vector<Eigen::Vector2d> map_points_base;
  // Obstacles known other than by the sonars, counted like echoes in every check, the stop
  // law included (base frame): other robots where they say they are (RobotOutlineNear();
  // sonar may not hear a round body off its axis), and while exploring the map's obstacles
  // near a converging estimate (a desk corner in the gap between two cones).
  std::vector<Eigen::Vector2d> known_points_base;
  // Keep the echo trail (see SonarAvoidanceOptions::echo_trail_s; needs `pose`): for
  // driving without a map (exploring, backing out); a path follower has the map's
  // inflated obstacles instead, and the trail of what it passes would only slow it.
  bool remember_echoes = false;
};

enum class AvoidanceState {
  kClear,        // the desired command passes unchanged
  kSlowing,      // scaled down (same arc) to be able to stop before an echo
  kStopped,      // an echo within the stop distance on the desired arc (or nothing admissible)
  kGoingAround,  // driving a go-around arc instead of the desired command
};

const char* ToString(AvoidanceState state);

struct AvoidanceResult {
  kinematics::Twist twist;  // within the limits, reachable from the current twist in dt
  AvoidanceState state = AvoidanceState::kClear;
  bool blocked = false;               // the desired arc has been obstructed for blocked_time_s
  double free_distance_m = HUGE_VAL;  // along the desired arc before contact; HUGE_VAL: none in the horizon
  int num_obstacle_points = 0;
};

class SonarAvoidance {
 public:
  // Takes the footprint radius, limits, sonar mounts and range limits from the model.
  SonarAvoidance(const SonarAvoidanceOptions& options, const robot::RobotModel& model);

  // Stores the readings (a scan may hold any subset of the sonars). Unknown indices are
  // counted in num_rejected_readings() and ignored.
  void OnSonar(const sensors::SonarScan& scan);

  // Obstacle points from the readings fresh at utime, base frame.
  std::vector<Eigen::Vector2d> ObstaclePoints(int64_t utime) const;
  // The same in the map frame, for a replanner.
  std::vector<Eigen::Vector2d> ObstaclePointsInMap(const geometry::Pose2& pose_map, int64_t utime) const;

  // Arc length the robot can travel along the arc of `twist` (direction of its v; a pure
  // rotation never moves the circular footprint) before the footprint plus margin
  // touches a point while approaching it; HUGE_VAL when nothing within length_m.
  double FreeDistance(const std::vector<Eigen::Vector2d>& points_base, const kinematics::Twist& twist,
                      double length_m) const;
  // The highest speed from which the robot can stop before free_distance_m (the stop law above).
  double AllowedSpeed(double free_distance_m) const;

  // Filters the desired command at utime; dt_s is the control period.
  AvoidanceResult Filter(int64_t utime, const AvoidanceRequest& request, double dt_s);
  // The same with one point as both carrot and goal point (a go-around then ends only
  // when the way to that point is clear; pass the follower's lookahead as the carrot
  // through the request form when there is one).
  AvoidanceResult Filter(int64_t utime, const kinematics::Twist& desired, const kinematics::Twist& current,
                         const Eigen::Vector2d& goal_base, double dt_s) {
    return Filter(utime, AvoidanceRequest{desired, current, goal_base, goal_base, std::nullopt, {}, {}, false}, dt_s);
  }

  void Reset();
  int num_rejected_readings() const { return num_rejected_; }

 private:
  struct Reading {
    double range_m = 0.0;
    sensors::SonarStatus status = sensors::SonarStatus::kNoEcho;
    int64_t fired_utime = 0;
  };
  // Free distance and smallest clearance (to the bare footprint) along an arc of
  // curvature kappa (1/m) in direction `sign`, clearance over the first travel_m.
  void SweepArc(const std::vector<Eigen::Vector2d>& points, double kappa, int sign, double length_m,
                double travel_m, double* free_m, double* clearance_m) const;
  bool BestGoAround(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& goal_base,
                    kinematics::Twist* best) const;
  void EndGoAround();
  void ClearTrail();
  // Obstacle points, as ObstaclePoints(), when `confirmed` only from sonars whose fresh
  // readings (at least two) all agree within go_around_confirm_m.
  std::vector<Eigen::Vector2d> Points(int64_t utime, bool confirmed) const;
  // The reading's range, min range for kTooClose.
  double RangeOf(const Reading& r) const;
  // An echo at range_m as points_per_cone points across the cone (axis and edges), in the
  // frame `mount` is given in.
  std::vector<Eigen::Vector2d> ConePoints(const geometry::Pose2& mount, double range_m) const;
  // Adds the echoes fired since the last call to the trail and drops the expired, distant
  // and cleared ones (see echo_trail_s).
  void UpdateTrail(int64_t utime, const geometry::Pose2& pose);
  // The trail in the base frame of `pose`.
  std::vector<Eigen::Vector2d> TrailPoints(const geometry::Pose2& pose) const;
  // Fresh points plus the go-around's remembered ones and the map's, in the base frame.
  std::vector<Eigen::Vector2d> WithMemory(const std::vector<Eigen::Vector2d>& points,
                                          const AvoidanceRequest& request) const;
  // True when the straight line toward `target` is clear for min(|target|, length_m).
  bool ChordClear(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& target,
                  double length_m) const;
  bool ResumeOk(const std::vector<Eigen::Vector2d>& points, const AvoidanceRequest& request) const;

  SonarAvoidanceOptions options_;
  double radius_m_;
  kinematics::MotionLimits limits_;
  double min_range_m_;
  double half_angle_rad_;
  std::map<int, geometry::Pose2> mounts_;         // by sonar index
  std::map<int, std::vector<Reading>> readings_;  // newest last
  int64_t obstructed_since_utime_ = -1;
  bool going_around_ = false;
  int64_t go_around_start_utime_ = 0;
  int turn_sign_ = 0;                    // committed turn direction of this go-around, 0: none yet
  double rotated_in_place_rad_ = 0.0;    // turning on the spot in this go-around
  std::vector<Eigen::Vector2d> memory_;  // the echoes that blocked this go-around, fixed frame
  struct TrailPoint {
    Eigen::Vector2d fixed;  // fixed frame
    int64_t moving_us = 0;  // trail_moving_us_ when it was added
  };
  std::vector<TrailPoint> trail_;
  // Time spent moving while the trail was kept (us), and the pose and time of the last update.
  int64_t trail_moving_us_ = 0;
  std::optional<geometry::Pose2> trail_pose_;
  int64_t trail_utime_ = 0;
  std::map<int, int64_t> trail_fired_utime_;  // newest reading already in the trail, by sonar index
  int num_rejected_ = 0;
};

}  // namespace sonarfleet::control
