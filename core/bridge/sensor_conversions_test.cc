// ToLcm()/FromLcm() round trips of every sensor message (through an encode/decode so the
// wire format is included) and rejection of malformed messages with a reason.
#include "core/bridge/sensor_conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sonarfleet::bridge {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
std::vector<uint8_t> Encode(const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  EXPECT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// Not inlined: once lcm-gen's decode() is inlined into a test body, GCC 12 -O2 warns
// (falsely) that its local msg_hash may be used uninitialized.
template <typename T>
[[gnu::noinline]] T Decode(const std::vector<uint8_t>& buf) {
  T msg;
  EXPECT_EQ(msg.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return msg;
}

template <typename T>
T WireRoundTrip(const T& msg) {
  return Decode<T>(Encode(msg));
}

// A failed conversion says which message type and which field.
template <typename R>
void ExpectRejected(const R& r, const std::string& type, const std::string& field) {
  ASSERT_FALSE(r.ok()) << type << " accepted with bad " << field;
  EXPECT_EQ(r.error().rfind(type + ": ", 0), 0u) << r.error();
  EXPECT_NE(r.error().find(field), std::string::npos) << "'" << field << "' not in: " << r.error();
}

void ExpectPoseEq(const geometry::Pose2& a, const geometry::Pose2& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.theta, b.theta);
}

TEST(PoseConversionTest, RoundTripIsExact) {
  const geometry::Pose2 p(1.25, -3.5, 0.7);
  const pose2d_t m = ToLcm(p);
  EXPECT_EQ(m.x_m, 1.25);
  EXPECT_EQ(m.y_m, -3.5);
  EXPECT_EQ(m.theta_rad, 0.7);
  ExpectPoseEq(FromLcm(m), p);
}

TEST(PoseConversionTest, HeadingIsSentInTheMessagesDocumentedRange) {
  // pose2d_t.lcm documents theta_rad in [-pi, pi), the range of NormalizeAngle, so a
  // robot facing exactly -x is sent with theta = -pi.
  const geometry::Pose2 facing_minus_x(0.0, 0.0, geometry::NormalizeAngle(M_PI));
  const pose2d_t m = ToLcm(facing_minus_x);
  EXPECT_GE(m.theta_rad, -M_PI);
  EXPECT_LT(m.theta_rad, M_PI);
  EXPECT_NEAR(std::remainder(m.theta_rad - M_PI, 2 * M_PI), 0.0, 1e-12);
}

sensors::OdometryMeasurement Odometry() {
  sensors::OdometryMeasurement m;
  m.utime = 1700000000123456;
  m.left_ticks = -123456789012LL;
  m.right_ticks = 987654321098LL;
  m.ticks_per_revolution = 1200;
  m.pose = geometry::Pose2(10.5, -0.25, -2.0);
  m.v_mps = 0.31;
  m.omega_radps = -0.7;
  return m;
}

TEST(OdometryConversionTest, RoundTrip) {
  const sensors::OdometryMeasurement m = Odometry();
  const odometry_t msg = WireRoundTrip(ToLcm(m, "r3"));
  EXPECT_EQ(msg.robot_id, "r3");
  const auto back = FromLcm(msg);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->utime, m.utime);
  EXPECT_EQ(back->left_ticks, m.left_ticks);
  EXPECT_EQ(back->right_ticks, m.right_ticks);
  EXPECT_EQ(back->ticks_per_revolution, 1200);
  ExpectPoseEq(back->pose, m.pose);
  EXPECT_EQ(back->v_mps, m.v_mps);
  EXPECT_EQ(back->omega_radps, m.omega_radps);
}

TEST(OdometryConversionTest, Malformed) {
  const odometry_t good = ToLcm(Odometry(), "r0");
  odometry_t m = good;
  m.ticks_per_revolution = 0;
  ExpectRejected(FromLcm(m), "odometry_t", "ticks_per_revolution");
  m = good;
  m.ticks_per_revolution = -5;
  ExpectRejected(FromLcm(m), "odometry_t", "ticks_per_revolution");
  for (double bad : {kNaN, kInf}) {
    m = good;
    m.pose.x_m = bad;
    ExpectRejected(FromLcm(m), "odometry_t", "pose");
    m = good;
    m.pose.theta_rad = bad;
    ExpectRejected(FromLcm(m), "odometry_t", "pose");
    m = good;
    m.v_mps = bad;
    ExpectRejected(FromLcm(m), "odometry_t", "velocity");
    m = good;
    m.omega_radps = bad;
    ExpectRejected(FromLcm(m), "odometry_t", "velocity");
  }
}

sensors::SonarScan Scan() {
  sensors::SonarScan s;
  s.utime = 42000000;
  s.min_range_m = 0.02;
  s.max_range_m = 4.0;
  s.half_angle_rad = 15.0 * M_PI / 180.0;
  s.readings.push_back({0, 1.234, sensors::SonarStatus::kValid, 41990000});
  s.readings.push_back({2, 4.0, sensors::SonarStatus::kNoEcho, 41990001});
  s.readings.push_back({4, 0.02, sensors::SonarStatus::kTooClose, 41990002});
  s.readings.push_back({6, 3.5, sensors::SonarStatus::kValid, 41990003});
  return s;
}

TEST(SonarScanConversionTest, RoundTrip) {
  const sensors::SonarScan s = Scan();
  const sonar_scan_t msg = WireRoundTrip(ToLcm(s, "r1"));
  EXPECT_EQ(msg.robot_id, "r1");
  ASSERT_EQ(msg.num_readings, 4);
  EXPECT_EQ(msg.readings[0].status, sonar_reading_t::SONAR_VALID);
  EXPECT_EQ(msg.readings[1].status, sonar_reading_t::SONAR_NO_ECHO);
  EXPECT_EQ(msg.readings[2].status, sonar_reading_t::SONAR_TOO_CLOSE);
  const auto back = FromLcm(msg);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->utime, s.utime);
  EXPECT_EQ(back->min_range_m, s.min_range_m);
  EXPECT_EQ(back->max_range_m, s.max_range_m);
  EXPECT_EQ(back->half_angle_rad, s.half_angle_rad);
  ASSERT_EQ(back->readings.size(), s.readings.size());
  for (size_t i = 0; i < s.readings.size(); ++i) {
    EXPECT_EQ(back->readings[i].index, s.readings[i].index);
    EXPECT_EQ(back->readings[i].range_m, s.readings[i].range_m);
    EXPECT_EQ(back->readings[i].status, s.readings[i].status);
    EXPECT_EQ(back->readings[i].fired_utime, s.readings[i].fired_utime);
  }
  // An empty group is a valid scan.
  sensors::SonarScan empty = Scan();
  empty.readings.clear();
  const auto e = FromLcm(WireRoundTrip(ToLcm(empty, "r1")));
  ASSERT_TRUE(e.ok()) << e.error();
  EXPECT_TRUE(e->readings.empty());
}

TEST(SonarScanConversionTest, Malformed) {
  const sonar_scan_t good = ToLcm(Scan(), "r0");
  sonar_scan_t m = good;
  m.num_readings = 3;  // does not match the array
  ExpectRejected(FromLcm(m), "sonar_scan_t", "num_readings");
  m = good;
  m.num_readings = -1;
  ExpectRejected(FromLcm(m), "sonar_scan_t", "num_readings");
  m = good;
  m.readings.resize(sonar_scan_t::MAX_NUM_READINGS + 1, good.readings[0]);
  m.num_readings = static_cast<int32_t>(m.readings.size());
  ExpectRejected(FromLcm(m), "sonar_scan_t", "num_readings");
  m = good;
  m.readings[1].status = sonar_reading_t::SONAR_UNKNOWN;
  ExpectRejected(FromLcm(m), "sonar_scan_t", "status");
  m = good;
  m.readings[1].status = 17;
  ExpectRejected(FromLcm(m), "sonar_scan_t", "status");
  m = good;
  m.readings[3].range_m = kNaN;
  ExpectRejected(FromLcm(m), "sonar_scan_t", "range");
  m = good;
  m.readings[0].index = -1;
  ExpectRejected(FromLcm(m), "sonar_scan_t", "index");
  for (double bad : {kNaN, -0.1}) {
    m = good;
    m.min_range_m = bad;
    ExpectRejected(FromLcm(m), "sonar_scan_t", "min_range_m");
  }
  for (double bad : {kNaN, kInf, 0.01}) {
    m = good;
    m.max_range_m = bad;
    ExpectRejected(FromLcm(m), "sonar_scan_t", "max_range_m");
  }
  for (double bad : {kNaN, 0.0, M_PI / 2}) {
    m = good;
    m.half_angle_rad = bad;
    ExpectRejected(FromLcm(m), "sonar_scan_t", "half_angle_rad");
  }
}

sensors::LaserScan Laser() {
  sensors::LaserScan s;
  s.utime = 5000000;
  s.angle_min_rad = -120.0 * M_PI / 180.0;
  s.angle_increment_rad = 0.36 * M_PI / 180.0;
  s.range_min_m = 0.02;
  s.range_max_m = 4.0;
  s.mount = geometry::Pose2(0.05, 0.0, 0.0);
  for (int i = 0; i < 667; ++i) s.ranges.push_back(i % 50 == 0 ? 5.0f : 0.5f + 0.001f * i);
  return s;
}

TEST(LaserScanConversionTest, RoundTrip) {
  const sensors::LaserScan s = Laser();
  const laser_scan_t msg = WireRoundTrip(ToLcm(s, "ref"));
  EXPECT_EQ(msg.robot_id, "ref");
  EXPECT_EQ(msg.num_ranges, 667);
  EXPECT_EQ(msg.time_increment_s, 0.0);
  const auto back = FromLcm(msg);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->utime, s.utime);
  EXPECT_EQ(back->angle_min_rad, s.angle_min_rad);
  EXPECT_EQ(back->angle_increment_rad, s.angle_increment_rad);
  EXPECT_EQ(back->range_min_m, s.range_min_m);
  EXPECT_EQ(back->range_max_m, s.range_max_m);
  ExpectPoseEq(back->mount, s.mount);
  EXPECT_EQ(back->ranges, s.ranges);
}

TEST(LaserScanConversionTest, Malformed) {
  const laser_scan_t good = ToLcm(Laser(), "ref");
  laser_scan_t m = good;
  m.num_ranges = 666;
  ExpectRejected(FromLcm(m), "laser_scan_t", "num_ranges");
  m = good;
  m.ranges.assign(laser_scan_t::MAX_NUM_RANGES + 1, 1.0f);
  m.num_ranges = static_cast<int32_t>(m.ranges.size());
  ExpectRejected(FromLcm(m), "laser_scan_t", "num_ranges");
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    m = good;
    m.ranges[100] = bad;
    ExpectRejected(FromLcm(m), "laser_scan_t", "range");
  }
  m = good;
  m.laser_pose.y_m = kNaN;
  ExpectRejected(FromLcm(m), "laser_scan_t", "geometry");
  m = good;
  m.angle_increment_rad = kInf;
  ExpectRejected(FromLcm(m), "laser_scan_t", "geometry");
  for (double bad : {kNaN, 0.02, 0.0}) {
    m = good;
    m.range_max_m = bad;
    ExpectRejected(FromLcm(m), "laser_scan_t", "range_max_m");
  }
}

TEST(GroundTruthConversionTest, RoundTrip) {
  sensors::GroundTruth gt;
  gt.utime = 77;
  gt.pose = geometry::Pose2(-4.0, 2.5, 3.0);
  gt.v_mps = 0.2;
  gt.omega_radps = 0.1;
  gt.in_collision = true;
  const ground_truth_t msg = WireRoundTrip(ToLcm(gt, "r9"));
  EXPECT_EQ(msg.robot_id, "r9");
  const auto back = FromLcm(msg);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->utime, 77);
  ExpectPoseEq(back->pose, gt.pose);
  EXPECT_EQ(back->v_mps, 0.2);
  EXPECT_EQ(back->omega_radps, 0.1);
  EXPECT_TRUE(back->in_collision);
  gt.in_collision = false;
  EXPECT_FALSE(FromLcm(WireRoundTrip(ToLcm(gt, "r9")))->in_collision);
}

TEST(GroundTruthConversionTest, Malformed) {
  sensors::GroundTruth gt;
  gt.pose = geometry::Pose2(1, 2, 0.5);
  const ground_truth_t good = ToLcm(gt, "r0");
  ground_truth_t m = good;
  m.pose.y_m = kNaN;
  ExpectRejected(FromLcm(m), "ground_truth_t", "pose");
  // The velocities are as much part of the state as the pose (sensor_conversions.h:
  // "FromLcm returns an error ... when a message is malformed (NaN ...)").
  m = good;
  m.v_mps = kNaN;
  ExpectRejected(FromLcm(m), "ground_truth_t", "v_mps");
  m = good;
  m.omega_radps = kInf;
  ExpectRejected(FromLcm(m), "ground_truth_t", "omega_radps");
}

TEST(DriveCommandConversionTest, RoundTrip) {
  const drive_command_t msg = WireRoundTrip(ToLcm(kinematics::Twist{0.25, -1.5}, 123456789, "r2"));
  EXPECT_EQ(msg.utime, 123456789);
  EXPECT_EQ(msg.robot_id, "r2");
  const auto back = FromLcm(msg);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->v_mps, 0.25);
  EXPECT_EQ(back->omega_radps, -1.5);
}

TEST(DriveCommandConversionTest, Malformed) {
  const drive_command_t good = ToLcm(kinematics::Twist{0.25, -1.5}, 1, "r2");
  for (double bad : {kNaN, kInf, -kInf}) {
    drive_command_t m = good;
    m.v_mps = bad;
    ExpectRejected(FromLcm(m), "drive_command_t", "v_mps");
    m = good;
    m.omega_radps = bad;
    ExpectRejected(FromLcm(m), "drive_command_t", "omega_radps");
  }
}

}  // namespace
}  // namespace sonarfleet::bridge
