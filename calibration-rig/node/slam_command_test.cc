#include "calibration-rig/node/slam_command.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <sstream>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/bridge/testing/log_writer.h"
#include "core/common/testing/scratch_dir.h"
#include "core/slam/testing/test_scenes.h"

namespace sonarfleet::rig {
namespace {

using geometry::Pose2;
constexpr double kDeg = M_PI / 180.0;

int RunCommand(std::vector<std::string> args) {
  args.insert(args.begin(), "slam");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return RunSlamCommand(static_cast<int>(argv.size()), argv.data());
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A circle in the feature room (0.65 m, 15 deg per scan), scanned by a 181-beam
// half-circle laser as in FLASER, with odometry 2 cm / 1.5 deg off per step.
struct Recording {
  std::vector<Pose2> truth, odometry;
  std::vector<sensors::LaserScan> scans;
};

Recording Record(int n) {
  const auto scene = slam::testing::SceneWithWalls(slam::testing::FeatureRoomWalls());
  auto laser = slam::testing::TestLaser(12.0);
  laser.angle_min_rad = -M_PI / 2;
  laser.num_beams = 181;
  std::mt19937_64 rng(31);
  Recording r;
  Pose2 odom;
  for (int k = 0; k < n; ++k) {
    const double phi = k * 15 * kDeg;
    r.truth.emplace_back(2.5 * std::cos(phi), 2.5 * std::sin(phi), phi + M_PI / 2);
    if (k > 0) odom = odom * Between(r.truth[k - 1], r.truth[k]) * Pose2(0.02, 0.0, 1.5 * kDeg);
    r.odometry.push_back(odom);
    r.scans.push_back(slam::testing::ScanAt(scene, r.truth.back(), laser, rng));
  }
  return r;
}

// The corrected-log layout: ODOM (raw) before each FLASER, whose pose is the reference.
std::string CarmenText(const Recording& r) {
  std::ostringstream out;
  out.precision(9);
  for (size_t k = 0; k < r.scans.size(); ++k) {
    const double t = 100.0 + k;
    const Pose2& o = r.odometry[k];
    const Pose2& p = r.truth[k];
    out << "ODOM " << o.x << " " << o.y << " " << o.theta << " 0 0 0 " << t << " host " << t << "\n";
    out << "FLASER 181";
    for (float v : r.scans[k].ranges) out << " " << (v > 12.0f ? 81.9f : v);
    out << " " << p.x << " " << p.y << " " << p.theta << " " << o.x << " " << o.y << " " << o.theta << " " << t
        << " host " << t << "\n";
  }
  return out.str();
}

TEST(SlamCommand, CarmenLogToTrajectoryAndScoredReport) {
  testing_support::ScratchDir dir("slam_cmd");
  const Recording rec = Record(30);
  const std::string log = dir.path() + "/room.log", traj = dir.path() + "/traj.txt", report = dir.path() + "/r.json";
  std::ofstream(log) << CarmenText(rec);
  ASSERT_EQ(RunCommand({"--carmen", log, "--trajectory", traj, "--report", report}), 0);
  std::istringstream lines(Slurp(traj));
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    double t, x, y, th;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf", &t, &x, &y, &th), 4) << line;
    EXPECT_DOUBLE_EQ(t, 100.0 + n);
    ++n;
  }
  EXPECT_EQ(n, 30);
  const std::string json = Slurp(report);
  for (const char* key : {"rpe1_trans_m", "rpe1_rot_deg", "rpe5_trans_m", "rpe20_trans_m", "ate_rmse_m",
                          "ms_per_scan_median"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  // Laser noise 1 cm on a 5 cm grid: a 1-step error of about a centimetre, far below the
  // odometry's 2 cm / 1.5 deg.
  double rpe1 = -1;
  ASSERT_EQ(std::sscanf(json.c_str() + json.find("\"rpe1_trans_m\": ") + 16, "%lf", &rpe1), 1);
  EXPECT_GE(rpe1, 0.0);
  EXPECT_LT(rpe1, 0.015);
}

TEST(SlamCommand, BadUsageAndBadFilesAreReported) {
  testing_support::ScratchDir dir("slam_cmd_bad");
  const std::string traj = dir.path() + "/t.txt";
  EXPECT_EQ(RunCommand({}), 2);
  EXPECT_EQ(RunCommand({"--carmen", "a", "--log", "b", "--trajectory", traj}), 2);
  EXPECT_EQ(RunCommand({"--carmen", "a"}), 2);
  EXPECT_EQ(RunCommand({"--carmen", "a", "--trajectory", traj, "--bogus", "1"}), 2);
  EXPECT_EQ(RunCommand({"--carmen", dir.path() + "/missing.log", "--trajectory", traj}), 1);
  const std::string bad = dir.path() + "/bad.log";
  std::ofstream(bad) << "FLASER 3 1.0 nope\n";
  EXPECT_EQ(RunCommand({"--carmen", bad, "--trajectory", traj}), 1);
  EXPECT_EQ(RunCommand({"--log", dir.path() + "/missing.lcmlog", "--trajectory", traj}), 1);
  EXPECT_EQ(RunCommand({"--help"}), 0);
}

using testing_support::WriteLogEvent;

// An LCM log like the simulator's reference robot writes: ODOM_r0 at 50 Hz, LASER_r0 once
// per second between two odometry messages. The reader interpolates the odometry at the
// scan time; the command runs over it without a reference to score against.
TEST(SlamCommand, LcmLogWithInterpolatedOdometry) {
  testing_support::ScratchDir dir("slam_cmd_lcm");
  const Recording rec = Record(24);
  const std::string path = dir.path() + "/run.lcmlog";
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    const int64_t t0 = 1'000'000'000;
    for (size_t k = 0; k < rec.scans.size(); ++k) {
      for (int j = 0; j < 50; ++j) {  // odometry from scan k towards scan k+1
        const double a = j / 50.0;
        sensors::OdometryMeasurement m;
        m.utime = t0 + static_cast<int64_t>((k + a) * 1e6);
        m.ticks_per_revolution = 1000;
        m.pose = k + 1 < rec.scans.size() ? geometry::Interpolate(rec.odometry[k], rec.odometry[k + 1], a)
                                          : rec.odometry[k];
        WriteLogEvent(log, bridge::channels::Odometry("r0"), m.utime, bridge::ToLcm(m, "r0"));
        if (j == 25) {  // the scan half-way, at a whole second + 0.5 s: between two messages
          sensors::LaserScan s = rec.scans[k];
          s.utime = t0 + static_cast<int64_t>((k + 0.51) * 1e6);
          WriteLogEvent(log, bridge::channels::Laser("r0"), s.utime, bridge::ToLcm(s, "r0"));
          WriteLogEvent(log, "LASER_r1", s.utime, bridge::ToLcm(s, "r1"));  // another robot: ignored
        }
      }
    }
  }
  int rejected = -1;
  auto scans = LoadLcmScans(path, "r0", &rejected);
  ASSERT_TRUE(scans) << scans.error();
  EXPECT_EQ(rejected, 0);
  ASSERT_EQ(scans->size(), rec.scans.size());
  for (size_t k = 0; k + 1 < rec.scans.size(); ++k) {
    ASSERT_TRUE((*scans)[k].odometry.has_value());
    const Pose2 expect = geometry::Interpolate(rec.odometry[k], rec.odometry[k + 1], 0.51);
    EXPECT_NEAR((*scans)[k].odometry->x, expect.x, 1e-6);
    EXPECT_NEAR((*scans)[k].odometry->theta, expect.theta, 1e-6);
    EXPECT_FALSE((*scans)[k].reference.has_value());
  }
  const std::string traj = dir.path() + "/traj.txt";
  EXPECT_EQ(RunCommand({"--log", path, "--robot", "r0", "--trajectory", traj}), 0);
  const std::string written = Slurp(traj);
  EXPECT_EQ(std::count(written.begin(), written.end(), '\n'), static_cast<long>(rec.scans.size()));
  EXPECT_EQ(RunCommand({"--log", path, "--robot", "bad id!", "--trajectory", traj}), 1);
}

}  // namespace
}  // namespace sonarfleet::rig
