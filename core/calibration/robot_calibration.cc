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
  const std::vector<geometry::StampedPose> odometry = IntegrateEncoders(input.encoders, params);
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

io::RobotCalibrationRecord ToRecord(const RobotCalibrationResult& result, const std::string& robot_id,
                                    const std::string& model, int64_t calibrated_utime,
                                    const std::string& description) {
  io::RobotCalibrationRecord r;
  r.robot_id = robot_id;
  r.model = model;
  r.calibrated_utime = calibrated_utime;
  r.description = description;
  if (result.kinematics) {
    const KinematicCalibration& k = *result.kinematics;
    io::KinematicsCalibrationRecord kr;
    kr.wheel_radius_left_m = k.params.wheel_radius_left_m;
    kr.wheel_radius_right_m = k.params.wheel_radius_right_m;
    kr.baseline_m = k.params.baseline_m;
    kr.std_wheel_radius_left_m = k.std_wheel_radius_left_m;
    kr.std_wheel_radius_right_m = k.std_wheel_radius_right_m;
    kr.std_baseline_m = k.std_baseline_m;
    kr.covariance = k.covariance;
    kr.residual_rms_m = k.residual_rms_m;
    r.kinematics = kr;
  }
  for (const SonarResult& s : result.sonars) {
    if (!s.calibration) continue;
    const SonarCalibration& c = *s.calibration;
    r.sonars.push_back({s.index, c.pose, c.std_x_m, c.std_y_m, c.std_theta_rad, c.num_inliers, c.rms_error_m});
  }
  return r;
}

}  // namespace sonarfleet::calibration
