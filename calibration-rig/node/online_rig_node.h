#pragma once
// The calibration rig's online mode (issue 3 items 4 and 7): an LCM node on the reference
// robot (or the simulator's, `fleet-sim`, lockstep or real time) that runs the laser SLAM
// front end incrementally on LASER_/ODOM_<id>, steers the robot on ITS OWN SLAM pose and
// records everything the offline calibration needs. It plans its own manoeuvre: it looks
// around (a full turn), finds the room's walls in its SLAM map (calibration::ProbeRoom),
// drives towards a side whose wall the laser has not seen yet and looks again, then drives
// calibration::RoomManoeuvre in the room it found. In survey mode it drives a covering route
// (navigation::CoverageRoute) over a given floor plan with the navigator instead, for the map,
// after a turn on the spot (navigation::LookAround).
// GROUND_TRUTH_<id> is only recorded (for scoring), never read.
#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/calibration_manoeuvre.h"
#include "core/calibration/line_extraction.h"
#include "core/calibration/room_finder.h"
#include "core/common/counters.h"
#include "core/geometry/pose2.h"
#include "core/geometry/stamped_pose.h"
#include "core/kinematics/diff_drive.h"
#include "core/navigation/coverage_route.h"
#include "core/navigation/look_around.h"
#include "core/navigation/navigator.h"
#include "core/robot/robot_model.h"
#include "core/slam/slam_front_end.h"

namespace sonarfleet::rig {

struct OnlineRigOptions {
  enum class Mode { kCalibrate, kSurvey };
  Mode mode = Mode::kCalibrate;
  std::string robot_id = "ref";
  geometry::Pose2 start;                // where the rig was put down (fixes the map frame)
  double wall_margin_m = 0.8;           // the manoeuvre keeps this far from the walls found
  double explore_step_m = 1.5;          // drive this far towards a side with no wall seen yet
  int max_explorations = 3;             // then refuse: the room is not closed
  double min_room_side_m = 0.6;         // the manoeuvre's rectangle (room minus margins) at least this
  double max_sim_s = 900.0;             // refuse when the drive takes longer (sim time)
  calibration::ManoeuvreOptions manoeuvre;
  calibration::RoomFinderOptions room;
  slam::SlamFrontEndOptions slam;       // CalibrationSlamOptions() by default (set by the command)
  // Survey: a turn on the spot at the start (navigation::LookAround), then the covering route
  // over the floor plan, each goal given up after goal_timeout_s.
  navigation::LookAroundOptions look_around;
  navigation::CoverageRouteOptions route;
  navigation::NavigatorOptions navigator;
  double goal_timeout_s = 90.0;
  double goal_tolerance_m = 0.4;
  uint64_t seed = 1;
};

class OnlineRigNode {
 public:
  enum class Phase { kWaiting, kLooking, kExploring, kManoeuvre, kSurvey, kDone, kFailed };

  // Subscribes to ODOM_, LASER_, SONAR_, GROUND_TRUTH_<id> and SIM_CLOCK; every message on
  // the robot's channels is written to `log` as received (nullptr: none). Without SIM_CLOCK
  // (a real robot) call Tick(utime) from the process loop.
  // Survey mode needs `floor_plan` (what the robot can bump into, in the map frame of --start).
  OnlineRigNode(lcm::LCM& lcm, const robot::RobotModel& model, const OnlineRigOptions& options, lcm::LogFile* log,
                const grid::OccupancyGrid* floor_plan = nullptr);

  // One control tick at `utime`: next command from the SLAM pose, published on DRIVE_<id>.
  void Tick(int64_t utime);

  Phase phase() const { return phase_; }
  bool finished() const { return phase_ == Phase::kDone || phase_ == Phase::kFailed; }
  const std::string& error() const { return error_; }
  // 0..1 over the whole drive (the looking counts as the first 5 %).
  double progress() const;
  // One line for the progress display.
  std::string ProgressLine() const;
  // The SLAM pose (map frame) at every scan, as it steered.
  const std::vector<geometry::StampedPose>& online_trajectory() const { return trajectory_; }
  const calibration::RoomBox& room() const { return room_; }
  double room_axis_rad() const { return axis_rad_; }
  int num_scans() const { return front_end_.num_scans(); }
  int num_degenerate() const { return front_end_.num_degenerate(); }
  int num_poor() const { return front_end_.num_poor(); }
  double sim_s() const { return last_tick_utime_ > first_tick_utime_ ? (last_tick_utime_ - first_tick_utime_) * 1e-6 : 0; }
  const Counters& rejected() const { return rejected_; }
  int goals() const { return route_ ? route_->num_goals() : 0; }
  int goals_reached() const { return goals_reached_; }
  int goals_failed() const { return goals_failed_; }

 private:
  void OnOdometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnLaser(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnRecordOnly(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnSonar(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnClock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Record(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void ProcessPendingScan(bool force);
  void Fail(const std::string& why);
  // The current pose estimate: the last SLAM pose moved by the odometry since its scan.
  geometry::Pose2 CurrentPose() const;
  // The pose in the room's frame (the map frame turned by axis_rad_).
  geometry::Pose2 InRoomFrame(const geometry::Pose2& map_pose) const;
  void StartLooking();
  void AfterLooking();
  void Publish(int64_t utime);
  // Survey: the next goal of the route the planner accepts; false when there is none left.
  bool NextSurveyGoal();
  void SurveyTick(int64_t utime, double dt);

  lcm::LCM& lcm_;
  robot::RobotModel model_;
  OnlineRigOptions options_;
  lcm::LogFile* log_;
  std::string drive_channel_;
  kinematics::TickOdometry odometry_;
  bool have_odometry_ = false;
  struct OdomSample {
    int64_t utime = 0;
    geometry::Pose2 pose;
  };
  OdomSample odom_previous_, odom_latest_;
  std::optional<sensors::LaserScan> pending_scan_;
  slam::SlamFrontEnd front_end_;
  geometry::Pose2 slam_pose_;      // at the last scan
  geometry::Pose2 slam_odometry_;  // the odometry at that scan
  bool have_slam_ = false;
  std::vector<geometry::StampedPose> trajectory_;
  std::vector<calibration::Line2> lines_;  // map frame, from the looking turns
  Phase phase_ = Phase::kWaiting;
  std::optional<calibration::CalibrationManoeuvre> manoeuvre_;
  int explorations_ = 0;
  double axis_rad_ = 0.0;
  bool have_axis_ = false;
  calibration::RoomBox room_;
  kinematics::Twist command_;
  kinematics::Twist measured_twist_;  // as the odometry reports it
  std::optional<navigation::Navigator> navigator_;
  std::optional<navigation::CoverageRoute> route_;
  std::optional<navigation::LookAround> look_;  // the survey's turn at the start, until done
  int goals_reached_ = 0, goals_failed_ = 0;
  int64_t goal_utime_ = 0;
  int64_t first_tick_utime_ = -1, last_tick_utime_ = -1;
  std::string error_;
  Counters rejected_;
};

const char* PhaseName(OnlineRigNode::Phase phase);

}  // namespace sonarfleet::rig
