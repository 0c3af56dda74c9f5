#include "core/sensors/laser_model.h"

#include <algorithm>

namespace sonarfleet::sensors {

std::optional<LaserModelOptions> LaserPreset(const std::string& name) {
  LaserModelOptions o;
  if (name == "urg-04lx") {
    o.angle_min_rad = -120.0 * M_PI / 180.0;
    o.angle_increment_rad = 0.36 * M_PI / 180.0;
    o.num_beams = 667;
    o.range_min_m = 0.02;
    o.range_max_m = 4.0;
    o.range_noise_std_m = 0.01;
    o.rate_hz = 10.0;
    return o;
  }
  if (name == "rplidar") {
    o.angle_min_rad = -M_PI;
    o.angle_increment_rad = 1.0 * M_PI / 180.0;
    o.num_beams = 360;
    o.range_min_m = 0.15;
    o.range_max_m = 6.0;
    o.range_noise_std_m = 0.02;
    o.rate_hz = 5.5;
    return o;
  }
  return std::nullopt;
}

std::vector<float> SimulateLaserScan(const RangeScene& scene, const geometry::Pose2& laser,
                                     const LaserModelOptions& o, std::mt19937_64& rng,
                                     int ignore_disc_id) {
  std::normal_distribution<double> noise(0.0, o.range_noise_std_m);
  std::vector<float> ranges(static_cast<size_t>(std::max(0, o.num_beams)));
  const float no_return = static_cast<float>(o.range_max_m + 1.0);
  for (int i = 0; i < o.num_beams; ++i) {
    const double angle = laser.theta + o.angle_min_rad + i * o.angle_increment_rad;
    const RayHit h = scene.Cast(laser.translation(), angle, o.range_max_m, SensorKind::kLaser, ignore_disc_id);
    if (!h.hit || h.range_m < o.range_min_m) {
      ranges[i] = no_return;
      continue;
    }
    ranges[i] = static_cast<float>(std::clamp(h.range_m + noise(rng), o.range_min_m, o.range_max_m));
  }
  return ranges;
}

}  // namespace sonarfleet::sensors
