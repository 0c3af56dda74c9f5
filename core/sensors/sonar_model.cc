#include "core/sensors/sonar_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonarfleet::sensors {

namespace {

struct ConeHits {
  double direct_m = std::numeric_limits<double>::infinity();  // nearest facing surface
  double grazing_m = std::numeric_limits<double>::infinity();  // nearest surface beyond critical angle
};

ConeHits CastCone(const RangeScene& scene, const geometry::Pose2& s, const SonarModelOptions& o,
                  int ignore_disc_id) {
  ConeHits hits;
  const int n = std::max(1, o.rays_per_cone);
  const double cos_critical = std::cos(o.critical_angle_rad);
  for (int k = 0; k < n; ++k) {
    // Centre ray first, then outwards: once a direct echo is known, farther surfaces
    // cannot change the result, so later rays stop there.
    const int i = n / 2 + ((k % 2) ? (k + 1) / 2 : -(k / 2));
    const double offset = n == 1 ? 0.0 : -o.half_angle_rad + 2.0 * o.half_angle_rad * i / (n - 1);
    const double angle = s.theta + offset;
    const double reach = std::min(o.max_range_m, hits.direct_m);
    const RayHit h = scene.Cast(s.translation(), angle, reach, SensorKind::kSonar, ignore_disc_id);
    if (!h.hit) continue;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    const double cos_incidence = -h.normal.dot(d);
    if (cos_incidence >= cos_critical) {
      hits.direct_m = std::min(hits.direct_m, h.range_m);
    } else {
      hits.grazing_m = std::min(hits.grazing_m, h.range_m);
    }
  }
  return hits;
}

SonarEcho Classify(double range_m, const SonarModelOptions& o) {
  if (!(range_m <= o.max_range_m)) return {o.max_range_m, SonarStatus::kNoEcho};
  if (range_m < o.min_range_m) return {o.min_range_m, SonarStatus::kTooClose};
  return {range_m, SonarStatus::kValid};
}

}  // namespace

SonarEcho ExpectedSonarEcho(const RangeScene& scene, const geometry::Pose2& sensor,
                            const SonarModelOptions& o, int ignore_disc_id) {
  return Classify(CastCone(scene, sensor, o, ignore_disc_id).direct_m, o);
}

SonarEcho SimulateSonarEcho(const RangeScene& scene, const geometry::Pose2& sensor,
                            const SonarModelOptions& o, std::mt19937_64& rng, int ignore_disc_id) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const ConeHits hits = CastCone(scene, sensor, o, ignore_disc_id);
  double range = hits.direct_m;
  if (!std::isfinite(range) && std::isfinite(hits.grazing_m) && u01(rng) < o.late_echo_probability) {
    // The pulse bounced off the grazing surface and came back along a longer path.
    std::uniform_real_distribution<double> extra(0.1, std::max(0.1, o.late_echo_max_extra_fraction));
    range = hits.grazing_m * (1.0 + extra(rng));
  }
  if (std::isfinite(range) && u01(rng) < o.dropout_probability + o.dropout_probability_per_m * range) {
    range = std::numeric_limits<double>::infinity();
  }
  if (std::isfinite(range)) {
    const double u = u01(rng);
    if (u < o.outlier_short_probability) {
      range = std::uniform_real_distribution<double>(o.min_range_m, range)(rng);
    } else if (u < o.outlier_short_probability + o.outlier_long_probability) {
      range = std::uniform_real_distribution<double>(range, o.max_range_m)(rng);
    }
  }
  if (std::isfinite(range)) {
    std::normal_distribution<double> noise(0.0, o.range_noise_std_m + o.range_noise_std_per_m * range);
    range = std::max(0.0, range + noise(rng));
  }
  return Classify(range, o);
}

}  // namespace sonarfleet::sensors
