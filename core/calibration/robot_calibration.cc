#include "core/calibration/robot_calibration.h"

namespace sonarfleet::calibration {

bool RobotCalibrationResult::ok() const {
  if (!kinematics) return false;
  for (const SonarResult& s : sonars) {
    if (!s.calibration) return false;
  }
  return true;
}

RobotCalibrationResult CalibrateRobot(const robot::RobotModel& nominal, const std::vector<geometry::Pose2>& guesses,
                                      const CalibrationInput& input, const RobotCalibrationOptions& options) {
  RobotCalibrationResult out;
  auto k = CalibrateKinematics(input.reference, input.encoders, nominal.kinematics, options.kinematics);
  if (k.ok()) {
    out.kinematics = *k;
  } else {
    out.kinematics_error = k.error();
  }
  const kinematics::DiffDriveParams params = out.kinematics ? out.kinematics->params : nominal.kinematics;
  const std::vector<TimedPose> odometry = IntegrateEncoders(input.encoders, params);
  const SonarDataset data = BuildSonarObservations(input.scans, input.sonar, input.reference, odometry,
                                                   options.observations);
  out.num_scans = data.num_scans;
  out.num_scans_with_lines = data.num_scans_with_lines;
  out.num_walls = static_cast<int>(data.walls.size());
  out.walls = data.walls;
  out.num_sonar_readings = data.num_readings;
  out.num_observations = static_cast<int>(data.observations.size());

  SonarCalibrationOptions so = options.sonar;
  so.half_angle_rad = nominal.sonar.model.half_angle_rad;
  so.critical_angle_rad = nominal.sonar.model.critical_angle_rad;
  so.range_noise_std_m = nominal.sonar.model.range_noise_std_m;
  so.range_noise_std_per_m = nominal.sonar.model.range_noise_std_per_m;
  for (size_t i = 0; i < nominal.sonar.mounts.size(); ++i) {
    SonarResult r;
    r.index = nominal.sonar.mounts[i].index;
    r.guess = i < guesses.size() ? guesses[i] : nominal.sonar.mounts[i].pose;
    auto c = CalibrateSonar(r.index, data.observations, r.guess, so);
    if (c.ok()) {
      r.calibration = *c;
    } else {
      r.error = c.error();
    }
    out.sonars.push_back(r);
  }
  return out;
}

robot::RobotModel ApplyCalibration(const robot::RobotModel& nominal, const RobotCalibrationResult& result) {
  robot::RobotModel m = nominal;
  if (result.kinematics) m.kinematics = result.kinematics->params;
  for (const SonarResult& s : result.sonars) {
    if (!s.calibration) continue;
    for (robot::SonarMount& mount : m.sonar.mounts) {
      if (mount.index == s.index) mount.pose = s.calibration->pose;
    }
  }
  return m;
}

}  // namespace sonarfleet::calibration
