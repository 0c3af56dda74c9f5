#pragma once
// Laser likelihood field (Thrun, Burgard, Fox, Probabilistic Robotics, table 6.3): a beam's
// end point is scored by its distance d to the nearest surface (in free space: to the nearest
// occupied or unknown cell; inside those: to the nearest free cell),
//   p = z_hit * N(d; 0, sigma_hit) + z_rand / z_max,
// beams without a return are skipped (as AMCL's likelihood_field model does). The per-cell
// log p is precomputed on core/grid/distance_field.h, so a beam costs one lookup. Used as the
// measurement model of SonarMcl::CorrectWith for the laser-vs-sonar comparison (seed 000
// compares sonar and laser localization; issue 4 item 1).
#include <Eigen/Core>
#include <vector>

#include "core/grid/occupancy_grid.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::localization {

struct LaserLikelihoodFieldOptions {
  double sigma_hit_m = 0.3;     // map and pose quantization, range noise, unmapped things (AMCL: 0.2)
  double z_hit = 0.95;          // AMCL's laser_z_hit and laser_z_rand
  double z_rand = 0.05;         // uniform over [0, z_max]: unmapped obstacles, outliers
  double max_distance_m = 2.0;  // distances are clamped here (AMCL's laser_likelihood_max_dist)
  int max_beams = 30;           // beams per scan, evenly spaced (AMCL's laser_max_beams)
  // Beams of one scan are not independent (same walls, same map errors): their summed
  // log-likelihood is scaled by this (< 1 flattens the posterior), as SonarMcl does. 30 beams
  // x 0.05 = weight of 1.5 independent beams per update: with 0.5 (the sonar's), the cloud
  // collapsed onto wrong places in global localization on Willow and the office
  // (docs/localization-laser-comparison.md).
  double likelihood_exponent = 0.05;
};

class LaserLikelihoodField {
 public:
  // `map`'s occupied and unknown cells are what the laser stops at.
  // z_max is the laser's range_max_m.
  LaserLikelihoodField(const grid::OccupancyGrid& map, double z_max_m, const LaserLikelihoodFieldOptions& options = {});

  // Up to max_beams end points of `scan` in the robot's base frame, evenly spaced over
  // the beams with a return (no return, invalid and non-finite rays are skipped).
  std::vector<Eigen::Vector2f> EndPoints(const sensors::LaserScan& scan) const;
  // log p of an end point at map point (x, y); outside the map: the value at max distance.
  float LogLikelihoodAt(float x, float y) const {
    const int cx = static_cast<int>(std::floor((x - origin_x_) * inv_resolution_));
    const int cy = static_cast<int>(std::floor((y - origin_y_) * inv_resolution_));
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) return far_log_p_;
    return log_p_[static_cast<size_t>(cy) * width_ + cx];
  }
  // Scaled log p(scan | pose) of base-frame end points seen from a particle pose; `fit`
  // (may be null) gets exp(8 * mean log p per beam), the per-update likelihood augmented
  // MCL tracks, normalized to a fixed number of beams like SonarMcl's.
  float LogLikelihood(float x, float y, float theta, const std::vector<Eigen::Vector2f>& end_points,
                      double* fit) const;
  const LaserLikelihoodFieldOptions& options() const { return options_; }
  size_t memory_bytes() const { return log_p_.size() * sizeof(float); }

 private:
  LaserLikelihoodFieldOptions options_;
  float origin_x_ = 0, origin_y_ = 0, inv_resolution_ = 1;
  int width_ = 0, height_ = 0;
  float far_log_p_ = 0;
  std::vector<float> log_p_;  // per cell, row-major
};

}  // namespace sonarfleet::localization
