#include "calibration-rig/node/slam_inputs.h"

#include <algorithm>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/laser_scan_t.hpp>
#include <sonarfleet/odometry_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/robot_id.h"
#include "core/io/carmen_log.h"

namespace sonarfleet::rig {
namespace {

// Decodes and converts one logged message; false (counted by the caller) when either fails.
template <typename Msg, typename Out>
bool DecodeEvent(const lcm::LogEvent& ev, Out* out) {
  Msg msg;
  if (msg.decode(ev.data, 0, ev.datalen) < 0) return false;
  auto converted = bridge::FromLcm(msg);
  if (!converted) return false;
  *out = std::move(*converted);
  return true;
}

}  // namespace

Result<std::vector<SlamInputScan>> LoadCarmenScans(const std::string& path) {
  auto log = io::LoadCarmenLog(path);
  if (!log) return Result<std::vector<SlamInputScan>>::Failure(log.error());
  if (log->scans.empty()) return Result<std::vector<SlamInputScan>>::Failure(path + ": no laser scans in the log");
  const bool has_odometry = !log->odometry.empty();
  std::vector<SlamInputScan> out;
  out.reserve(log->scans.size());
  for (const auto& s : log->scans) {
    SlamInputScan in;
    in.timestamp_s = s.timestamp_s;
    in.scan.utime = static_cast<int64_t>(s.timestamp_s * 1e6);
    in.scan.angle_min_rad = s.angle_min_rad;
    in.scan.angle_increment_rad = s.angle_increment_rad;
    in.scan.range_min_m = 0.0;
    in.scan.range_max_m = s.max_range_m;  // 0 = not given: the front end's own limit applies
    in.scan.ranges = s.ranges_m;
    in.scan.mount = s.laser_offset;
    if (has_odometry) in.odometry = s.odometry;
    in.reference = s.logged_pose;
    out.push_back(std::move(in));
  }
  return out;
}

Result<std::vector<SlamInputScan>> LoadLcmScans(const std::string& path, const std::string& robot_id,
                                                int* rejected) {
  using Out = Result<std::vector<SlamInputScan>>;
  if (!IsValidRobotId(robot_id)) return Out::Failure("invalid robot id '" + robot_id + "'");
  lcm::LogFile log(path, "r");
  if (!log.good()) return Out::Failure(path + ": cannot open LCM log");
  const std::string laser_channel = bridge::channels::Laser(robot_id);
  const std::string odom_channel = bridge::channels::Odometry(robot_id);
  std::vector<sensors::LaserScan> scans;
  std::vector<sensors::OdometryMeasurement> odom;
  int bad = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == laser_channel) {
      sensors::LaserScan s;
      if (DecodeEvent<laser_scan_t>(*ev, &s)) scans.push_back(std::move(s));
      else ++bad;
    } else if (ev->channel == odom_channel) {
      sensors::OdometryMeasurement o;
      if (DecodeEvent<odometry_t>(*ev, &o)) odom.push_back(o);
      else ++bad;
    }
  }
  if (rejected != nullptr) *rejected = bad;
  if (scans.empty()) return Out::Failure(path + ": no " + laser_channel + " messages");
  std::stable_sort(odom.begin(), odom.end(), [](const auto& a, const auto& b) { return a.utime < b.utime; });
  std::vector<SlamInputScan> out;
  for (auto& s : scans) {
    SlamInputScan in;
    in.timestamp_s = s.utime * 1e-6;
    if (!odom.empty()) {
      auto it = std::lower_bound(odom.begin(), odom.end(), s.utime,
                                 [](const auto& o, int64_t t) { return o.utime < t; });
      if (it == odom.begin() && it->utime > s.utime) continue;  // before any odometry
      if (it == odom.end()) {
        in.odometry = odom.back().pose;
      } else if (it->utime == s.utime || it == odom.begin()) {
        in.odometry = it->pose;
      } else {
        const auto& a = *(it - 1);
        const double t = static_cast<double>(s.utime - a.utime) / static_cast<double>(it->utime - a.utime);
        in.odometry = geometry::Interpolate(a.pose, it->pose, t);
      }
    }
    in.scan = std::move(s);
    out.push_back(std::move(in));
  }
  return out;
}

}  // namespace sonarfleet::rig
