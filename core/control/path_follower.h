#pragma once
// Path following by regulated pure pursuit (Macenski, Singh, Martin, Gines, "Regulated
// Pure Pursuit for Robot Path Tracking", Autonomous Robots 47, 2023; nav2's RPP
// controller): a lookahead distance that grows with speed, speed scaled down on tight
// curvature and near the goal, rotation in place while the lookahead point lies far off
// the heading. Every command goes through kinematics::LimitTwist, so it respects the
// robot's velocity and acceleration limits. Pure: pose, twist and time step are arguments.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/kinematics/diff_drive.h"
#include "core/kinematics/velocity_limits.h"

namespace sonarfleet::control {

struct PathFollowerOptions {
  double desired_v_mps = 0.4;  // cruise speed (clamped to the limits)
  // Lookahead L = clamp(|v| * lookahead_time_s, min, max) (RPP's velocity-scaled lookahead).
  double lookahead_time_s = 1.0;  // nav2 uses 1.5 s; 1.0 s swings less past the path at 0.4 m/s
  double min_lookahead_m = 0.3;
  double max_lookahead_m = 0.9;
  // Curvature regulation (RPP eq. for v_curv): on arcs of radius r below this the speed is
  // scaled by r / regulated_min_radius_m, but not below min_regulated_v_mps.
  double regulated_min_radius_m = 0.9;
  double min_regulated_v_mps = 0.1;
  // Approach regulation: within this distance of the goal the speed scales with the
  // distance, but not below min_approach_v_mps (so the goal is reached in finite time).
  double approach_distance_m = 0.6;
  double min_approach_v_mps = 0.05;
  // Rotate in place while the bearing of the lookahead point exceeds this.
  double rotate_in_place_angle_rad = M_PI / 4;
  double rotate_in_place_omega_radps = 1.0;
  double xy_goal_tolerance_m = 0.08;
  // Once within the xy tolerance, turn in place to the goal heading when this is set.
  std::optional<double> yaw_goal_tolerance_rad;
  double max_cross_track_error_m = 0.75;  // beyond this: kOffPath (the caller replans)
  // How far ahead along the path FollowResult::progress_point_map lies (for go-arounds).
  double progress_point_distance_m = 1.5;
  // The robot's projection onto the path is searched this far back and ahead of the
  // previous one, so a path that passes near itself does not make the projection jump.
  double projection_backtrack_m = 0.5;
  double projection_window_m = 2.0;
};

enum class FollowStatus {
  kNoPath,  // no path set: the command brakes to a stop
  kFollowing,
  kRotatingToGoalHeading,  // within the xy tolerance, turning to the goal heading
  kArrived,                // the command brakes to a stop
  kOffPath,                // cross-track error beyond the limit: replan (the command still steers back)
};

const char* ToString(FollowStatus status);

struct FollowResult {
  kinematics::Twist twist;  // within the limits, reachable from the current twist in dt
  FollowStatus status = FollowStatus::kNoPath;
  double distance_remaining_m = 0.0;  // along the path from the robot's projection to the goal
  double cross_track_error_m = 0.0;   // distance from the robot to its projection
  double distance_to_goal_m = 0.0;    // straight line
  Eigen::Vector2d lookahead_map = Eigen::Vector2d::Zero();       // the pursued point
  Eigen::Vector2d progress_point_map = Eigen::Vector2d::Zero();  // progress_point_distance_m ahead
  double curvature_1pm = 0.0;                                    // of the pursuit arc before speed regulation
};

class PathFollower {
 public:
  PathFollower(const PathFollowerOptions& options, const kinematics::MotionLimits& limits);

  // Replaces the path (map frame, e.g. from a planner; the last pose is the goal, its
  // heading used when yaw_goal_tolerance_rad is set). Returns false, and clears the path,
  // when it is empty or has a non-finite pose.
  bool SetPath(const std::vector<geometry::Pose2>& path_map);
  void Clear();
  bool has_path() const { return !path_.empty(); }
  const std::vector<geometry::Pose2>& path() const { return path_; }
  double path_length_m() const { return cumulative_m_.empty() ? 0.0 : cumulative_m_.back(); }

  // One control step from the robot's pose estimate (map frame) and its current twist
  // (e.g. odometry); dt_s is the control period the acceleration limits apply over.
  FollowResult Compute(const geometry::Pose2& pose_map, const kinematics::Twist& current, double dt_s);

  // The path point distance_ahead_m along the path past the last projection (clamped to
  // the ends). Requires a path.
  Eigen::Vector2d PointAlongPath(double distance_ahead_m) const;

 private:
  struct Projection {
    size_t segment = 0;
    double along_m = 0.0;  // arc length from the path start
    double distance_m = 0.0;
  };
  Projection Project(const Eigen::Vector2d& p, double from_m, double to_m) const;
  Eigen::Vector2d PointAt(double along_m) const;
  Eigen::Vector2d Lookahead(const Eigen::Vector2d& robot, const Projection& proj, double lookahead_m) const;

  PathFollowerOptions options_;
  kinematics::MotionLimits limits_;
  std::vector<geometry::Pose2> path_;
  std::vector<double> cumulative_m_;  // arc length at each path pose
  double progress_m_ = 0.0;           // last projection
  bool projected_ = false;
  bool xy_reached_ = false;
  bool arrived_ = false;
};

}  // namespace sonarfleet::control
