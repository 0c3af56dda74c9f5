#include "agents/node/replay.h"

#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <sonarfleet/odometry_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"

namespace sonarfleet::agents {

namespace ch = bridge::channels;

namespace {

// Decodes a logged message and converts it; counts and skips what fails.
template <typename Msg, typename Out>
bool DecodeEvent(const lcm::LogEvent& ev, ReplayStats* stats, Out* out) {
  Msg msg;
  if (msg.decode(ev.data, 0, ev.datalen) < 0) {
    stats->rejected.Increment("undecodable");
    return false;
  }
  auto converted = bridge::FromLcm(msg);
  if (!converted) {
    stats->rejected.Increment("malformed");
    return false;
  }
  *out = *converted;
  return true;
}

}  // namespace

Result<ReplayStats> ReplayLocalization(const std::string& log_path, const std::string& robot_id,
                                       std::shared_ptr<const localization::SonarRangeTable> table,
                                       const robot::RobotModel& model,
                                       const localization::SonarLocalizerOptions& options, uint64_t seed,
                                       const std::string& trajectory_path, int64_t start_utime,
                                       const std::optional<geometry::Pose2>& initial_pose) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) return Result<ReplayStats>::Failure(log_path + ": cannot open LCM log");
  std::FILE* out = trajectory_path.empty() ? nullptr : std::fopen(trajectory_path.c_str(), "w");
  if (out == nullptr && !trajectory_path.empty())
    return Result<ReplayStats>::Failure(trajectory_path + ": cannot write trajectory");
  if (out != nullptr)
    std::fprintf(out, "# timestamp_s x_m y_m theta_rad localized  (fleet-agent --replay %s, robot %s, seed %llu)\n",
               log_path.c_str(), robot_id.c_str(), static_cast<unsigned long long>(seed));
  localization::SonarLocalizer localizer(std::move(table), model, options, seed);
  if (initial_pose) localizer.mcl().InitializeGaussian(*initial_pose, {0.1, 0.1, 3.0 * M_PI / 180.0}, options.mcl.max_particles);
  const std::string odom_channel = ch::Odometry(robot_id), sonar_channel = ch::Sonar(robot_id);
  ReplayStats stats;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++stats.events;
    int64_t utime = -1;
    if (ev->channel == odom_channel) {
      sensors::OdometryMeasurement m;
      if (!DecodeEvent<odometry_t>(*ev, &stats, &m) || m.utime < start_utime) continue;
      localizer.OnOdometry(m);
      utime = m.utime;
    } else if (ev->channel == sonar_channel) {
      sensors::SonarScan m;
      if (!DecodeEvent<sonar_scan_t>(*ev, &stats, &m) || m.utime < start_utime) continue;
      localizer.OnSonar(m);
      utime = m.utime;
    } else {
      continue;
    }
    // Updates are decided at odometry times, as the live agent does at its ticks.
    const int audits_before = localizer.audit_counts().audits;
    if (ev->channel != odom_channel || !localizer.Update(utime)) continue;
    const auto& e = localizer.estimate();
    if (localizer.audit_counts().audits != audits_before) {
      const auto& a = localizer.last_audit();
      std::fprintf(stderr, "fleet-agent --replay: t=%.2f s audit over %.1f m (%d readings): estimate (%.2f, %.2f, %.0f deg) %.1f",
                   utime * 1e-6, a.history_m, a.readings, a.estimate.x, a.estimate.y, a.estimate.theta * 180.0 / M_PI,
                   a.estimate_log_likelihood);
      if (a.rival)
        std::fprintf(stderr, ", rival (%.2f, %.2f, %.0f deg) %.1f, margin %.1f", a.rival->x, a.rival->y,
                     a.rival->theta * 180.0 / M_PI, a.rival_log_likelihood, a.margin());
      std::fprintf(stderr, " -> %s\n", e.state == localization::MclState::kLocalized ? "localized" : "not localized");
    }
    const bool localized = e.state == localization::MclState::kLocalized;
    ++stats.updates;
    stats.localized_updates += localized;
    stats.trajectory.push_back({utime, e.pose, localized});
    if (out != nullptr)
      std::fprintf(out, "%.6f %.4f %.4f %.5f %d\n", utime * 1e-6, e.pose.x, e.pose.y, e.pose.theta, localized ? 1 : 0);
  }
  if (out != nullptr) std::fclose(out);
  return stats;
}

}  // namespace sonarfleet::agents
