#include "core/bridge/sensor_conversions.h"

#include <cmath>

namespace sonarfleet::bridge {

namespace {

bool Finite(const pose2d_t& p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad); }

template <typename T>
Result<T> Bad(const std::string& type, const std::string& problem) {
  return Result<T>::Failure(type + ": " + problem);
}

int8_t ToLcm(sensors::SonarStatus s) {
  switch (s) {
    case sensors::SonarStatus::kValid: return sonar_reading_t::SONAR_VALID;
    case sensors::SonarStatus::kNoEcho: return sonar_reading_t::SONAR_NO_ECHO;
    case sensors::SonarStatus::kTooClose: return sonar_reading_t::SONAR_TOO_CLOSE;
  }
  return sonar_reading_t::SONAR_UNKNOWN;
}

}  // namespace

pose2d_t ToLcm(const geometry::Pose2& p) {
  pose2d_t m;
  m.x_m = p.x;
  m.y_m = p.y;
  m.theta_rad = p.theta;
  return m;
}

geometry::Pose2 FromLcm(const pose2d_t& m) { return {m.x_m, m.y_m, geometry::NormalizeAngle(m.theta_rad)}; }

odometry_t ToLcm(const sensors::OdometryMeasurement& m, const std::string& robot_id) {
  odometry_t msg;
  msg.utime = m.utime;
  msg.robot_id = robot_id;
  msg.ticks_left = m.left_ticks;
  msg.ticks_right = m.right_ticks;
  msg.ticks_per_revolution = m.ticks_per_revolution;
  msg.pose = ToLcm(m.pose);
  msg.v_mps = m.v_mps;
  msg.omega_radps = m.omega_radps;
  return msg;
}

Result<sensors::OdometryMeasurement> FromLcm(const odometry_t& msg) {
  using R = sensors::OdometryMeasurement;
  if (msg.ticks_per_revolution <= 0) return Bad<R>("odometry_t", "ticks_per_revolution must be > 0");
  if (!Finite(msg.pose) || !std::isfinite(msg.v_mps) || !std::isfinite(msg.omega_radps))
    return Bad<R>("odometry_t", "non-finite pose or velocity");
  R m;
  m.utime = msg.utime;
  m.left_ticks = msg.ticks_left;
  m.right_ticks = msg.ticks_right;
  m.ticks_per_revolution = msg.ticks_per_revolution;
  m.pose = FromLcm(msg.pose);
  m.v_mps = msg.v_mps;
  m.omega_radps = msg.omega_radps;
  return m;
}

sonar_scan_t ToLcm(const sensors::SonarScan& scan, const std::string& robot_id) {
  sonar_scan_t msg;
  msg.utime = scan.utime;
  msg.robot_id = robot_id;
  msg.min_range_m = scan.min_range_m;
  msg.max_range_m = scan.max_range_m;
  msg.half_angle_rad = scan.half_angle_rad;
  msg.num_readings = static_cast<int32_t>(scan.readings.size());
  for (const auto& r : scan.readings) {
    sonar_reading_t m;
    m.index = r.index;
    m.range_m = r.range_m;
    m.status = ToLcm(r.status);
    m.fired_utime = r.fired_utime;
    msg.readings.push_back(m);
  }
  return msg;
}

Result<sensors::SonarScan> FromLcm(const sonar_scan_t& msg) {
  using R = sensors::SonarScan;
  if (msg.num_readings < 0 || msg.num_readings > sonar_scan_t::MAX_NUM_READINGS ||
      static_cast<size_t>(msg.num_readings) != msg.readings.size())
    return Bad<R>("sonar_scan_t", "num_readings out of range");
  if (!(msg.min_range_m >= 0) || !(msg.max_range_m > msg.min_range_m) || !std::isfinite(msg.max_range_m))
    return Bad<R>("sonar_scan_t", "need 0 <= min_range_m < max_range_m");
  if (!(msg.half_angle_rad > 0) || !(msg.half_angle_rad < M_PI / 2))
    return Bad<R>("sonar_scan_t", "half_angle_rad out of (0, pi/2)");
  R scan;
  scan.utime = msg.utime;
  scan.min_range_m = msg.min_range_m;
  scan.max_range_m = msg.max_range_m;
  scan.half_angle_rad = msg.half_angle_rad;
  for (const auto& r : msg.readings) {
    sensors::SonarMeasurement m;
    m.index = r.index;
    m.range_m = r.range_m;
    m.fired_utime = r.fired_utime;
    if (r.index < 0) return Bad<R>("sonar_scan_t", "negative sonar index");
    if (!std::isfinite(r.range_m)) return Bad<R>("sonar_scan_t", "non-finite range of sonar " + std::to_string(r.index));
    switch (r.status) {
      case sonar_reading_t::SONAR_VALID: m.status = sensors::SonarStatus::kValid; break;
      case sonar_reading_t::SONAR_NO_ECHO: m.status = sensors::SonarStatus::kNoEcho; break;
      case sonar_reading_t::SONAR_TOO_CLOSE: m.status = sensors::SonarStatus::kTooClose; break;
      default: return Bad<R>("sonar_scan_t", "unknown status " + std::to_string(r.status) + " of sonar " + std::to_string(r.index));
    }
    scan.readings.push_back(m);
  }
  return scan;
}

laser_scan_t ToLcm(const sensors::LaserScan& scan, const std::string& robot_id) {
  laser_scan_t msg;
  msg.utime = scan.utime;
  msg.robot_id = robot_id;
  msg.laser_pose = ToLcm(scan.mount);
  msg.angle_min_rad = scan.angle_min_rad;
  msg.angle_increment_rad = scan.angle_increment_rad;
  msg.time_increment_s = 0.0;
  msg.range_min_m = scan.range_min_m;
  msg.range_max_m = scan.range_max_m;
  msg.num_ranges = static_cast<int32_t>(scan.ranges.size());
  msg.ranges = scan.ranges;
  return msg;
}

Result<sensors::LaserScan> FromLcm(const laser_scan_t& msg) {
  using R = sensors::LaserScan;
  if (msg.num_ranges < 0 || msg.num_ranges > laser_scan_t::MAX_NUM_RANGES ||
      static_cast<size_t>(msg.num_ranges) != msg.ranges.size())
    return Bad<R>("laser_scan_t", "num_ranges out of range");
  if (!Finite(msg.laser_pose) || !std::isfinite(msg.angle_min_rad) || !std::isfinite(msg.angle_increment_rad))
    return Bad<R>("laser_scan_t", "non-finite geometry");
  if (!(msg.range_max_m > msg.range_min_m)) return Bad<R>("laser_scan_t", "range_max_m must exceed range_min_m");
  for (float r : msg.ranges)
    if (!std::isfinite(r)) return Bad<R>("laser_scan_t", "non-finite range");
  R scan;
  scan.utime = msg.utime;
  scan.mount = FromLcm(msg.laser_pose);
  scan.angle_min_rad = msg.angle_min_rad;
  scan.angle_increment_rad = msg.angle_increment_rad;
  scan.range_min_m = msg.range_min_m;
  scan.range_max_m = msg.range_max_m;
  scan.ranges = msg.ranges;
  return scan;
}

ground_truth_t ToLcm(const sensors::GroundTruth& gt, const std::string& robot_id) {
  ground_truth_t msg;
  msg.utime = gt.utime;
  msg.robot_id = robot_id;
  msg.pose = ToLcm(gt.pose);
  msg.v_mps = gt.v_mps;
  msg.omega_radps = gt.omega_radps;
  msg.in_collision = gt.in_collision;
  return msg;
}

Result<sensors::GroundTruth> FromLcm(const ground_truth_t& msg) {
  if (!Finite(msg.pose)) return Bad<sensors::GroundTruth>("ground_truth_t", "non-finite pose");
  if (!std::isfinite(msg.v_mps) || !std::isfinite(msg.omega_radps))
    return Bad<sensors::GroundTruth>("ground_truth_t", "non-finite v_mps or omega_radps");
  return sensors::GroundTruth{msg.utime, FromLcm(msg.pose), msg.v_mps, msg.omega_radps, msg.in_collision != 0};
}

drive_command_t ToLcm(const kinematics::Twist& t, int64_t utime, const std::string& robot_id) {
  drive_command_t msg;
  msg.utime = utime;
  msg.robot_id = robot_id;
  msg.v_mps = t.v_mps;
  msg.omega_radps = t.omega_radps;
  return msg;
}

Result<kinematics::Twist> FromLcm(const drive_command_t& msg) {
  if (!std::isfinite(msg.v_mps) || !std::isfinite(msg.omega_radps))
    return Bad<kinematics::Twist>("drive_command_t", "non-finite v_mps or omega_radps");
  return kinematics::Twist{msg.v_mps, msg.omega_radps};
}

}  // namespace sonarfleet::bridge
