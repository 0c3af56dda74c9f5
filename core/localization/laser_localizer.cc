#include "core/localization/laser_localizer.h"

namespace sonarfleet::localization {

LaserLocalizer::LaserLocalizer(std::shared_ptr<const SonarRangeTable> free_space,
                               std::shared_ptr<const LaserLikelihoodField> field, const robot::RobotModel& model,
                               const SonarLocalizerOptions& options, uint64_t seed)
    : options_(options), field_(std::move(field)), mcl_(std::move(free_space), model, options.mcl, seed) {
  mcl_.InitializeUniform(options_.mcl.initial_particles);
}

void LaserLocalizer::OnOdometry(const sensors::OdometryMeasurement& odometry) {
  odom_pose_ = odometry.pose;
  if (!have_odometry_) odom_at_update_ = odom_pose_;
  have_odometry_ = true;
}

void LaserLocalizer::OnLaser(const sensors::LaserScan& scan) {
  end_points_ = field_->EndPoints(scan);
  fresh_ = !end_points_.empty();
}

bool LaserLocalizer::Update(int64_t utime) {
  if (!have_odometry_ || !fresh_) return false;
  if (last_update_utime_ < 0) last_update_utime_ = utime - static_cast<int64_t>(options_.update_max_interval_s * 1e6);
  const geometry::Pose2 delta = geometry::Between(odom_at_update_, odom_pose_);
  if (!UpdateDue(options_, delta, utime, last_update_utime_)) return false;
  fresh_ = false;
  mcl_.Predict(delta);
  const LaserLikelihoodField& field = *field_;
  mcl_.CorrectWith([&](const Particle& p, double* fit) {
    return field.LogLikelihood(p.x, p.y, p.theta, end_points_, fit);
  });
  odom_at_update_ = odom_pose_;
  last_update_utime_ = utime;
  return true;
}

}  // namespace sonarfleet::localization
