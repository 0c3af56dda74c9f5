#pragma once
// SonarMcl fed by a robot's raw data streams: odometry (dead-reckoned poses) and sonar
// scans, with the update policy of AMCL (update after enough motion, or after a while
// standing still). Shared by fleet-agent, its offline replay and the simulation
// experiments, so they all localize the same way.
#include <map>
#include <memory>

#include "core/localization/sonar_mcl.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::localization {

struct SonarLocalizerOptions {
  double update_min_travel_m = 0.05;  // update after this much motion...
  double update_min_rotation_rad = 0.05;
  double update_max_interval_s = 0.5;  // ...or this much time
  MclOptions mcl;
};

// AMCL's update policy: due when the odometry moved update_min_travel_m or turned
// update_min_rotation_rad since the last update (`delta`), or update_max_interval_s after it.
bool UpdateDue(const SonarLocalizerOptions& policy, const geometry::Pose2& delta, int64_t utime,
               int64_t last_update_utime);

class SonarLocalizer {
 public:
  // Starts global: particles uniform over the map (no initial guess).
  SonarLocalizer(std::shared_ptr<const SonarRangeTable> table, const robot::RobotModel& model,
                 const SonarLocalizerOptions& options, uint64_t seed);

  void OnOdometry(const sensors::OdometryMeasurement& odometry);
  void OnSonar(const sensors::SonarScan& scan);
  // Runs a filter update with the motion and the freshest reading of each sonar since the
  // last one, when due at utime. Returns true when it ran.
  bool Update(int64_t utime);

  const MclEstimate& estimate() const { return mcl_.estimate(); }
  const SonarMcl& mcl() const { return mcl_; }
  SonarMcl& mcl() { return mcl_; }

 private:
  SonarLocalizerOptions options_;
  SonarMcl mcl_;
  bool have_odometry_ = false;
  geometry::Pose2 odom_pose_, odom_at_update_;
  int64_t last_update_utime_ = -1;
  std::map<int, SonarObservation> fresh_;
};

}  // namespace sonarfleet::localization
