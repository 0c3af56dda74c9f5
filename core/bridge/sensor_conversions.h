#pragma once
// ToLcm()/FromLcm() between sensor messages and core structs. FromLcm returns an
// error naming the field when a message is malformed (NaN, bad status, counts that
// don't match), so nodes can count and report it instead of using it.
#include <string>

#include <sonarfleet/drive_command_t.hpp>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/pose2d_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/common/result.h"
#include "core/kinematics/diff_drive.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::bridge {

pose2d_t ToLcm(const geometry::Pose2& pose);
geometry::Pose2 FromLcm(const pose2d_t& pose);

odometry_t ToLcm(const sensors::OdometryMeasurement& m, const std::string& robot_id);
Result<sensors::OdometryMeasurement> FromLcm(const odometry_t& msg);

sonar_scan_t ToLcm(const sensors::SonarScan& scan, const std::string& robot_id);
Result<sensors::SonarScan> FromLcm(const sonar_scan_t& msg);

laser_scan_t ToLcm(const sensors::LaserScan& scan, const std::string& robot_id);
Result<sensors::LaserScan> FromLcm(const laser_scan_t& msg);

ground_truth_t ToLcm(const sensors::GroundTruth& gt, const std::string& robot_id);
Result<sensors::GroundTruth> FromLcm(const ground_truth_t& msg);

drive_command_t ToLcm(const kinematics::Twist& twist, int64_t utime, const std::string& robot_id);
Result<kinematics::Twist> FromLcm(const drive_command_t& msg);

}  // namespace sonarfleet::bridge
