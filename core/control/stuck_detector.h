#pragma once
// Detects a robot that is told to move but does not: the commanded twist asks for motion
// while the odometry shows neither translation nor rotation beyond small thresholds for
// a while (e.g. pushed against a wall or a chair leg the sonars miss). It offers a
// recovery hint: back up (against the direction it was pushing), then rotate.
// Wheel odometry cannot see wheels that spin on the spot; on a real robot that case
// needs a second witness (sonar ranges that do not change, the localization).
#include <cstdint>

#include "core/geometry/pose2.h"
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::control {

struct StuckDetectorOptions {
  double window_s = 2.0;            // commanded motion without progress for this long -> stuck
  double min_translation_m = 0.05;  // progress: moved at least this far...
  double min_rotation_rad = 0.15;   // ...or turned at least this much
  // A command below both of these does not ask for motion (and restarts the window).
  double min_command_v_mps = 0.03;
  double min_command_omega_radps = 0.15;
  // Recovery hint.
  double backup_distance_m = 0.15;
  double backup_v_mps = 0.1;
  double rotate_angle_rad = M_PI / 3;
  double rotate_omega_radps = 1.0;
};

// Back up, then rotate in place; the caller should still pass these commands through the
// sonar avoidance (the rear sonars guard the backing up).
struct RecoveryHint {
  kinematics::Twist backup;
  double backup_duration_s = 0.0;
  kinematics::Twist rotate;
  double rotate_duration_s = 0.0;
  double duration_s() const { return backup_duration_s + rotate_duration_s; }
  // The command elapsed_s into the recovery; zero after it.
  kinematics::Twist CommandAt(double elapsed_s) const;
};

class StuckDetector {
 public:
  explicit StuckDetector(const StuckDetectorOptions& options) : options_(options) {}

  // Feeds the command in force at utime and the odometry pose (any fixed frame, e.g.
  // dead reckoning). Returns stuck().
  bool Update(int64_t utime, const kinematics::Twist& commanded, const geometry::Pose2& odom_pose);
  bool stuck() const { return stuck_; }
  // Seconds of commanded motion without progress so far.
  double seconds_without_progress() const { return no_progress_s_; }
  // Backs up against the direction of the last commanded motion and turns the way it
  // was turning (counter-clockwise if it was not).
  RecoveryHint Hint() const;
  void Reset();

 private:
  StuckDetectorOptions options_;
  bool has_reference_ = false;
  geometry::Pose2 reference_;  // pose where progress was last seen
  int64_t reference_utime_ = 0;
  double no_progress_s_ = 0.0;
  bool stuck_ = false;
  kinematics::Twist last_moving_command_;
};

}  // namespace sonarfleet::control
