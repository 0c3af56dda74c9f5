#pragma once
// The calibration manoeuvre: turns in place (every sonar sweeps every wall through its
// cone's edges; the baseline) and straight drives along the walls (the wheel radii),
// as a list of steps followed with feedback on a pose estimate (the laser SLAM's on the
// rig, the true pose in simulation).
#include <vector>

#include <Eigen/Core>

#include "core/geometry/pose2.h"
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::calibration {

struct ManoeuvreStep {
  enum class Kind { kTurn, kGoTo, kPause };
  Kind kind = Kind::kPause;
  double turn_rad = 0.0;                       // kTurn: signed total rotation
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // kGoTo: fixed frame of the pose estimate
  double duration_s = 0.0;                     // kPause
};

struct ManoeuvreOptions {
  double max_v_mps = 0.3;
  double turn_omega_radps = 0.8;
  double heading_gain = 2.5;              // omega = gain * heading error while driving
  double goal_tolerance_m = 0.03;
  double heading_tolerance_rad = 0.05;    // face the goal this well before driving
};

class CalibrationManoeuvre {
 public:
  CalibrationManoeuvre(std::vector<ManoeuvreStep> steps, const ManoeuvreOptions& options);
  // The command for the next dt_s given the current pose estimate; zero when done.
  kinematics::Twist Command(const geometry::Pose2& pose, double dt_s);
  bool done() const { return step_ >= steps_.size(); }
  size_t step() const { return step_; }
  size_t num_steps() const { return steps_.size(); }
  // Fraction of the steps done, 0..1.
  double progress() const;

 private:
  void Next();
  std::vector<ManoeuvreStep> steps_;
  ManoeuvreOptions options_;
  size_t step_ = 0;
  bool started_ = false;
  double turned_rad_ = 0.0;  // kTurn: rotation so far
  double last_theta_ = 0.0;
  double paused_s_ = 0.0;
  bool facing_ = false;      // kGoTo: turned towards the goal, driving now
};

// A plan for a rectangular room [min, max] (the free interior): two full turns each way
// at the centre, then along the walls `margin_m` from them, a full turn at every corner,
// and the same round the other way.
std::vector<ManoeuvreStep> RoomManoeuvre(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double margin_m);

}  // namespace sonarfleet::calibration
