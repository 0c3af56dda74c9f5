#pragma once
// The physics of N differential-drive robots in one world: wheel slip, encoder
// quantization, velocity/acceleration limits, collisions, a command watchdog, sonar
// rings fired in groups and the reference robot's laser. Pure: time advances only
// through Step(), every random draw comes from the seed.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/kinematics/diff_drive.h"
#include "core/sensors/measurements.h"
#include "core/sensors/range_scene.h"
#include "sim/engine/world.h"

namespace sonarfleet::sim {

struct FleetSimulatorOptions {
  double physics_dt_s = 0.01;
  double odometry_period_s = 0.02;      // 50 Hz
  double ground_truth_period_s = 0.02;  // 50 Hz
  double watchdog_timeout_s = 0.5;      // stop a robot whose commands stop arriving
  uint64_t seed = 1;
  int64_t start_utime = 0;
};

struct SimEvent {
  enum class Type { kCollisionWall, kCollisionRobot, kWatchdogStop, kWatchdogResume };
  int64_t utime = 0;
  int robot = -1;
  Type type = Type::kCollisionWall;
  int other_robot = -1;
  geometry::Pose2 pose;
};

// Everything that became due during one Step(), tagged with the robot index.
struct StepOutput {
  std::vector<std::pair<int, sensors::OdometryMeasurement>> odometry;
  std::vector<std::pair<int, sensors::SonarScan>> sonar;
  std::vector<std::pair<int, sensors::LaserScan>> laser;
  std::vector<std::pair<int, sensors::GroundTruth>> ground_truth;
  std::vector<SimEvent> events;
  void Clear();
};

struct SimRobotState {
  geometry::Pose2 pose;           // true, map frame
  kinematics::Twist twist;        // true body velocity after limits
  kinematics::Twist command;      // last accepted command
  int64_t command_utime = -1;     // sim time it arrived; -1 never
  bool watchdog_stopped = true;   // no command yet counts as stopped
  bool in_collision = false;
  double wheel_angle_left_rad = 0.0;  // what the encoders measure
  double wheel_angle_right_rad = 0.0;
  int next_sonar_group = 0;
  int64_t next_sonar_utime = 0;
  int64_t next_laser_utime = 0;
  double distance_travelled_m = 0.0;
  int num_collisions = 0;
};

class FleetSimulator {
 public:
  FleetSimulator(World world, const FleetSimulatorOptions& options);

  // Sets the command of a robot (taken from the next Step on). Returns false (and
  // ignores it) when the numbers are not finite.
  bool SetCommand(int robot, const kinematics::Twist& command);
  void Step(StepOutput* out);

  int64_t utime() const { return utime_; }
  int64_t step_count() const { return step_count_; }
  int64_t dt_us() const { return dt_us_; }
  int num_robots() const { return static_cast<int>(world_.robots.size()); }
  const World& world() const { return world_; }
  const SimRobotState& state(int robot) const { return states_[robot]; }
  // What the sensors see (walls, glass, table tops, the robots as discs of index id).
  const sensors::RangeScene& scene() const { return scene_; }
  // Index of a robot id, -1 if there is none.
  int RobotIndex(const std::string& id) const;
  // Teleports a robot (tests, kidnapping experiments).
  void SetPose(int robot, const geometry::Pose2& pose);

 private:
  void MoveRobot(int i, StepOutput* out);
  void Sense(int i, StepOutput* out);
  // Distance from a point to the nearest solid surface: walls, glass and table edges.
  double WallClearance(const Eigen::Vector2d& p) const;
  int CollidingRobot(int i, const geometry::Pose2& pose) const;
  int CollidingRobotWithin(int i, const geometry::Pose2& pose, double margin_m) const;
  void UpdateDiscs();

  World world_;
  FleetSimulatorOptions options_;
  sensors::RangeScene scene_;
  std::vector<SimRobotState> states_;
  std::vector<kinematics::TickOdometry> odometry_;
  std::vector<std::mt19937_64> rngs_;  // one per robot: results don't depend on robot count order
  int64_t utime_ = 0;
  int64_t dt_us_ = 0;
  int64_t step_count_ = 0;
  int64_t next_odometry_utime_ = 0;
  int64_t next_ground_truth_utime_ = 0;
};

}  // namespace sonarfleet::sim
