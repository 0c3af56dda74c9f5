#include "calibration-rig/node/slam_reference.h"

#include <algorithm>
#include <optional>

#include "calibration-rig/node/calibrate_command.h"
#include "core/slam/trajectory_metrics.h"

namespace sonarfleet::rig {

slam::SlamFrontEndOptions CalibrationSlamOptions() {
  slam::SlamFrontEndOptions o;
  o.matcher.observed_endpoints_only = true;
  o.matcher.prior_translation_weight = 2000.0;
  return o;
}

slam::SlamFrontEndOptions SurveySlamOptions() {
  slam::SlamFrontEndOptions o = CalibrationSlamOptions();
  o.matcher.prior_translation_weight = 20000.0;
  o.matcher.prior_rotation_weight = 20000.0;
  return o;
}

SlamReferenceOptions SurveySlamReferenceOptions() {
  SlamReferenceOptions o;
  o.slam = SurveySlamOptions();
  o.walls_rigid_only = true;
  return o;
}

slam::LoopCloserOptions RigLoopCloserOptions() {
  slam::LoopCloserOptions o;
  o.min_score = 0.7;
  o.max_search_radius_m = 1.5;
  o.max_search_window_m = 1.0;
  o.loop_sigma_m = 0.1;
  return o;
}

std::vector<geometry::StampedPose> SlamReference(const std::vector<sensors::LaserScan>& scans,
                                                  const std::vector<sensors::OdometryMeasurement>& odometry,
                                                  const SlamReferenceOptions& options, SlamReferenceStats* stats) {
  std::vector<geometry::StampedPose> out;
  if (odometry.empty()) return out;
  slam::SlamFrontEnd slam(options.slam);
  std::optional<slam::LoopCloser> closer;
  if (options.loop_closure) closer.emplace(options.loop);
  size_t k = 0;  // odometry[k].utime <= scan time < odometry[k + 1].utime
  for (const auto& scan : scans) {
    if (scan.utime < odometry.front().utime) continue;
    while (k + 1 < odometry.size() && odometry[k + 1].utime <= scan.utime) ++k;
    geometry::Pose2 odom = odometry[k].pose;
    if (k + 1 < odometry.size()) {
      const double span = static_cast<double>(odometry[k + 1].utime - odometry[k].utime);
      const double t = span > 0 ? (scan.utime - odometry[k].utime) / span : 0.0;
      odom = geometry::Interpolate(odometry[k].pose, odometry[k + 1].pose, std::clamp(t, 0.0, 1.0));
    }
    ++stats->scans;
    auto u = slam.AddScan(scan, odom);
    if (!u) {
      ++stats->failed;
      continue;
    }
    stats->degenerate += u->degenerate;
    stats->poor += u->poor;
    if (closer)
      closer->AddScan(u->pose, u->covariance, slam.ScanPoints(scan, nullptr), scan.mount.translation(), u->degenerate);
    out.push_back({scan.utime, {u->pose.x, u->pose.y, geometry::NormalizeAngle(u->pose.theta)}});
  }
  if (closer) {
    closer->Finish();
    const std::vector<geometry::Pose2> corrected = closer->CorrectedPoses();
    for (size_t i = 0; i < out.size(); ++i)
      out[i].pose = {corrected[i].x, corrected[i].y, geometry::NormalizeAngle(corrected[i].theta)};
    stats->loop = closer->stats();
  }
  if (!out.empty()) stats->first_scan_pose = out.front().pose;
  if (!options.refine_on_walls || out.empty()) return out;
  std::vector<geometry::StampedPose> refined = calibration::RefineTrajectoryOnWalls(scans, out, options.walls, &stats->walls);
  if (refined.size() != out.size()) return out;  // not expected: the refinement keeps every pose
  stats->first_scan_pose = refined.front().pose;
  if (!options.walls_rigid_only) return refined;
  std::vector<geometry::Pose2> est, ref;
  for (size_t i = 0; i < out.size(); ++i) est.push_back(out[i].pose), ref.push_back(refined[i].pose);
  const auto align = slam::AlignPositions(est, ref);
  if (!align) return refined;
  for (auto& p : out) {
    const geometry::Pose2 moved = *align * p.pose;
    p.pose = {moved.x, moved.y, geometry::NormalizeAngle(moved.theta)};
  }
  return out;
}

Result<RigSlamResult> SlamReferenceFromLog(const std::string& log_path, const std::string& robot_id,
                                           const kinematics::DiffDriveParams& kinematics,
                                           const SlamReferenceOptions& options, const geometry::Pose2& start) {
  auto log = ReadCalibrationLog(log_path, robot_id);
  if (!log) return Result<RigSlamResult>::Failure(log.error());
  if (log->input.encoders.empty())
    return Result<RigSlamResult>::Failure(log_path + ": no odometry of robot '" + robot_id + "'");
  if (log->input.scans.empty())
    return Result<RigSlamResult>::Failure(log_path + ": no laser scans of robot '" + robot_id + "'");
  std::vector<sensors::OdometryMeasurement> odometry;
  for (const auto& p : calibration::IntegrateEncoders(log->input.encoders, kinematics)) {
    sensors::OdometryMeasurement m;
    m.utime = p.utime;
    m.pose = p.pose;
    odometry.push_back(m);
  }
  RigSlamResult r;
  r.rejected_messages = log->rejected.Total();
  r.trajectory = SlamReference(log->input.scans, odometry, options, &r.stats);
  if (r.trajectory.empty()) return Result<RigSlamResult>::Failure(log_path + ": no scan could be matched");
  const geometry::Pose2 map_from_slam = start * r.stats.first_scan_pose.Inverse();
  for (auto& p : r.trajectory) {
    const geometry::Pose2 w = map_from_slam * p.pose;
    p.pose = {w.x, w.y, geometry::NormalizeAngle(w.theta)};
  }
  return r;
}

}  // namespace sonarfleet::rig
