#include "calibration-rig/node/carmen_import.h"

#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <set>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::rig {

namespace ch = bridge::channels;
using geometry::Pose2;

namespace {

// One record of the CARMEN log in file order: a scan or an ODOM line.
struct Event {
  bool is_scan = false;
  size_t index = 0;  // into log.scans or log.odometry
  double raw_s = 0.0;
};

// Events in file order. The ODOM line right before a scan with the scan's own odometry is
// dropped: the scan writes that odometry itself, after its sonar.
std::vector<Event> FileOrder(const io::CarmenLog& log) {
  std::vector<Event> events;
  size_t j = 0;
  for (size_t k = 0; k < log.scans.size(); ++k) {
    const auto& scan = log.scans[k];
    for (; j < scan.odometry_before && j < log.odometry.size(); ++j) {
      const bool duplicate = j + 1 == scan.odometry_before && log.odometry[j].pose.x == scan.odometry.x &&
                             log.odometry[j].pose.y == scan.odometry.y &&
                             log.odometry[j].pose.theta == scan.odometry.theta;
      if (!duplicate) events.push_back({false, j, log.odometry[j].timestamp_s});
    }
    events.push_back({true, k, scan.timestamp_s});
  }
  for (; j < log.odometry.size(); ++j) events.push_back({false, j, log.odometry[j].timestamp_s});
  return events;
}

// Encoder ticks from the motion: the arc through both poses, split onto the wheels.
class TickSynthesizer {
 public:
  explicit TickSynthesizer(const kinematics::DiffDriveParams& p) : p_(p) {}
  void Move(const Pose2& from, const Pose2& to) {
    const Pose2 d = geometry::Between(from, to);
    const double dtheta = geometry::NormalizeAngle(d.theta);
    const double chord = std::hypot(d.x, d.y);
    const double half = 0.5 * dtheta;
    const double ds = (d.x >= 0 ? 1.0 : -1.0) * chord * (std::abs(half) > 1e-9 ? half / std::sin(half) : 1.0);
    const double per_m_left = p_.ticks_per_revolution / (2.0 * M_PI * p_.wheel_radius_left_m);
    const double per_m_right = p_.ticks_per_revolution / (2.0 * M_PI * p_.wheel_radius_right_m);
    left_ += (ds - 0.5 * p_.baseline_m * dtheta) * per_m_left;
    right_ += (ds + 0.5 * p_.baseline_m * dtheta) * per_m_right;
  }
  int64_t left() const { return std::llround(left_); }
  int64_t right() const { return std::llround(right_); }

 private:
  kinematics::DiffDriveParams p_;
  double left_ = 0.0, right_ = 0.0;  // cumulative, rounded only on output so nothing drifts
};

// Writes encoded messages; remembers the first failure.
class Writer {
 public:
  explicit Writer(const std::string& path) : log_(path, "w") {}
  bool good() const { return log_.good(); }
  template <typename Msg>
  void Write(const std::string& channel, int64_t utime, const Msg& msg) {
    std::vector<uint8_t> buf(msg.getEncodedSize());
    if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) < 0) {
      failed_ = true;
      return;
    }
    lcm::LogEvent ev;
    ev.eventnum = 0;  // LogFile numbers events itself
    ev.timestamp = utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(buf.size());
    ev.data = buf.data();
    if (log_.writeEvent(&ev) != 0) failed_ = true;
  }
  // Writes msg unless the bridge's own FromLcm rejects it; returns that error or "".
  template <typename Msg>
  std::string Checked(const std::string& channel, int64_t utime, const Msg& msg) {
    auto back = bridge::FromLcm(msg);
    if (!back) return back.error();
    Write(channel, utime, msg);
    return "";
  }
  bool failed() const { return failed_; }

 private:
  lcm::LogFile log_;
  bool failed_ = false;
};

// Motion rate between two poses dt apart (0 for dt <= 0).
kinematics::Twist Rate(const Pose2& a, const Pose2& b, double dt_s) {
  if (!(dt_s > 0)) return {};
  const Pose2 d = geometry::Between(a, b);
  return {d.x / dt_s, geometry::NormalizeAngle(d.theta) / dt_s};
}

const char* StatusName(sensors::SonarStatus s) {
  switch (s) {
    case sensors::SonarStatus::kValid: return "valid";
    case sensors::SonarStatus::kNoEcho: return "no_echo";
    case sensors::SonarStatus::kTooClose: return "too_close";
  }
  return "unknown";
}

}  // namespace

std::vector<int64_t> SynthesizeTimes(const std::vector<double>& raw_s, const CarmenImportOptions& options,
                                     bool* coarse) {
  std::vector<int64_t> t(raw_s.size());
  if (raw_s.empty()) return t;
  const std::set<double> distinct(raw_s.begin(), raw_s.end());
  const bool is_coarse = 2 * distinct.size() < raw_s.size();
  if (coarse) *coarse = is_coarse;
  const int64_t step = std::max<int64_t>(1, std::llround(options.time_step_s * 1e6));
  const int64_t max_gap = std::llround(options.max_time_gap_s * 1e6);
  auto us = [](double s) { return std::isfinite(s) && s > 0 ? std::llround(s * 1e6) : int64_t{0}; };
  t[0] = us(raw_s[0]);
  for (size_t i = 1; i < raw_s.size(); ++i) {
    const int64_t r = us(raw_s[i]);
    if (is_coarse || r < t[i - 1] || r - t[i - 1] > max_gap) t[i] = t[i - 1] + step;
    else t[i] = std::max(r, t[i - 1] + 1);
  }
  return t;
}

Result<CarmenImportStats> WriteCarmenAsLcm(const io::CarmenLog& log, const CarmenImportOptions& options,
                                           const std::string& out_path) {
  using R = Result<CarmenImportStats>;
  const std::string& id = options.robot_id;
  if (!ch::IsValidRobotId(id)) return R::Failure("invalid robot id '" + id + "' (want [A-Za-z0-9-]{1,32})");
  if (log.scans.empty()) return R::Failure("the log has no laser scans");
  const robot::RobotModel* model = options.virtual_sonar ? &*options.virtual_sonar : nullptr;
  if (options.model_laser_offset && (model == nullptr || !model->laser))
    return R::Failure("model_laser_offset needs a robot model with a laser");
  std::vector<sensors::VirtualSonarMount> mounts;
  if (model)
    for (const auto& m : model->sonar.mounts) mounts.push_back({m.index, m.pose});

  const std::vector<Event> events = FileOrder(log);
  std::vector<double> raw;
  raw.reserve(events.size());
  for (const auto& e : events) raw.push_back(e.raw_s);
  CarmenImportStats stats;
  const std::vector<int64_t> utimes = SynthesizeTimes(raw, options, &stats.coarse_timestamps);

  const std::string partial = out_path + ".partial";
  std::string error;
  {
    Writer out(partial);
    if (!out.good()) return R::Failure(out_path + ": cannot write");
    TickSynthesizer ticks(options.kinematics);
    bool have_odometry = false, have_reference = false;
    Pose2 last_odometry, last_reference;
    int64_t last_odometry_utime = 0, last_reference_utime = 0;
    auto write_odometry = [&](const Pose2& pose, int64_t utime) {
      sensors::OdometryMeasurement m;
      m.utime = utime;
      if (have_odometry) {
        ticks.Move(last_odometry, pose);
        const auto rate = Rate(last_odometry, pose, (utime - last_odometry_utime) * 1e-6);
        m.v_mps = rate.v_mps;
        m.omega_radps = rate.omega_radps;
      }
      m.left_ticks = ticks.left();
      m.right_ticks = ticks.right();
      m.ticks_per_revolution = options.kinematics.ticks_per_revolution;
      m.pose = pose;
      if (std::string e = out.Checked(ch::Odometry(id), utime, bridge::ToLcm(m, id)); !e.empty()) return e;
      have_odometry = true;
      last_odometry = pose;
      last_odometry_utime = utime;
      ++stats.odometry;
      return std::string();
    };
    for (size_t i = 0; i < events.size() && error.empty(); ++i) {
      const Event& e = events[i];
      const int64_t utime = utimes[i];
      stats.times_synthesized += utime != std::llround(e.raw_s * 1e6);
      if (!e.is_scan) {
        if (std::string err = write_odometry(log.odometry[e.index].pose, utime); !err.empty())
          error = "ODOM " + std::to_string(e.index) + " (t=" + std::to_string(e.raw_s) + "): " + err;
        continue;
      }
      const io::CarmenScan& s = log.scans[e.index];
      const std::string where = "scan " + std::to_string(e.index) + " (t=" + std::to_string(e.raw_s) + "): ";
      if (s.ranges_m.size() > static_cast<size_t>(laser_scan_t::MAX_NUM_RANGES)) {
        error = where + "more than " + std::to_string(laser_scan_t::MAX_NUM_RANGES) + " ranges";
        break;
      }
      sensors::LaserScan laser;
      laser.utime = utime;
      laser.angle_min_rad = s.angle_min_rad;
      laser.angle_increment_rad = s.angle_increment_rad;
      laser.range_min_m = options.laser_min_range_m;
      laser.range_max_m = s.max_range_m > 0 ? s.max_range_m : options.flaser_max_range_m;
      laser.mount = options.model_laser_offset ? model->laser->pose : s.laser_offset;
      laser.ranges.reserve(s.ranges_m.size());
      for (float r : s.ranges_m) {
        // No return (the SICK's 81.83) as range_max + 1, as laser_scan_t says; invalid rays stay 0.
        laser.ranges.push_back(r >= laser.range_max_m ? static_cast<float>(laser.range_max_m + 1.0)
                                                      : (r < laser.range_min_m ? 0.0f : r));
      }
      std::string err = out.Checked(ch::Laser(id), utime, bridge::ToLcm(laser, id));
      if (err.empty()) ++stats.scans;
      if (err.empty() && model) {
        const sensors::SonarScan sonar =
            sensors::VirtualSonarScan(laser, mounts, model->sonar.model, options.virtual_sonar_options);
        for (const auto& r : sonar.readings) stats.sonar_readings.Increment(StatusName(r.status));
        stats.sonar_readings.Increment("absent", static_cast<int64_t>(mounts.size() - sonar.readings.size()));
        err = out.Checked(ch::Sonar(id), utime, bridge::ToLcm(sonar, id));
        if (err.empty()) ++stats.sonar_scans;
      }
      if (err.empty()) err = write_odometry(s.odometry, utime);
      if (err.empty()) {
        sensors::GroundTruth reference;
        reference.utime = utime;
        reference.pose = s.logged_pose;
        if (have_reference) {
          const auto rate = Rate(last_reference, s.logged_pose, (utime - last_reference_utime) * 1e-6);
          reference.v_mps = rate.v_mps;
          reference.omega_radps = rate.omega_radps;
        }
        err = out.Checked(ch::GroundTruth(id), utime, bridge::ToLcm(reference, id));
      }
      if (!err.empty()) {
        error = where + err;
        break;
      }
      have_reference = true;
      last_reference = s.logged_pose;
      last_reference_utime = utime;
    }
    if (error.empty() && out.failed()) error = out_path + ": write error";
  }  // closes the file
  if (error.empty() && std::rename(partial.c_str(), out_path.c_str()) != 0)
    error = out_path + ": cannot rename " + partial;
  if (!error.empty()) {
    std::remove(partial.c_str());
    return R::Failure(error);
  }
  stats.duration_s = (utimes.back() - utimes.front()) * 1e-6;
  return stats;
}

Result<CarmenImportStats> ImportCarmenFile(const std::string& in_path, const CarmenImportOptions& options,
                                           const std::string& out_path) {
  auto log = io::LoadCarmenLog(in_path);
  if (!log) return Result<CarmenImportStats>::Failure(log.error());
  return WriteCarmenAsLcm(*log, options, out_path);
}

}  // namespace sonarfleet::rig
