#include "agents/node/reference_fit.h"

#include <cmath>
#include <map>

namespace sonarfleet::agents {

ReferenceFit FitAtPoses(const localization::SonarRangeTable& table, const robot::RobotModel& model,
                        const localization::MclOptions& options, const std::vector<sensors::SonarScan>& scans,
                        const mapping::Trajectory& poses) {
  using localization::SonarRangeTable;
  const localization::SonarLikelihood likelihood(table, options.likelihood);
  std::map<int, geometry::Pose2> mounts;
  for (const auto& m : model.sonar.mounts) mounts[m.index] = m.pose;
  const double step = table.options().range_step_m;
  ReferenceFit fit;
  double sum_ll = 0.0;
  for (const auto& scan : scans) {
    const auto pose = poses.At(scan.utime);
    if (!pose) continue;
    for (const auto& r : scan.readings) {
      const auto mount = mounts.find(r.index);
      if (mount == mounts.end()) continue;
      const geometry::Pose2 sensor = *pose * mount->second;
      const uint8_t code = table.Lookup(static_cast<float>(sensor.x), static_cast<float>(sensor.y), table.HeadingBin(sensor.theta));
      if (code == SonarRangeTable::kNothing && !table.geometry().Contains(table.geometry().WorldToCell(sensor.translation())))
        continue;  // off the map
      const bool echo = r.status == sensors::SonarStatus::kValid;
      const int z = likelihood.ReadingCode(r.range_m, echo);
      const bool silent = z == likelihood.no_echo_code();
      ++fit.readings;
      sum_ll += likelihood.LogLikelihood(code, z);
      if (code > SonarRangeTable::kMaxRangeCode) {
        // Nothing facing the cone: silence or a late echo off a grazed surface agree.
        if (silent || code == SonarRangeTable::kGrazingOnly) ++fit.agree;
        else ++fit.shorter;
        continue;
      }
      if (silent) {
        ++fit.silent;
        continue;
      }
      const double expected = code * step;
      const double tolerance = options.consistency_tolerance_m + options.consistency_tolerance_per_m * expected;
      if (std::abs(r.range_m - expected) <= tolerance) ++fit.agree;
      else if (r.range_m < expected) ++fit.shorter;
      else ++fit.longer;
    }
  }
  fit.mean_log_likelihood = fit.readings ? sum_ll / static_cast<double>(fit.readings) : 0.0;
  return fit;
}

}  // namespace sonarfleet::agents
