#pragma once
// ToLcm()/FromLcm() between calibration_t (channel kCalibrationUpload from the rig,
// CALIBRATION_<id> from the server) and the persisted calibration record
// (core/io/calibration_io.h). A record without kinematics travels as zero radii and
// baseline. The sonar range correction is not estimated yet: ToLcm writes scale 1,
// offset 0, and FromLcm rejects a message that asks for anything else rather than
// dropping it silently.
#include <cstdint>

#include <sonarfleet/calibration_t.hpp>

#include "core/common/result.h"
#include "core/io/calibration_io.h"

namespace sonarfleet::bridge {

// The message is unsigned (auth key KEY_UNSIGNED); utime is the publishing time.
calibration_t ToLcm(const io::RobotCalibrationRecord& calibration, int64_t utime);
// Fails naming the field when the message is malformed (NaN, non-positive sizes, count
// mismatch, duplicate sonar index, a range correction).
Result<io::RobotCalibrationRecord> FromLcm(const calibration_t& msg);

}  // namespace sonarfleet::bridge
