#include "core/bridge/calibration_conversions.h"

#include <cmath>
#include <cstring>
#include <set>

#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::bridge {

calibration_t ToLcm(const io::RobotCalibrationRecord& c, int64_t utime) {
  calibration_t m;
  m.utime = utime;
  m.auth.key_id = auth_t::KEY_UNSIGNED;
  m.auth.seq = 0;
  m.auth.utime = 0;
  std::memset(m.auth.hmac, 0, sizeof(m.auth.hmac));
  m.robot_id = c.robot_id;
  m.model = c.model;
  const io::KinematicsCalibrationRecord k = c.kinematics.value_or(io::KinematicsCalibrationRecord{});
  m.wheel_radius_left_m = k.wheel_radius_left_m;
  m.wheel_radius_right_m = k.wheel_radius_right_m;
  m.baseline_m = k.baseline_m;
  m.std_wheel_radius_left_m = k.std_wheel_radius_left_m;
  m.std_wheel_radius_right_m = k.std_wheel_radius_right_m;
  m.std_baseline_m = k.std_baseline_m;
  for (int i = 0; i < 9; ++i) m.covariance[i] = k.covariance(i / 3, i % 3);
  m.calibrated_utime = c.calibrated_utime;
  m.residual_rms_m = k.residual_rms_m;
  m.description = c.description;
  m.num_sonars = static_cast<int32_t>(c.sonars.size());
  for (const io::SonarCalibrationRecord& s : c.sonars) {
    sonar_extrinsic_t e;
    e.index = s.index;
    e.pose = ToLcm(s.pose);
    e.std_x_m = s.std_x_m;
    e.std_y_m = s.std_y_m;
    e.std_theta_rad = s.std_theta_rad;
    e.range_scale = 1.0;
    e.range_offset_m = 0.0;
    e.num_measurements = s.num_measurements;
    e.rms_error_m = s.rms_error_m;
    m.sonars.push_back(e);
  }
  return m;
}

Result<io::RobotCalibrationRecord> FromLcm(const calibration_t& m) {
  using R = Result<io::RobotCalibrationRecord>;
  io::RobotCalibrationRecord c;
  c.robot_id = m.robot_id;
  c.model = m.model;
  c.calibrated_utime = m.calibrated_utime;
  c.description = m.description;
  if (m.robot_id.empty()) return R::Failure("calibration_t.robot_id: empty");
  const double sizes[3] = {m.wheel_radius_left_m, m.wheel_radius_right_m, m.baseline_m};
  const bool none = sizes[0] == 0.0 && sizes[1] == 0.0 && sizes[2] == 0.0;
  if (!none) {
    const char* names[3] = {"wheel_radius_left_m", "wheel_radius_right_m", "baseline_m"};
    for (int i = 0; i < 3; ++i) {
      if (!(std::isfinite(sizes[i]) && sizes[i] > 0.0)) {
        return R::Failure(std::string("calibration_t.") + names[i] + ": must be positive and finite");
      }
    }
    io::KinematicsCalibrationRecord k;
    k.wheel_radius_left_m = m.wheel_radius_left_m;
    k.wheel_radius_right_m = m.wheel_radius_right_m;
    k.baseline_m = m.baseline_m;
    k.std_wheel_radius_left_m = m.std_wheel_radius_left_m;
    k.std_wheel_radius_right_m = m.std_wheel_radius_right_m;
    k.std_baseline_m = m.std_baseline_m;
    k.residual_rms_m = m.residual_rms_m;
    for (int i = 0; i < 9; ++i) k.covariance(i / 3, i % 3) = m.covariance[i];
    if (!k.covariance.allFinite() || !std::isfinite(k.std_wheel_radius_left_m) ||
        !std::isfinite(k.std_wheel_radius_right_m) || !std::isfinite(k.std_baseline_m) ||
        !std::isfinite(k.residual_rms_m)) {
      return R::Failure("calibration_t: non-finite kinematic uncertainty");
    }
    c.kinematics = k;
  }
  if (m.num_sonars < 0 || m.num_sonars > calibration_t::MAX_NUM_SONARS ||
      static_cast<size_t>(m.num_sonars) != m.sonars.size()) {
    return R::Failure("calibration_t.num_sonars: " + std::to_string(m.num_sonars) + " does not match the " +
                      std::to_string(m.sonars.size()) + " sonars (max " +
                      std::to_string(calibration_t::MAX_NUM_SONARS) + ")");
  }
  std::set<int> seen;
  for (size_t i = 0; i < m.sonars.size(); ++i) {
    const sonar_extrinsic_t& e = m.sonars[i];
    const std::string where = "calibration_t.sonars[" + std::to_string(i) + "]";
    if (!seen.insert(e.index).second) return R::Failure(where + ".index: duplicate " + std::to_string(e.index));
    io::SonarCalibrationRecord s;
    s.index = e.index;
    s.pose = FromLcm(e.pose);
    s.std_x_m = e.std_x_m;
    s.std_y_m = e.std_y_m;
    s.std_theta_rad = e.std_theta_rad;
    s.num_measurements = e.num_measurements;
    s.rms_error_m = e.rms_error_m;
    if (!s.pose.IsFinite() || !std::isfinite(s.std_x_m) || !std::isfinite(s.std_y_m) ||
        !std::isfinite(s.std_theta_rad) || !std::isfinite(s.rms_error_m)) {
      return R::Failure(where + ": non-finite pose or uncertainty");
    }
    s.pose.theta = geometry::NormalizeAngle(s.pose.theta);
    if (e.range_scale != 1.0 || e.range_offset_m != 0.0) {
      return R::Failure(where + ": a range correction (scale " + std::to_string(e.range_scale) + ", offset " +
                        std::to_string(e.range_offset_m) + " m) is not supported yet");
    }
    c.sonars.push_back(s);
  }
  return c;
}

}  // namespace sonarfleet::bridge
