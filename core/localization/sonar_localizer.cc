#include "core/localization/sonar_localizer.h"

#include <cmath>

namespace sonarfleet::localization {

bool UpdateDue(const SonarLocalizerOptions& o, const geometry::Pose2& delta, int64_t utime,
               int64_t last_update_utime) {
  return std::hypot(delta.x, delta.y) >= o.update_min_travel_m || std::abs(delta.theta) >= o.update_min_rotation_rad ||
         (utime - last_update_utime) * 1e-6 >= o.update_max_interval_s;
}

SonarLocalizer::SonarLocalizer(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
                               const SonarLocalizerOptions& options, uint64_t seed)
    : options_(options), mcl_(std::move(table), model, options.mcl, seed) {
  mcl_.InitializeUniform(options_.mcl.initial_particles);
}

void SonarLocalizer::OnOdometry(const sensors::OdometryMeasurement& odometry) {
  odom_pose_ = odometry.pose;
  if (!have_odometry_) odom_at_update_ = odom_pose_;
  have_odometry_ = true;
}

void SonarLocalizer::OnSonar(const sensors::SonarScan& scan) {
  for (const auto& r : scan.readings) fresh_[r.index] = {r.index, r.range_m, r.status == sensors::SonarStatus::kValid};
}

bool SonarLocalizer::Update(int64_t utime) {
  if (!have_odometry_ || fresh_.empty()) return false;
  if (last_update_utime_ < 0) last_update_utime_ = utime - static_cast<int64_t>(options_.update_max_interval_s * 1e6);
  const geometry::Pose2 delta = geometry::Between(odom_at_update_, odom_pose_);
  if (!UpdateDue(options_, delta, utime, last_update_utime_)) return false;
  std::vector<SonarObservation> obs;
  obs.reserve(fresh_.size());
  for (const auto& [index, o] : fresh_) obs.push_back(o);
  fresh_.clear();
  mcl_.Predict(delta);
  mcl_.Correct(obs);
  odom_at_update_ = odom_pose_;
  last_update_utime_ = utime;
  return true;
}

}  // namespace sonarfleet::localization
