#pragma once
// Time-stamped poses and encoder counts, the raw material of both calibrations: the
// reference motion (laser SLAM trajectory) and the dead reckoning recomputed from
// encoder ticks with any set of kinematic parameters.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/geometry/stamped_pose.h"
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::calibration {

struct EncoderSample {
  int64_t utime = 0;
  int64_t left_ticks = 0;  // cumulative counts
  int64_t right_ticks = 0;
};

// Dead reckoning from the encoder samples (in time order) with `params`, starting at
// the identity. One pose per sample.
std::vector<geometry::StampedPose> IntegrateEncoders(const std::vector<EncoderSample>& samples,
                                         const kinematics::DiffDriveParams& params);

// Pose at `utime` interpolated on SE(2) between the two samples around it (`track` in
// time order). nullopt outside the track or when the two samples are more than
// max_gap_us apart.
std::optional<geometry::Pose2> InterpolatePose(const std::vector<geometry::StampedPose>& track, int64_t utime,
                                               int64_t max_gap_us);

// Cumulative ticks at `utime`, linearly interpolated (as doubles); nullopt outside the
// samples or across a gap longer than max_gap_us.
std::optional<Eigen::Vector2d> InterpolateTicks(const std::vector<EncoderSample>& samples, int64_t utime,
                                                int64_t max_gap_us);

}  // namespace sonarfleet::calibration
