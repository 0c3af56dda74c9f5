#pragma once
// A time-stamped robot trajectory (map frame), e.g. what `calibration-rig slam
// --trajectory` writes, and the robot's pose at any time in between by interpolation on
// SE(2). Mapping with known poses looks up the pose at each sonar's firing time.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/pose2.h"
#include "core/geometry/stamped_pose.h"
#include "core/grid/grid_geometry.h"

namespace sonarfleet::mapping {


struct TrajectoryOptions {
  // A time between two poses further apart than this is a gap: no pose there
  // (a SLAM front end that lost track, a log with a hole).
  double max_gap_s = 0.5;
  // How far before the first / after the last pose a time may be and still get the
  // end pose (sensor stamps jitter around the trajectory's ends).
  double max_extrapolation_s = 0.05;
};

class Trajectory {
 public:
  Trajectory() = default;
  // `poses` must be in strictly increasing time (asserted).
  explicit Trajectory(std::vector<geometry::StampedPose> poses, const TrajectoryOptions& options = {});

  // The pose at `utime`, interpolated between its neighbours; nullopt outside the
  // trajectory or inside a gap.
  std::optional<geometry::Pose2> At(int64_t utime) const;

  const std::vector<geometry::StampedPose>& poses() const { return poses_; }
  bool empty() const { return poses_.empty(); }
  size_t size() const { return poses_.size(); }
  // Total path length (m) of the positions.
  double LengthM() const;

 private:
  std::vector<geometry::StampedPose> poses_;
  TrajectoryOptions options_;
};

// The grid (cells of resolution_m, aligned to multiples of it) covering the trajectory
// and everything within reach_m of it: where its sensors can have seen.
grid::GridGeometry CoveringGeometry(const Trajectory& trajectory, double reach_m, double resolution_m);

// The poses' positions thinned to one every spacing_m along the path (the first kept):
// the viewpoints of a drive, e.g. for mapping::VisibleMask.
std::vector<Eigen::Vector2d> SpacedPositions(const std::vector<geometry::StampedPose>& poses, double spacing_m);

}  // namespace sonarfleet::mapping
