#pragma once
// The reference trajectory the calibrations need, from the laser SLAM front end: one pose
// per laser scan, with the raw odometry (nominal kinematics) interpolated at the scan's
// time as the prior, then refined on the room's walls (calibration::RefineTrajectoryOnWalls).
// This is what `calibration-rig slam --trajectory` writes, in memory.
#include <string>
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/calibration/wall_refinement.h"
#include "core/common/result.h"
#include "core/slam/loop_closer.h"
#include "core/slam/slam_front_end.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::rig {

// The front end's options for the calibration run: 10 Hz scans with odometry good to a
// millimetre per step, in a room whose walls the 4 m laser sees to its range limit.
// Endpoints on never-observed map are left out and the odometry prior is 100x firmer than
// Hector's: with the defaults the front end lost 1.2 m in the first 6 s (docs/calibration.md).
slam::SlamFrontEndOptions CalibrationSlamOptions();

// The front end's options for a survey driven on CALIBRATED wheels (`slam --rig
// --calibration`): the calibration run's, with the odometry prior 10x firmer in translation
// (20000) and 1000x in rotation (20000). Calibrated wheels measure the distance driven and
// the turn to about 0.1 %, better than the grid matcher does in a long corridor or a big
// room: with the weak prior it shortened the office survey by 0.66 % (0.14 m RMSE over
// 1.5 km), and a prior firm in translation only let the heading slip 1-3 deg entering rooms
// (1 of 3 seeds). With these the survey is good to 6 mm after a rigid alignment (docs/slam.md,
// "The rig's survey on calibrated wheels"). Not for the calibration run: its nominal wheels are 5 %
// off, and a firm prior would pull the reference towards the very error it measures.
slam::SlamFrontEndOptions SurveySlamOptions();

// The back end's options for the rig's runs: stricter than the defaults (score 0.7 not 0.6,
// search radius 1.5 m not 3, window 1 m not 1.5, loop sigma 0.1 m not 0.05). The rig's 4 m
// laser sees little of the office at once, so a wide search finds look-alike desks and
// corridors, and its 10 Hz odometry keeps the drift small: on the office survey these
// gave a position RMSE of 0.181 m where the defaults gave 0.228 m (docs/loop-closure.md).
slam::LoopCloserOptions RigLoopCloserOptions();

struct SlamReferenceOptions {
  slam::SlamFrontEndOptions slam = CalibrationSlamOptions();
  // The grid matcher comes out 0.3-0.7 % too large on the 5 cm grid in the calibration
  // room; the refinement on the walls brings that under 0.2 %. It assumes the room's few
  // straight walls: on the office survey it made the trajectory worse (SurveySlamReferenceOptions).
  bool refine_on_walls = true;
  // Keep only the rigid part of the refinement: the SLAM trajectory moved as a whole onto the
  // refined one (least squares, AlignPositions), not bent. On calibrated wheels the SLAM's
  // shape is right (6 mm after a rigid alignment on the office survey) but it sits 2-4 cm off
  // where the grid's cell centres pulled its first scans; the refinement on the walls places
  // it without that bias but bends a 1.5 km survey by 2 cm (SurveySlamReferenceOptions).
  bool walls_rigid_only = false;
  calibration::WallRefinementOptions walls;
  // The pose graph back end (core/slam/loop_closer.h) between the front end and the wall
  // refinement: the trajectory is the optimised one (`calibration-rig slam --rig
  // --loop-closure`). Off for the rig: on the office survey it made the map worse (F1 0.46 ->
  // 0.40, docs/loop-closure.md) and the rig's chain slower.
  bool loop_closure = false;
  slam::LoopCloserOptions loop = RigLoopCloserOptions();
};

// The survey's: SurveySlamOptions, placed by the rigid part of the wall refinement
// (walls_rigid_only). Office survey position RMSE: 0.036 m unrefined, 0.030 m refined, 0.022 m
// rigidly placed; classroom 0.035 / 0.014 / 0.008 m (docs/slam.md).
SlamReferenceOptions SurveySlamReferenceOptions();

struct SlamReferenceStats {
  int scans = 0, degenerate = 0, poor = 0, failed = 0;
  calibration::WallRefinementStats walls;
  slam::LoopCloserStats loop;  // zeros without loop closure
  // Where the first scan was taken, in the returned trajectory's frame: the pose to put on a
  // known start. The first pose itself, except with walls_rigid_only, where it is the first
  // scan as the refinement placed it against the walls (the trajectory moved as a whole does
  // not move relative to its own first pose).
  geometry::Pose2 first_scan_pose;
};

// `odometry` in time order; scans before the first odometry sample are skipped. To put the
// result on a known start pose, map it with start * stats->first_scan_pose^-1.
std::vector<geometry::StampedPose> SlamReference(const std::vector<sensors::LaserScan>& scans,
                                                  const std::vector<sensors::OdometryMeasurement>& odometry,
                                                  const SlamReferenceOptions& options, SlamReferenceStats* stats);

}  // namespace sonarfleet::rig

namespace sonarfleet::rig {

// `calibration-rig slam --rig`: the reference robot's own LCM log (LASER_, ODOM_<id>):
// the encoder ticks dead reckoned with `kinematics` (the calibrated ones, once there are
// some) as the prior, then SlamReference. The trajectory is put in the map frame by
// `start`, the rig's pose at its first scan (the building's frame: the rig starts at a
// known spot). Fails when the log cannot be read or has no odometry or laser scans.
struct RigSlamResult {
  std::vector<geometry::StampedPose> trajectory;
  SlamReferenceStats stats;
  int64_t rejected_messages = 0;
};
Result<RigSlamResult> SlamReferenceFromLog(const std::string& log_path, const std::string& robot_id,
                                           const kinematics::DiffDriveParams& kinematics,
                                           const SlamReferenceOptions& options, const geometry::Pose2& start);

}  // namespace sonarfleet::rig
