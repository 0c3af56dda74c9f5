#pragma once
// Wheel-kinematics calibration of a differential-drive robot: left/right wheel radii and
// baseline from encoder tick increments against a reference motion (the laser SLAM
// trajectory), by least squares on the diff-drive model (seed 000 IV; Antonelli et al.
// 2005's two linear steps as the starting point, then Gauss-Newton on all three).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/encoder_track.h"
#include "core/common/result.h"
#include "core/kinematics/diff_drive.h"

namespace sonarfleet::calibration {

struct KinematicCalibrationOptions {
  double segment_s = 10.0;             // reference motion compared over segments this long
  double min_translation_m = 0.05;     // a segment moving less than this...
  double min_rotation_rad = 0.1;       // ...and turning less than this is rejected (no motion)
  double max_encoder_gap_s = 0.2;      // encoder samples farther apart break a segment
  double outlier_sigmas = 4.0;         // segments with a larger normalized residual are dropped
  // Observability: the data must contain this much turning and this much driving.
  double min_total_rotation_rad = 6.0;
  double min_total_translation_m = 2.0;
  int min_segments = 6;
  int iterations = 8;                  // Gauss-Newton iterations after the linear start
};

struct KinematicCalibration {
  kinematics::DiffDriveParams params;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // (r_left, r_right, baseline), m^2
  double std_wheel_radius_left_m = 0.0;
  double std_wheel_radius_right_m = 0.0;
  double std_baseline_m = 0.0;
  int num_segments = 0;           // used
  int num_rejected_still = 0;     // too little motion
  int num_rejected_gap = 0;       // encoder or reference gap
  int num_rejected_outlier = 0;   // residual beyond outlier_sigmas
  double residual_rms_m = 0.0;    // position residual per segment
  double residual_rms_rad = 0.0;  // heading residual per segment
  double total_rotation_rad = 0.0;
  double total_translation_m = 0.0;
};

// `reference`: poses of the base in any fixed frame, in time order (the trajectory file);
// `encoders`: cumulative ticks in time order; `nominal` gives ticks_per_revolution and
// the starting point. Fails with the reason when there are too few usable segments or
// the motion cannot constrain a parameter (no turning, no driving).
Result<KinematicCalibration> CalibrateKinematics(const std::vector<geometry::StampedPose>& reference,
                                                 const std::vector<EncoderSample>& encoders,
                                                 const kinematics::DiffDriveParams& nominal,
                                                 const KinematicCalibrationOptions& options);

}  // namespace sonarfleet::calibration
