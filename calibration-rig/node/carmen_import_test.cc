#include "calibration-rig/node/carmen_import.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/testing/carmen_lines.h"
#include "core/common/testing/scratch_dir.h"
#include "core/io/robot_model_io.h"

namespace sonarfleet::rig {
namespace {

namespace ch = bridge::channels;
using geometry::Pose2;

// FLASER with 181 beams, all `range` except beam 0 = 0 (no reading) and beam 1 = 81.83 (SICK: no return).
std::string Flaser(const Pose2& p, double t, double range) {
  std::vector<double> ranges(181, range);
  ranges[0] = 0.0;
  ranges[1] = 81.83;
  return testing_support::CarmenFlaser(ranges, p, t);
}
std::string Odom(const Pose2& p, double t) { return testing_support::CarmenOdom(p, t); }

struct ReadBack {
  std::vector<std::string> channels;  // in file order
  std::vector<int64_t> event_utimes;
  std::vector<sensors::LaserScan> laser;
  std::vector<sensors::SonarScan> sonar;
  std::vector<sensors::OdometryMeasurement> odometry;
  std::vector<sensors::GroundTruth> reference;
  std::vector<std::string> errors;
};

template <typename Msg, typename Out>
void Decode(const lcm::LogEvent& ev, std::vector<Out>* out, std::vector<std::string>* errors) {
  Msg msg;
  if (msg.decode(ev.data, 0, ev.datalen) < 0) {
    errors->push_back(ev.channel + ": undecodable");
    return;
  }
  auto back = bridge::FromLcm(msg);
  if (!back) errors->push_back(ev.channel + ": " + back.error());
  else out->push_back(*back);
}

ReadBack Read(const std::string& path, const std::string& id) {
  ReadBack r;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    r.channels.push_back(ev->channel);
    r.event_utimes.push_back(ev->timestamp);
    if (ev->channel == ch::Laser(id)) Decode<laser_scan_t>(*ev, &r.laser, &r.errors);
    else if (ev->channel == ch::Sonar(id)) Decode<sonar_scan_t>(*ev, &r.sonar, &r.errors);
    else if (ev->channel == ch::Odometry(id)) Decode<odometry_t>(*ev, &r.odometry, &r.errors);
    else if (ev->channel == ch::GroundTruth(id)) Decode<ground_truth_t>(*ev, &r.reference, &r.errors);
    else r.errors.push_back("unexpected channel " + ev->channel);
  }
  return r;
}

robot::RobotModel Reference() {
  auto model = io::LoadRobotModel(std::string(SONARFLEET_SOURCE_DIR) + "/config/robots/reference.yaml");
  EXPECT_TRUE(model) << model.error();
  return *model;
}

// The corrected-log pattern (ODOM raw, FLASER corrected, ODOM reset) for three scans.
io::CarmenLog SyntheticLog(Pose2* raw_at_scan2) {
  const Pose2 c0(1, 1, 0), c1(1.5, 1.1, 0.2), c2(2.0, 1.3, 0.5);
  // Raw odometry between scans: arcs of one curvature, so every ODOM-to-ODOM step is an arc.
  const Pose2 step = kinematics::IntegrateArc(Pose2(), 0.45, 0.15);
  std::string t = "PARAM robot_frontlaser_offset 0.0 nohost 0\n";
  t += Odom(Pose2(), 10.0) + Flaser(c0, 10.0, 2.0) + Odom(c0, 0.0);
  t += Odom(c0 * kinematics::IntegrateArc(Pose2(), 0.15, 0.05), 10.4);
  t += Odom(c0 * step, 10.8) + Flaser(c1, 10.8, 2.5) + Odom(c1, 0.0);
  t += Odom(c1 * step, 10.7) + Flaser(c2, 10.7, 3.0) + Odom(c2, 0.0);  // time goes backwards
  *raw_at_scan2 = step * step;
  auto log = io::ParseCarmenLogText(t, "mem");
  EXPECT_TRUE(log) << log.error();
  return log ? *log : io::CarmenLog{};
}

// Options with the reference robot's virtual sonar.
CarmenImportOptions WithReferenceSonar() {
  CarmenImportOptions options;
  options.virtual_sonar = Reference();
  options.kinematics = options.virtual_sonar->kinematics;
  return options;
}

TEST(CarmenImport, SyntheticLogReadsBackThroughTheBridge) {
  testing_support::ScratchDir dir("carmen_import_");
  Pose2 raw2;
  const io::CarmenLog log = SyntheticLog(&raw2);
  CarmenImportOptions options = WithReferenceSonar();
  options.robot_id = "c0";
  auto stats = WriteCarmenAsLcm(log, options, dir.Path("out.lcmlog"));
  ASSERT_TRUE(stats) << stats.error();
  EXPECT_FALSE(std::filesystem::exists(dir.Path("out.lcmlog.partial")));
  EXPECT_EQ(stats->scans, 3);
  EXPECT_EQ(stats->odometry, 4);  // 3 scans + the ODOM line at 10.4
  const ReadBack r = Read(dir.Path("out.lcmlog"), "c0");
  EXPECT_TRUE(r.errors.empty()) << (r.errors.empty() ? "" : r.errors.front());
  const std::vector<std::string> first = {"LASER_c0", "SONAR_c0", "ODOM_c0", "GROUND_TRUTH_c0", "ODOM_c0",
                                          "LASER_c0", "SONAR_c0", "ODOM_c0", "GROUND_TRUTH_c0"};
  ASSERT_GE(r.channels.size(), first.size());
  EXPECT_EQ(std::vector<std::string>(r.channels.begin(), r.channels.begin() + first.size()), first);
  for (size_t i = 1; i < r.event_utimes.size(); ++i) EXPECT_GE(r.event_utimes[i], r.event_utimes[i - 1]) << i;
  ASSERT_EQ(r.laser.size(), 3u);
  ASSERT_EQ(r.odometry.size(), 4u);
  ASSERT_EQ(r.reference.size(), 3u);
  ASSERT_EQ(r.sonar.size(), 3u);
  // Times: raw while they go forward; 10.7 after 10.8 gets one synthesized step.
  EXPECT_EQ(r.laser[0].utime, 10000000);
  EXPECT_EQ(r.odometry[1].utime, 10400000);
  EXPECT_EQ(r.laser[1].utime, 10800000);
  EXPECT_EQ(r.laser[2].utime, 10800000 + 100000);
  // Laser: no reading (0) stays an invalid ray, 81.83 is "no return" = range_max + 1.
  const auto& l = r.laser[1];
  EXPECT_EQ(l.ranges.size(), 181u);
  EXPECT_LT(l.ranges[0], l.range_min_m);
  EXPECT_GT(l.ranges[1], l.range_max_m);
  EXPECT_FLOAT_EQ(l.ranges[90], 2.5f);
  EXPECT_NEAR(l.angle_min_rad, -M_PI / 2, 1e-12);
  // Odometry: raw and leak-free; the reference is the corrected pose.
  const Pose2 odo = geometry::Between(r.odometry[0].pose, r.odometry[3].pose);
  EXPECT_NEAR(odo.x, raw2.x, 1e-5);
  EXPECT_NEAR(odo.y, raw2.y, 1e-5);
  EXPECT_NEAR(odo.theta, raw2.theta, 1e-5);
  EXPECT_NEAR(r.reference[2].pose.x, 2.0, 1e-6);
  EXPECT_NEAR(r.reference[2].pose.theta, 0.5, 1e-6);
  // Ticks re-integrated with the same kinematics give the pose back: the steps are arcs,
  // so the only error is the tick rounding (2 pi 0.04 / 1200 = 0.2 mm per tick).
  kinematics::TickOdometry ticks(options.kinematics);
  for (const auto& o : r.odometry) {
    EXPECT_EQ(o.ticks_per_revolution, 1200);
    ticks.Update(o.left_ticks, o.right_ticks);
  }
  const Pose2 by_ticks = geometry::Between(Pose2(), ticks.pose());
  const Pose2 by_pose = geometry::Between(r.odometry[0].pose, r.odometry[3].pose);
  EXPECT_NEAR(by_ticks.x, by_pose.x, 0.003);
  EXPECT_NEAR(by_ticks.y, by_pose.y, 0.003);
  EXPECT_NEAR(by_ticks.theta, by_pose.theta, 0.003);
  // Virtual sonar: 180 deg laser, so sonars 0, 1 and 7 only. Every return is `range` from
  // the laser at the robot's centre: the front sonar, 0.15 m ahead, reads range - 0.15.
  for (const auto& s : r.sonar) ASSERT_EQ(s.readings.size(), 3u);
  const auto& s1 = r.sonar[1];
  EXPECT_EQ(s1.readings[0].index, 0);
  EXPECT_EQ(s1.readings[0].status, sensors::SonarStatus::kValid);
  EXPECT_NEAR(s1.readings[0].range_m, 2.5 - 0.15, 1e-4);
  EXPECT_EQ(stats->sonar_readings.Get("absent"), 3 * 5);
}

TEST(CarmenImport, ModelLaserOffsetMovesTheLaser) {
  testing_support::ScratchDir dir("carmen_import_");
  Pose2 raw2;
  const io::CarmenLog log = SyntheticLog(&raw2);
  CarmenImportOptions options = WithReferenceSonar();
  options.model_laser_offset = true;
  ASSERT_TRUE(WriteCarmenAsLcm(log, options, dir.Path("o.lcmlog")));
  const ReadBack r = Read(dir.Path("o.lcmlog"), "r0");
  ASSERT_EQ(r.laser.size(), 3u);
  EXPECT_NEAR(r.laser[0].mount.x, 0.05, 1e-9);  // reference.yaml: laser x_m 0.05
  // The returns are now 0.05 m farther ahead: the front sonar reads range - 0.15 + 0.05.
  EXPECT_NEAR(r.sonar[1].readings[0].range_m, 2.5 - 0.10, 1e-4);
  options.virtual_sonar.reset();
  EXPECT_FALSE(WriteCarmenAsLcm(log, options, dir.Path("p.lcmlog")));
}

TEST(CarmenImport, TimesAreStrictlyIncreasingAndCoarseClocksGetAFixedStep) {
  CarmenImportOptions o;
  bool coarse = true;
  auto t = SynthesizeTimes({1.0, 1.0, 2.0, 1.5, 1.6, 2.05, 500.0, 501.0}, o, &coarse);
  EXPECT_FALSE(coarse);
  // Equal raw times get 1 us apart; 1.5 and 1.6 go backwards and 2.05 is still behind the
  // synthesized clock (2.2 s): steps of 0.1 s; 500 and 501 jump more than max_time_gap_s: steps.
  EXPECT_EQ(t, (std::vector<int64_t>{1000000, 1000001, 2000000, 2100000, 2200000, 2300000, 2400000, 2500000}));
  t = SynthesizeTimes({1.0, 0.5, 1.3}, o, &coarse);
  EXPECT_EQ(t, (std::vector<int64_t>{1000000, 1100000, 1300000})) << "raw again once it is ahead";
  auto c = SynthesizeTimes({1.13486e9, 1.13486e9, 1.13486e9, 1.13487e9, 1.13487e9}, o, &coarse);
  EXPECT_TRUE(coarse);
  for (size_t i = 1; i < c.size(); ++i) EXPECT_EQ(c[i] - c[i - 1], 100000);
}

TEST(CarmenImport, BadInputFailsClearlyAndLeavesNoFile) {
  testing_support::ScratchDir dir("carmen_import_");
  const std::string out = dir.Path("out.lcmlog");
  CarmenImportOptions options;
  auto missing = ImportCarmenFile(dir.Path("missing.log"), options, out);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("missing.log: cannot open"), std::string::npos) << missing.error();
  // A truncated gzip file.
  std::string text;
  for (int i = 0; i < 300; ++i) text += Odom(Pose2(0.01 * i, 0, 0), i) + Flaser(Pose2(0.01 * i, 0, 0), i, 2.0);
  const std::string gz = dir.Path("log.gz");
  {
    gzFile f = gzopen(gz.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
    gzclose(f);
  }
  const auto size = std::filesystem::file_size(gz);
  std::filesystem::resize_file(gz, size / 2);
  auto corrupt = ImportCarmenFile(gz, options, out);
  ASSERT_FALSE(corrupt);
  EXPECT_NE(corrupt.error().find("log.gz: read error"), std::string::npos) << corrupt.error();
  // A malformed line names the file and the line.
  dir.Write("bad.log", Odom(Pose2(), 1.0) + "FLASER 181 1 2 3\n");
  auto malformed = ImportCarmenFile(dir.Path("bad.log"), options, out);
  ASSERT_FALSE(malformed);
  EXPECT_NE(malformed.error().find("bad.log:2: FLASER"), std::string::npos) << malformed.error();
  // No scans, an invalid robot id, an unwritable output.
  dir.Write("empty.log", Odom(Pose2(), 1.0));
  EXPECT_FALSE(ImportCarmenFile(dir.Path("empty.log"), options, out));
  options.robot_id = "r_0";
  dir.Write("ok.log", Odom(Pose2(), 1.0) + Flaser(Pose2(), 1.0, 2.0));
  EXPECT_FALSE(ImportCarmenFile(dir.Path("ok.log"), options, out));
  options.robot_id = "r0";
  EXPECT_FALSE(ImportCarmenFile(dir.Path("ok.log"), options, dir.Path("no/such/dir/out.lcmlog")));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(ImportCarmenFile(dir.Path("ok.log"), options, out));
  EXPECT_TRUE(std::filesystem::exists(out));
}

// The real Intel log converts completely: every scan, strictly monotonic per-channel
// times, and every message passes the bridge's own validation.
TEST(CarmenImport, RealIntelLogConvertsCompletely) {
  testing_support::ScratchDir dir("carmen_import_");
  const std::string in = std::string(SONARFLEET_SHARED_DATA_DIR) + "/carmen-corrected/intel-corrected.log.gz";
  auto log = io::LoadCarmenLog(in);
  ASSERT_TRUE(log) << log.error();
  auto stats = WriteCarmenAsLcm(*log, WithReferenceSonar(), dir.Path("intel.lcmlog"));
  ASSERT_TRUE(stats) << stats.error();
  const ReadBack r = Read(dir.Path("intel.lcmlog"), "r0");
  EXPECT_TRUE(r.errors.empty()) << r.errors.size() << " errors, first: " << (r.errors.empty() ? "" : r.errors.front());
  EXPECT_EQ(r.laser.size(), log->scans.size());
  EXPECT_EQ(r.sonar.size(), log->scans.size());
  EXPECT_EQ(r.reference.size(), log->scans.size());
  EXPECT_EQ(static_cast<int64_t>(r.odometry.size()), stats->odometry);
  EXPECT_GE(r.odometry.size(), log->scans.size());
  for (size_t i = 1; i < r.event_utimes.size(); ++i) ASSERT_GE(r.event_utimes[i], r.event_utimes[i - 1]) << i;
  for (size_t i = 1; i < r.laser.size(); ++i) ASSERT_GT(r.laser[i].utime, r.laser[i - 1].utime) << i;
  for (size_t i = 1; i < r.odometry.size(); ++i) ASSERT_GT(r.odometry[i].utime, r.odometry[i - 1].utime) << i;
  // The log spans about 45 minutes; the synthesized clock must not stretch or squeeze it much.
  EXPECT_NEAR(stats->duration_s, 2700, 300);
  // The scan's odometry message is the parser's leak-free odometry at that scan.
  size_t k = 0;
  for (size_t i = 0, o = 0; i < r.channels.size() && k < log->scans.size(); ++i) {
    if (r.channels[i] != "ODOM_r0") continue;
    if (i > 0 && r.channels[i - 1] == "SONAR_r0") {
      EXPECT_NEAR(r.odometry[o].pose.x, log->scans[k].odometry.x, 1e-9);
      ++k;
    }
    ++o;
  }
  EXPECT_EQ(k, log->scans.size());
  // 180 deg laser: 3 of 8 sonars per scan, most of them with an echo indoors.
  EXPECT_EQ(stats->sonar_readings.Get("absent"), 5 * static_cast<int64_t>(log->scans.size()));
  EXPECT_GT(stats->sonar_readings.Get("valid"), 2 * static_cast<int64_t>(log->scans.size()));
}

}  // namespace
}  // namespace sonarfleet::rig
