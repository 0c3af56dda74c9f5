#pragma once
// Planar laser scanner for the reference robot. Presets: Hokuyo URG-04LX (240 deg,
// 0.36 deg, 4 m; seed 001) and Slamtec RPLidar A1 (360 deg, 1 deg, 6 m; seed 004).
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::sensors {

struct LaserModelOptions {
  double angle_min_rad = -120.0 * M_PI / 180.0;  // first beam, laser frame, CCW
  double angle_increment_rad = 0.36 * M_PI / 180.0;
  int num_beams = 667;
  double range_min_m = 0.02;
  double range_max_m = 4.0;
  double range_noise_std_m = 0.01;
  double rate_hz = 10.0;
};

// "urg-04lx" or "rplidar"; nullopt for an unknown name.
std::optional<LaserModelOptions> LaserPreset(const std::string& name);

// One scan from a laser at `laser_in_map`. A beam with no return within range reads
// range_max_m + 1 (callers treat anything above range_max_m as "no return").
std::vector<float> SimulateLaserScan(const RangeScene& scene, const geometry::Pose2& laser_in_map,
                                     const LaserModelOptions& options, std::mt19937_64& rng,
                                     int ignore_disc_id = -1);

}  // namespace sonarfleet::sensors
