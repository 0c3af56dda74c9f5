#pragma once
// config/robots/NAME.yaml <-> robot::RobotModel. Format in config/robots/README.md.
#include <string>

#include "core/common/result.h"
#include "core/io/yaml_reader.h"
#include "core/robot/robot_model.h"

namespace sonarfleet::io {

inline constexpr int kRobotModelFormatVersion = 1;

// Loads a robot model; every problem (missing file, syntax, unknown key, bad value)
// is reported with the file name and the key.
Result<robot::RobotModel> LoadRobotModel(const std::string& path);

// Reads the `true:` block of a world's robot entry (offsets from the nominal model).
robot::TrueOffsets ReadTrueOffsets(const YAML::Node& node, const std::string& path, YamlErrors* errors);

// Reads [x, y, theta_deg] into a pose.
bool ReadPoseDeg(const YAML::Node& node, const std::string& path, geometry::Pose2* pose, YamlErrors* errors);

}  // namespace sonarfleet::io
