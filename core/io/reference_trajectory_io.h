#pragma once
// The reference trajectory file the calibration takes as input, exactly what
// `calibration-rig slam --trajectory OUT` writes: one line per scan,
// `timestamp_s x_m y_m theta_rad` (seconds since epoch, map frame), '#' comments and
// blank lines ignored.
#include <string>
#include <vector>

#include "core/calibration/encoder_track.h"
#include "core/common/result.h"

namespace sonarfleet::io {

// Fails naming the file and line on a malformed line (not 4 numbers, NaN), a time
// that goes backwards, or an empty file.
Result<std::vector<calibration::TimedPose>> LoadReferenceTrajectory(const std::string& path);
Status SaveReferenceTrajectory(const std::string& path, const std::vector<calibration::TimedPose>& poses,
                               const std::string& comment);

}  // namespace sonarfleet::io
