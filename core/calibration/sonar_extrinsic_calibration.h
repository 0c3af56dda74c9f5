#pragma once
// Sonar extrinsic calibration against laser lines, seed 000 IV eq. (1)-(8): for one sonar,
// Gauss-Newton on SE(2) of e = n_l . (X (+) p) - d, where X is the sonar's pose in the
// base frame, p the echo point in the sonar's own frame and (n_l, d) the laser line the
// echo came from (base frame, same instant), with a Cauchy kernel since specular echoes
// are outliers. Each sonar is calibrated on its own from a coarse guess.
//
// The echo point: a sonar hears the nearest surface inside its cone that faces it within
// the critical angle. For a wall whose normal is within the half-angle of the axis that is
// the foot of the perpendicular (range = distance to the wall, independent of the axis);
// beyond it, up to half-angle + critical angle, the echo comes along the cone's edge. So
// the wall directions that pass the cone's edges are what fixes the axis direction.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/line_extraction.h"
#include "core/common/result.h"
#include "core/geometry/pose2.h"

namespace sonarfleet::calibration {

// One valid sonar reading and the laser lines around the robot at that instant.
struct SonarObservation {
  int sonar_index = 0;
  int64_t utime = 0;
  double range_m = 0.0;
  std::vector<Line2> lines;  // base frame at the sonar's firing time
};

struct SonarCalibrationOptions {
  double half_angle_rad = 15.0 * M_PI / 180.0;      // cone (config/robots sonar.half_angle_deg)
  double critical_angle_rad = 30.0 * M_PI / 180.0;  // direct echoes up to this incidence
  double grazing_margin_rad = 8.0 * M_PI / 180.0;   // readings this close to the critical angle are not used
  double range_noise_std_m = 0.003;                 // reading noise: this...
  double range_noise_std_per_m = 0.004;             // ...plus this per metre
  double line_extension_m = 0.2;   // echo point may lie this far beyond the laser-seen extent
  double cauchy_sigmas = 1.5;      // Cauchy kernel scale in reading standard deviations
  double initial_scale_m = 0.3;    // kernel scale of the first iteration, shrunk each iteration
  double gate_scales = 3.0;        // residuals beyond this many kernel scales are left out
  int max_iterations = 60;
  double max_step_m = 0.05;             // trust region of one Gauss-Newton step
  double max_step_rad = 3.0 * M_PI / 180.0;
  double converged_step = 1e-5;    // |dx| (m, rad) below which the solution has converged
  int min_readings = 40;           // fewer associated readings: "no wall seen"
  double max_std_position_m = 0.01;    // refuse when the data constrain the pose worse
  double max_std_theta_rad = 0.5 * M_PI / 180.0;
};

struct SonarCalibration {
  int index = 0;
  geometry::Pose2 pose;  // base frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // (x, y, theta) in the base frame
  double std_x_m = 0.0;
  double std_y_m = 0.0;
  double std_theta_rad = 0.0;
  int num_observations = 0;  // given
  int num_associated = 0;    // readings whose cone points at a laser line
  int num_inliers = 0;       // used at the end (within the gate)
  int num_edge = 0;          // of those, echoes along the cone's edge (they fix the angle)
  double rms_error_m = 0.0;  // of the inliers
  int iterations = 0;
};

// The echo a sonar at `sonar` (base frame) would get from `line`; nullopt when the line
// is behind it, outside the cone plus critical angle, or (beyond the extension) outside
// the segment the laser saw.
struct EchoPrediction {
  double range_m = 0.0;
  double ray_offset_rad = 0.0;  // direction of the echo in the sonar frame (0 = on the axis)
  bool edge = false;            // along the cone's edge
};
std::optional<EchoPrediction> PredictEcho(const geometry::Pose2& sonar, const Line2& line,
                                          const SonarCalibrationOptions& options);

// Calibrates sonar `index` from the observations with that index, starting at `guess`.
// Fails with the reason when no wall was seen, or a direction of the pose is not
// constrained by the data (e.g. every reading from one wall direction, or no wall ever
// passing the cone's edges), or the solution does not converge.
Result<SonarCalibration> CalibrateSonar(int index, const std::vector<SonarObservation>& observations,
                                        const geometry::Pose2& guess, const SonarCalibrationOptions& options);

}  // namespace sonarfleet::calibration
