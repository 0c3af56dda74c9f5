#pragma once
// Laser SLAM front end (issue 3 item 1): scan-to-map matching against a multi-resolution
// occupancy grid that it keeps, with odometry as a prior when there is one and a
// constant-velocity prediction when there is not. Each scan returns the pose, its
// covariance and quality flags; degenerate or poorly matched scans are reported, never
// hidden. Pure core: no clocks, no I/O.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/pose2.h"
#include "core/sensors/measurements.h"
#include "core/slam/multires_grid.h"
#include "core/slam/scan_matcher.h"

namespace sonarfleet::slam {

struct SlamFrontEndOptions {
  MultiResolutionGridOptions map;
  ScanMatcherOptions matcher;                // search window used with an odometry prior
  // Without odometry the constant-velocity prediction is worse: a wider search.
  double no_odometry_linear_window_m = 1.0;
  double no_odometry_angular_window_rad = 0.87;  // 50 deg: keyframed logs turn 15-20 deg per scan, unevenly
  double no_odometry_prior_sigma_m = 0.4;
  double no_odometry_prior_sigma_rad = 0.25;
  double min_range_m = 0.1;                  // beams outside [min, max] (and the scan's own) are dropped
  double max_range_m = 49.0;                 // keeps every real return of the logs (ACES writes 50.0 for none)
  // Hector's map update thresholds: integrate a scan only after this much motion.
  double map_update_distance_m = 0.4;
  double map_update_angle_rad = 0.9;
  // A poor match (points on free space) with an odometry prior takes the prior instead.
  bool fall_back_to_odometry_when_poor = true;
};

struct SlamUpdate {
  geometry::Pose2 pose;                                  // robot in the map frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // (x, y, theta)
  geometry::Pose2 prior;                                 // the prediction the match started from
  double score = 0;                                      // ScanMatch::score
  int iterations = 0;
  int num_points = 0;          // valid beams used
  int beams_rejected = 0;      // NaN, out of range, no return
  bool degenerate = false;     // ScanMatch::degenerate: the map does not constrain the pose
  bool poor = false;           // ScanMatch::poor
  bool used_fallback = false;  // pose is the odometry prediction, not the match
  bool map_updated = false;
  bool first = false;          // the first scan seeds the map (no match)
};

class SlamFrontEnd {
 public:
  explicit SlamFrontEnd(const SlamFrontEndOptions& options = {});

  // Adds one scan. `odometry` is the raw odometry pose at the scan (any fixed frame);
  // give it for every scan or for none. Fails, changing nothing, on a non-finite
  // odometry pose or beam geometry.
  Result<SlamUpdate> AddScan(const sensors::LaserScan& scan, const std::optional<geometry::Pose2>& odometry);

  const MultiResolutionGrid& map() const { return map_; }
  const geometry::Pose2& pose() const { return pose_; }
  int num_scans() const { return num_scans_; }
  int num_degenerate() const { return num_degenerate_; }
  int num_poor() const { return num_poor_; }
  int num_map_updates() const { return map_.num_integrated(); }
  int num_map_refused() const { return map_.num_refused(); }  // scans beyond the map's maximum extent

  // Valid endpoints of a scan in the robot frame (laser mount applied); counts the others.
  std::vector<Eigen::Vector2d> ScanPoints(const sensors::LaserScan& scan, int* rejected) const;

 private:
  SlamFrontEndOptions options_;
  ScanMatcher matcher_;
  ScanMatcher wide_matcher_;
  MultiResolutionGrid map_;
  geometry::Pose2 pose_;
  geometry::Pose2 previous_pose_;
  geometry::Pose2 last_map_pose_;
  std::optional<geometry::Pose2> last_odometry_;
  int num_scans_ = 0;
  int num_degenerate_ = 0;
  int num_poor_ = 0;
};

}  // namespace sonarfleet::slam
