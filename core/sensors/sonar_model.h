#pragma once
// Ultrasonic range sensor (HC-SR04-like) as a cone that returns its nearest echo.
// A surface returns a direct echo only when it faces the sensor within the critical
// angle; beyond it the pulse is reflected away (specular), so the sensor hears nothing
// or a late echo from a multi-bounce path. This is what makes sonar maps and sonar
// localization hard (Moravec & Elfes 1985; Leonard & Durrant-Whyte 1991).
#include <random>

#include "core/geometry/pose2.h"
#include "core/sensors/range_scene.h"

namespace sonarfleet::sensors {

struct SonarModelOptions {
  double half_angle_rad = 15.0 * M_PI / 180.0;
  double min_range_m = 0.02;
  double max_range_m = 4.0;
  double critical_angle_rad = 30.0 * M_PI / 180.0;  // max incidence angle of a direct echo
  int rays_per_cone = 11;                           // rays sampled across the cone
  double range_noise_std_m = 0.003;                 // at zero range
  double range_noise_std_per_m = 0.004;             // grows linearly with range
  double dropout_probability = 0.002;               // echo lost for no geometric reason...
  double dropout_probability_per_m = 0.007;         // ...more often the weaker (farther) it is
  double late_echo_probability = 0.25;              // grazing hit heard as a late echo
  double late_echo_max_extra_fraction = 0.8;        // late echo: range * (1 + U(0.1, this))
  double outlier_short_probability = 0.008;         // one-off echo nearer than the surface (crosstalk, ghosts)
  double outlier_long_probability = 0.008;          // one-off echo beyond it (multi-path)
};

enum class SonarStatus { kValid, kNoEcho, kTooClose };

struct SonarEcho {
  double range_m = 0.0;
  SonarStatus status = SonarStatus::kNoEcho;
};

// Noise-free cone range: the nearest surface inside the cone facing the sensor within
// the critical angle. No echo (status kNoEcho, range max_range) when there is none.
SonarEcho ExpectedSonarEcho(const RangeScene& scene, const geometry::Pose2& sensor_in_map,
                            const SonarModelOptions& options, int ignore_disc_id = -1);

// One noisy reading, drawing dropouts, late echoes, one-off outliers and range noise
// from `rng`. The outlier and range-dependent dropout rates were fitted to the real
// 24-sonar UCI readings (docs/sonar-model-vs-real.md).
SonarEcho SimulateSonarEcho(const RangeScene& scene, const geometry::Pose2& sensor_in_map,
                            const SonarModelOptions& options, std::mt19937_64& rng,
                            int ignore_disc_id = -1);

}  // namespace sonarfleet::sensors
