#pragma once
// The whole calibration of one robot from recorded data: wheel kinematics against the
// reference trajectory first, then every sonar against the laser lines, with the
// calibrated odometry bridging the few ms between a scan and a sonar reading. The
// reference trajectory is an input (the laser SLAM's, or in simulation the ground truth
// plus scan-matching noise), so the caller decides where it comes from.
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/calibration/kinematic_calibration.h"
#include "core/calibration/sonar_extrinsic_calibration.h"
#include "core/calibration/sonar_observations.h"
#include "core/io/calibration_io.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::calibration {

struct CalibrationInput {
  std::vector<geometry::StampedPose> reference;     // base poses in a fixed frame, time order
  std::vector<EncoderSample> encoders;  // time order
  std::vector<sensors::LaserScan> scans;
  std::vector<sensors::SonarScan> sonar;
};

struct RobotCalibrationOptions {
  KinematicCalibrationOptions kinematics;
  SonarObservationOptions observations;
  // Cone, critical angle and range noise are taken from the robot model; the rest from here.
  SonarCalibrationOptions sonar;
};

struct SonarResult {
  int index = 0;
  geometry::Pose2 guess;
  std::optional<SonarCalibration> calibration;
  std::string error;  // why there is none
};

struct RobotCalibrationResult {
  std::optional<KinematicCalibration> kinematics;
  std::string kinematics_error;  // why there is none (the sonars then use the nominal odometry)
  std::vector<SonarResult> sonars;  // in the model's mount order
  // Data statistics of the sonar step.
  int num_scans = 0;
  int num_scans_with_lines = 0;
  int num_walls = 0;
  std::vector<Line2> walls;  // the wall map, in the frame of the first reference pose
  int num_sonar_readings = 0;
  int num_observations = 0;
  double cpu_kinematics_s = 0.0;  // filled by callers that time the steps
  bool ok() const;
};

// `guesses`: one coarse pose per mount of `nominal` (base frame), in mount order; empty
// means the nominal mounts. Every sonar is tried even when others fail.
RobotCalibrationResult CalibrateRobot(const robot::RobotModel& nominal, const std::vector<geometry::Pose2>& guesses,
                                      const CalibrationInput& input, const RobotCalibrationOptions& options);

// What is persisted (core/io/calibration_io.h): the kinematics when they were
// calibrated and every sonar that was.
io::RobotCalibrationRecord ToRecord(const RobotCalibrationResult& result, const std::string& robot_id,
                                    const std::string& model, int64_t calibrated_utime,
                                    const std::string& description);

}  // namespace sonarfleet::calibration
