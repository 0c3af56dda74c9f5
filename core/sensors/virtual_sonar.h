#pragma once
// Virtual sonar: the readings a sonar ring would give, derived from one planar laser
// scan, so sonar methods can be tried on real laser datasets (issue 3 item 2). Each sonar
// reads the nearest laser return inside its cone (an ideal cone sonar: no specular
// dropouts, no late echoes; those belong to the sonar model, not to the data).
//
// A sonar whose cone the laser does not see (the rear sonars of a 180 deg laser) gets no
// reading at all: it is left out of the scan, which sonar_scan_t allows ("one per sonar
// fired", each index at most once). That is distinguishable from kNoEcho, which says the
// laser saw the whole cone free up to the sonar's max range.
#include <vector>

#include "core/geometry/pose2.h"
#include "core/sensors/measurements.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::sensors {

struct VirtualSonarMount {
  int index = 0;
  geometry::Pose2 pose;  // sonar frame in the base frame (x along the cone's axis)
};

struct VirtualSonarOptions {
  // Coverage test: points of the cone (rays across it x distances along it) must lie in
  // the laser's field of view, seen from the laser, for at least this fraction of them.
  double min_cone_coverage = 1.0;
  int coverage_rays = 9;
  int coverage_distances = 8;
};

// Coverage of one cone by the laser's angular span (laser.mount: the laser in the base
// frame; the span from angle_min_rad over the beams): the fraction of the cone's sample
// points the laser looks at, in [0, 1].
double LaserConeCoverage(const LaserScan& laser, const geometry::Pose2& sonar_in_base,
                         const SonarModelOptions& sonar, const VirtualSonarOptions& options);

// The virtual sonar scan of `laser` (ranges in laser.mount's frame, > range_max_m = no
// return, < range_min_m = invalid ray, ignored). utime, fired_utime = laser.utime.
// Status: kValid for the nearest return in [min_range, max_range] inside the cone,
// kTooClose for one nearer than min_range, kNoEcho when the cone is covered and the laser
// saw nothing inside it within max_range. Uncovered sonars are absent. If the laser's own
// range_max_m is shorter than the sonar's max range, "nothing seen" cannot be told from
// "beyond the laser" and such a sonar gets no reading either.
SonarScan VirtualSonarScan(const LaserScan& laser, const std::vector<VirtualSonarMount>& mounts,
                           const SonarModelOptions& sonar, const VirtualSonarOptions& options);

}  // namespace sonarfleet::sensors
