#pragma once
// How a drive's sonar readings fit a map at the poses they were taken from (known poses:
// the corrected poses of a CARMEN log, the simulator's truth). The measure of a map for
// sonar localization, before any filter runs: at the simulator's true poses 91-93 % of
// the readings agree (docs/sonar-posts.md); a reading the map says is longer than it is
// (an expected range cut short by a phantom arc or by unknown cells, which the range table
// takes as obstacles) pulls the filter away from the true pose. Classes as
// SonarMcl::ConsistencyAt's: agreeing within consistency_tolerance_m (+ _per_m x range),
// or silent / late where the cone faces nothing.
#include <cstdint>
#include <vector>

#include "core/localization/sonar_likelihood.h"
#include "core/localization/sonar_mcl.h"
#include "core/localization/sonar_range_table.h"
#include "core/mapping/trajectory.h"
#include "core/robot/robot_model.h"
#include "core/sensors/measurements.h"

namespace sonarfleet::agents {

struct ReferenceFit {
  int64_t readings = 0;    // scored: a known sonar, a pose, the sensor on the table
  int64_t agree = 0;       // within the tolerance, or silence where the cone faces nothing
  int64_t shorter = 0;     // an echo short of the mapped surface (or where nothing is mapped)
  int64_t longer = 0;      // an echo beyond the mapped surface
  int64_t silent = 0;      // no echo from a mapped surface facing the cone
  double mean_log_likelihood = 0.0;  // per reading, SonarLikelihood (no exponent)
  double Share(int64_t n) const { return readings ? static_cast<double>(n) / static_cast<double>(readings) : 0.0; }
};

// Readings whose scan time has no pose in `poses` are skipped; so are sensors off the
// table. A sensor on a cell that is not free expects nothing (SonarRangeTable::kNothing).
ReferenceFit FitAtPoses(const localization::SonarRangeTable& table, const robot::RobotModel& model,
                        const localization::MclOptions& options, const std::vector<sensors::SonarScan>& scans,
                        const mapping::Trajectory& poses);

}  // namespace sonarfleet::agents
