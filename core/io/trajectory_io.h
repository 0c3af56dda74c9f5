#pragma once
// Trajectory text files: one pose per line, `timestamp_s x_m y_m theta_rad`, as
// `calibration-rig slam --trajectory` and calib-eval write them; a fifth column
// (fleet-agent --replay's `localized` flag, 0 or 1) is accepted and ignored. '#' starts a
// comment. The one reader of the format: the mapping and the calibrations both use it.
#include <string>
#include <vector>

#include "core/common/result.h"
#include "core/geometry/stamped_pose.h"

namespace sonarfleet::io {

// Parses the text of a trajectory file. `source` names it in errors, which say the line
// and what is wrong (too few / many columns, not a number, NaN, time not increasing).
Result<std::vector<geometry::StampedPose>> ParseTrajectory(const std::string& text, const std::string& source);

// Reads and parses a file; an empty trajectory is an error too.
Result<std::vector<geometry::StampedPose>> LoadTrajectory(const std::string& path);

// Writes `poses` in the format above (microsecond stamps, 0.01 mm, 1 urad), with
// `comment` on the header line.
Status SaveTrajectory(const std::string& path, const std::vector<geometry::StampedPose>& poses,
                      const std::string& comment);

}  // namespace sonarfleet::io
