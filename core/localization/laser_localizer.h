#pragma once
// The laser counterpart of SonarLocalizer, for comparing sonar and laser localization on
// the same runs (seed 000; issue 4 item 1): the same particle filter (SonarMcl: motion
// model, KLD resampling, augmented MCL, localized/lost logic, uniform start over the free
// space of the same table), the same update policy and options, but weighed by the laser
// likelihood field (SonarMcl::CorrectWith) instead of the sonar cone model.
#include <memory>
#include <vector>

#include "core/localization/laser_likelihood_field.h"
#include "core/localization/sonar_localizer.h"

namespace sonarfleet::localization {

class LaserLocalizer {
 public:
  // `free_space` gives the uniform prior and random injection (its robot_cells()), as for
  // the sonar filter; `field` the measurement model. Starts global.
  LaserLocalizer(std::shared_ptr<const SonarRangeTable> free_space, std::shared_ptr<const LaserLikelihoodField> field,
                 const robot::RobotModel& model, const SonarLocalizerOptions& options, uint64_t seed);

  void OnOdometry(const sensors::OdometryMeasurement& odometry);
  // Keeps the latest scan for the next update.
  void OnLaser(const sensors::LaserScan& scan);
  // Runs a filter update with the motion and the latest scan when due at utime (and a
  // scan arrived since the last update). Returns true when it ran.
  bool Update(int64_t utime);

  const MclEstimate& estimate() const { return mcl_.estimate(); }
  const SonarMcl& mcl() const { return mcl_; }

 private:
  SonarLocalizerOptions options_;
  std::shared_ptr<const LaserLikelihoodField> field_;
  SonarMcl mcl_;
  bool have_odometry_ = false, fresh_ = false;
  geometry::Pose2 odom_pose_, odom_at_update_;
  int64_t last_update_utime_ = -1;
  std::vector<Eigen::Vector2f> end_points_;
};

}  // namespace sonarfleet::localization
