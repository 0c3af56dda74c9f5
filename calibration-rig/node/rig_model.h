#pragma once
// The robot model a rig command works with: a name from config/robots/ or a path to a
// model YAML, optionally with a calibration file (`calibration-rig calibrate --out`)
// applied on top, so the commands after the calibration use the calibrated wheels and
// sonar mounts.
#include <string>

#include "core/common/result.h"
#include "core/robot/robot_model.h"

namespace sonarfleet::rig {

// "reference" -> config/robots/reference.yaml; anything with a '/' or ending in .yaml is a path.
std::string ResolveModelPath(const std::string& name_or_path);

// Fails (naming the file) when the model or the calibration does not load or does not fit.
Result<robot::RobotModel> LoadRigModel(const std::string& name_or_path, const std::string& calibration_path = "");

}  // namespace sonarfleet::rig
