// Encode/decode round trips of representative message types (nested types,
// variable arrays, 2-D arrays, strings), rejection of truncated or foreign buffers,
// and the 64 kB size budget at each type's MAX_* limits.
#include <gtest/gtest.h>

#include <cstdint>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/map_chunk_t.hpp>
#include <sonarfleet/map_manifest_t.hpp>
#include <sonarfleet/map_request_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/particle_cloud_t.hpp>
#include <sonarfleet/path_t.hpp>
#include <sonarfleet/robot_directive_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>
#include <string>
#include <vector>

namespace sonarfleet::bridge {
namespace {

// Messages go in a single UDP datagram: no message may exceed 64 kB.
constexpr int kMaxMessageBytes = 64 * 1024;

template <typename T>
std::vector<uint8_t> Encode(const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  EXPECT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

template <typename T>
T Decode(const std::vector<uint8_t>& buf) {
  T msg;
  EXPECT_EQ(msg.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return msg;
}

// Every strict prefix of a valid encoding must fail to decode.
template <typename T>
void ExpectTruncationsFail(const std::vector<uint8_t>& buf) {
  for (size_t n = 0; n < buf.size(); ++n) {
    T msg;
    EXPECT_LT(msg.decode(buf.data(), 0, static_cast<int>(n)), 0)
        << T::getTypeName() << " decoded from " << n << " of " << buf.size() << " bytes";
  }
}

pose2d_t Pose(double x, double y, double theta) {
  pose2d_t p;
  p.x_m = x;
  p.y_m = y;
  p.theta_rad = theta;
  return p;
}

void ExpectPoseEq(const pose2d_t& a, const pose2d_t& b) {
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.theta_rad, b.theta_rad);
}

auth_t Auth(int32_t key_id, int64_t seq, int64_t utime) {
  auth_t a;
  a.key_id = key_id;
  a.seq = seq;
  a.utime = utime;
  for (int i = 0; i < 32; ++i) a.hmac[i] = static_cast<uint8_t>(0xa0 + i);
  return a;
}

void ExpectAuthEq(const auth_t& a, const auth_t& b) {
  EXPECT_EQ(a.key_id, b.key_id);
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.utime, b.utime);
  EXPECT_EQ(std::vector<uint8_t>(a.hmac, a.hmac + 32), std::vector<uint8_t>(b.hmac, b.hmac + 32));
}

task_t Task() {
  task_t t;
  t.utime = 1700000000000000;
  t.auth = Auth(3, 41, 1700000000000001);
  t.task_id = "t-0001";
  t.priority = 5;
  t.target = Pose(3.5, -2.25, 1.5);
  t.tolerance_xy_m = 0.2;
  t.tolerance_theta_rad = -1.0;
  t.robot_id = "";
  t.deadline_utime = 1700000060000000;
  t.description = "to the dock";
  return t;
}

void ExpectTaskEq(const task_t& a, const task_t& b) {
  EXPECT_EQ(a.utime, b.utime);
  ExpectAuthEq(a.auth, b.auth);
  EXPECT_EQ(a.task_id, b.task_id);
  EXPECT_EQ(a.priority, b.priority);
  ExpectPoseEq(a.target, b.target);
  EXPECT_EQ(a.tolerance_xy_m, b.tolerance_xy_m);
  EXPECT_EQ(a.tolerance_theta_rad, b.tolerance_theta_rad);
  EXPECT_EQ(a.robot_id, b.robot_id);
  EXPECT_EQ(a.deadline_utime, b.deadline_utime);
  EXPECT_EQ(a.description, b.description);
}

TEST(LcmRoundTrip, Odometry) {
  odometry_t m;
  m.utime = 1234567;
  m.robot_id = "r0";
  m.ticks_left = -(int64_t{1} << 40);  // beyond int32 on purpose
  m.ticks_right = (int64_t{1} << 40) + 7;
  m.ticks_per_revolution = 2048;
  m.pose = Pose(1.0, -2.0, 0.5);
  m.v_mps = 0.3;
  m.omega_radps = -0.1;
  const auto buf = Encode(m);
  const auto d = Decode<odometry_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  EXPECT_EQ(d.robot_id, m.robot_id);
  EXPECT_EQ(d.ticks_left, m.ticks_left);
  EXPECT_EQ(d.ticks_right, m.ticks_right);
  EXPECT_EQ(d.ticks_per_revolution, m.ticks_per_revolution);
  ExpectPoseEq(d.pose, m.pose);
  EXPECT_EQ(d.v_mps, m.v_mps);
  EXPECT_EQ(d.omega_radps, m.omega_radps);
  ExpectTruncationsFail<odometry_t>(buf);
}

TEST(LcmRoundTrip, SonarScanWithNestedArray) {
  sonar_scan_t m;
  m.utime = 50000;
  m.robot_id = "r1";
  m.min_range_m = 0.02;
  m.max_range_m = 3.0;
  m.half_angle_rad = 0.26;
  const int8_t statuses[] = {sonar_reading_t::SONAR_VALID, sonar_reading_t::SONAR_NO_ECHO,
                             sonar_reading_t::SONAR_TOO_CLOSE};
  for (int i = 0; i < 3; ++i) {
    sonar_reading_t r;
    r.index = 2 * i;
    r.range_m = 0.5 + i;
    r.status = statuses[i];
    r.fired_utime = 49000 + 100 * i;
    m.readings.push_back(r);
  }
  m.num_readings = static_cast<int32_t>(m.readings.size());
  const auto buf = Encode(m);
  const auto d = Decode<sonar_scan_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  EXPECT_EQ(d.robot_id, m.robot_id);
  EXPECT_EQ(d.min_range_m, m.min_range_m);
  EXPECT_EQ(d.max_range_m, m.max_range_m);
  EXPECT_EQ(d.half_angle_rad, m.half_angle_rad);
  ASSERT_EQ(d.num_readings, 3);
  ASSERT_EQ(d.readings.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(d.readings[i].index, m.readings[i].index);
    EXPECT_EQ(d.readings[i].range_m, m.readings[i].range_m);
    EXPECT_EQ(d.readings[i].status, m.readings[i].status);
    EXPECT_EQ(d.readings[i].fired_utime, m.readings[i].fired_utime);
  }
  ExpectTruncationsFail<sonar_scan_t>(buf);
}

TEST(LcmRoundTrip, RobotStatusWithCounters) {
  robot_status_t m;
  m.utime = 99;
  m.robot_id = "r2";
  m.pose = Pose(-1.0, 4.0, -3.0);
  for (int i = 0; i < 9; ++i) m.covariance[i] = 0.01 * (i + 1);
  m.v_mps = 0.25;
  m.omega_radps = 0.05;
  m.localization_state = robot_status_t::LOC_LOCALIZED;
  m.navigation_state = robot_status_t::NAV_FOLLOWING;
  m.task_id = "t-7";
  m.error_code = robot_status_t::ERROR_NONE;
  m.error_detail = "";
  m.map_version = 3;
  m.calibration_utime = 1700000000000000;
  m.battery_fraction = -1.0f;
  m.distance_travelled_m = 12.5;
  for (const char* name : {"malformed", "bad_signature", "replayed", "nan"}) {
    counter_t c;
    c.name = name;
    c.value = static_cast<int64_t>(m.counters.size()) * 10;
    m.counters.push_back(c);
  }
  m.num_counters = static_cast<int32_t>(m.counters.size());
  const auto buf = Encode(m);
  const auto d = Decode<robot_status_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  EXPECT_EQ(d.robot_id, m.robot_id);
  ExpectPoseEq(d.pose, m.pose);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(d.covariance[i], m.covariance[i]);
  EXPECT_EQ(d.v_mps, m.v_mps);
  EXPECT_EQ(d.omega_radps, m.omega_radps);
  EXPECT_EQ(d.localization_state, robot_status_t::LOC_LOCALIZED);
  EXPECT_EQ(d.navigation_state, robot_status_t::NAV_FOLLOWING);
  EXPECT_EQ(d.task_id, m.task_id);
  EXPECT_EQ(d.error_code, robot_status_t::ERROR_NONE);
  EXPECT_EQ(d.error_detail, m.error_detail);
  EXPECT_EQ(d.map_version, m.map_version);
  EXPECT_EQ(d.calibration_utime, m.calibration_utime);
  EXPECT_EQ(d.battery_fraction, m.battery_fraction);
  EXPECT_EQ(d.distance_travelled_m, m.distance_travelled_m);
  ASSERT_EQ(d.num_counters, 4);
  ASSERT_EQ(d.counters.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(d.counters[i].name, m.counters[i].name);
    EXPECT_EQ(d.counters[i].value, m.counters[i].value);
  }
  ExpectTruncationsFail<robot_status_t>(buf);
}

TEST(LcmRoundTrip, MapManifestWithChunkHashes) {
  map_manifest_t m;
  m.utime = 1700000000000000;
  m.auth = Auth(1, 1000, 1700000000000000);
  m.map_version = 4;
  m.resolution_m = 0.05;
  m.origin = Pose(-10.0, -5.0, 0.0);
  m.width = 400;
  m.height = 200;
  m.encoding = map_manifest_t::ENC_ZLIB_INT8;
  m.raw_bytes = 80000;
  m.compressed_bytes = 130001;
  m.chunk_bytes = 60000;
  for (int i = 0; i < 32; ++i) m.sha256[i] = static_cast<uint8_t>(i * 7);
  m.description = "world: office";
  m.num_chunks = 3;
  for (int c = 0; c < m.num_chunks; ++c) {
    std::vector<uint8_t> h(32);
    for (int i = 0; i < 32; ++i) h[i] = static_cast<uint8_t>(c * 32 + i);
    m.chunk_sha256.push_back(h);
  }
  const auto buf = Encode(m);
  const auto d = Decode<map_manifest_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  ExpectAuthEq(d.auth, m.auth);
  EXPECT_EQ(d.map_version, m.map_version);
  EXPECT_EQ(d.resolution_m, m.resolution_m);
  ExpectPoseEq(d.origin, m.origin);
  EXPECT_EQ(d.width, m.width);
  EXPECT_EQ(d.height, m.height);
  EXPECT_EQ(d.encoding, map_manifest_t::ENC_ZLIB_INT8);
  EXPECT_EQ(d.raw_bytes, m.raw_bytes);
  EXPECT_EQ(d.compressed_bytes, m.compressed_bytes);
  EXPECT_EQ(d.chunk_bytes, m.chunk_bytes);
  EXPECT_EQ(std::vector<uint8_t>(d.sha256, d.sha256 + 32),
            std::vector<uint8_t>(m.sha256, m.sha256 + 32));
  EXPECT_EQ(d.description, m.description);
  EXPECT_EQ(d.num_chunks, m.num_chunks);
  EXPECT_EQ(d.chunk_sha256, m.chunk_sha256);
  ExpectTruncationsFail<map_manifest_t>(buf);
}

TEST(LcmRoundTrip, RobotDirectiveWithNestedTaskAndWaypoints) {
  robot_directive_t m;
  m.utime = 1700000000500000;
  m.auth = Auth(2, 77, 1700000000500000);
  m.robot_id = "r0";
  m.mode = robot_directive_t::MODE_RUN;
  m.map_version = 4;
  m.max_v_mps = 0.4;
  m.has_task = true;
  m.task = Task();
  for (int i = 0; i < 5; ++i) {
    m.waypoints.push_back(Pose(i, 2.0 * i, 0.1 * i));
    m.reservation_utime.push_back(i == 0 ? 0 : 1700000001000000 + i);
  }
  m.num_waypoints = 5;
  const auto buf = Encode(m);
  const auto d = Decode<robot_directive_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  ExpectAuthEq(d.auth, m.auth);
  EXPECT_EQ(d.robot_id, m.robot_id);
  EXPECT_EQ(d.mode, robot_directive_t::MODE_RUN);
  EXPECT_EQ(d.map_version, m.map_version);
  EXPECT_EQ(d.max_v_mps, m.max_v_mps);
  EXPECT_EQ(d.has_task, m.has_task);
  ExpectTaskEq(d.task, m.task);
  ASSERT_EQ(d.num_waypoints, 5);
  ASSERT_EQ(d.waypoints.size(), 5u);
  for (size_t i = 0; i < 5; ++i) ExpectPoseEq(d.waypoints[i], m.waypoints[i]);
  EXPECT_EQ(d.reservation_utime, m.reservation_utime);
  ExpectTruncationsFail<robot_directive_t>(buf);
}

TEST(LcmRoundTrip, ParticleCloudFloats) {
  particle_cloud_t m;
  m.utime = 5;
  m.robot_id = "r0";
  m.num_particles_total = 5000;
  m.num_particles = 4;
  m.x_m = {1.0f, 2.5f, -3.25f, 1e-7f};
  m.y_m = {0.0f, -0.5f, 7.0f, 3e5f};
  m.theta_rad = {3.14159f, -3.14159f, 0.0f, 1.0f};
  m.weight = {0.25f, 0.25f, 0.4f, 0.1f};
  const auto buf = Encode(m);
  const auto d = Decode<particle_cloud_t>(buf);
  EXPECT_EQ(d.utime, m.utime);
  EXPECT_EQ(d.robot_id, m.robot_id);
  EXPECT_EQ(d.num_particles_total, m.num_particles_total);
  EXPECT_EQ(d.num_particles, m.num_particles);
  EXPECT_EQ(d.x_m, m.x_m);
  EXPECT_EQ(d.y_m, m.y_m);
  EXPECT_EQ(d.theta_rad, m.theta_rad);
  EXPECT_EQ(d.weight, m.weight);
  ExpectTruncationsFail<particle_cloud_t>(buf);
}

TEST(LcmRoundTrip, ForeignTypeFailsToDecode) {
  odometry_t o{};
  o.robot_id = "r0";
  const auto buf = Encode(o);
  ground_truth_t wrong;
  EXPECT_LT(wrong.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);
}

// The MAX_* constants are the budget: at the limits every message stays under 64 kB.
TEST(LcmSize, MapChunkAtLimit) {
  map_chunk_t m{};
  m.num_chunks = map_manifest_t::MAX_NUM_CHUNKS;
  m.chunk_index = m.num_chunks - 1;
  m.num_bytes = map_chunk_t::MAX_NUM_BYTES;
  m.data.assign(static_cast<size_t>(m.num_bytes), 0xff);
  const auto buf = Encode(m);
  EXPECT_LE(static_cast<int>(buf.size()), kMaxMessageBytes);
  const auto d = Decode<map_chunk_t>(buf);
  EXPECT_EQ(d.data, m.data);
}

TEST(LcmSize, MapManifestAtLimit) {
  map_manifest_t m{};
  m.description = std::string(1000, 'd');
  m.num_chunks = map_manifest_t::MAX_NUM_CHUNKS;
  m.chunk_sha256.assign(static_cast<size_t>(m.num_chunks), std::vector<uint8_t>(32, 0x5a));
  EXPECT_LE(m.getEncodedSize(), kMaxMessageBytes);
  // A map of MAX_NUM_CHUNKS full chunks is large enough for any building.
  EXPECT_GE(int64_t{map_manifest_t::MAX_NUM_CHUNKS} * map_chunk_t::MAX_NUM_BYTES,
            int64_t{50} * 1000 * 1000);
}

TEST(LcmSize, ArraysAtLimit) {
  path_t path{};
  path.num_poses = path_t::MAX_NUM_POSES;
  path.poses.assign(static_cast<size_t>(path.num_poses), Pose(1, 2, 3));
  path.robot_id = std::string(32, 'r');
  path.task_id = std::string(64, 't');
  EXPECT_LE(path.getEncodedSize(), kMaxMessageBytes);

  robot_directive_t dir{};
  dir.task = Task();
  dir.task.description = std::string(1000, 'd');
  dir.num_waypoints = robot_directive_t::MAX_NUM_WAYPOINTS;
  dir.waypoints.assign(static_cast<size_t>(dir.num_waypoints), Pose(1, 2, 3));
  dir.reservation_utime.assign(static_cast<size_t>(dir.num_waypoints), 1);
  EXPECT_LE(dir.getEncodedSize(), kMaxMessageBytes);

  particle_cloud_t pc{};
  pc.num_particles = particle_cloud_t::MAX_NUM_PARTICLES;
  for (auto* v : {&pc.x_m, &pc.y_m, &pc.theta_rad, &pc.weight})
    v->assign(static_cast<size_t>(pc.num_particles), 0.5f);
  EXPECT_LE(pc.getEncodedSize(), kMaxMessageBytes);

  laser_scan_t scan{};
  scan.num_ranges = laser_scan_t::MAX_NUM_RANGES;
  scan.ranges.assign(static_cast<size_t>(scan.num_ranges), 1.0f);
  EXPECT_LE(scan.getEncodedSize(), kMaxMessageBytes);

  map_request_t req{};
  req.num_chunk_indices = map_request_t::MAX_NUM_CHUNK_INDICES;
  req.chunk_indices.assign(static_cast<size_t>(req.num_chunk_indices), 1);
  EXPECT_LE(req.getEncodedSize(), kMaxMessageBytes);
}

}  // namespace
}  // namespace sonarfleet::bridge
