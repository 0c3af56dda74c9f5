#pragma once
// Trajectory text files: one pose per line, `timestamp_s x_m y_m theta_rad`, as
// `calibration-rig slam --trajectory` writes them; a fifth column (fleet-agent
// --replay's `localized` flag, 0 or 1) is accepted and ignored. '#' starts a comment.
#include <string>

#include "core/common/result.h"
#include "core/mapping/trajectory.h"

namespace sonarfleet::io {

// Parses the text of a trajectory file. `source` names it in errors, which say the line
// and what is wrong (too few / many columns, not a number, NaN, time not increasing).
Result<std::vector<mapping::StampedPose>> ParseTrajectory(const std::string& text, const std::string& source);

// Reads and parses a file; an empty trajectory is an error too.
Result<std::vector<mapping::StampedPose>> LoadTrajectory(const std::string& path);

}  // namespace sonarfleet::io
