#include "calibration-rig/node/rig_model.h"

#include "core/io/calibration_io.h"
#include "core/io/robot_model_io.h"
#include "sim/engine/world.h"

namespace sonarfleet::rig {

std::string ResolveModelPath(const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  return is_path ? name_or_path : sim::DefaultRobotsDir() + "/" + name_or_path + ".yaml";
}

Result<robot::RobotModel> LoadRigModel(const std::string& name_or_path, const std::string& calibration_path) {
  auto model = io::LoadRobotModel(ResolveModelPath(name_or_path));
  if (!model || calibration_path.empty()) return model;
  auto calibration = io::LoadCalibration(calibration_path);
  if (!calibration) return Result<robot::RobotModel>::Failure(calibration.error());
  auto calibrated = io::ApplyCalibration(*model, *calibration);
  if (!calibrated) return Result<robot::RobotModel>::Failure(calibration_path + ": " + calibrated.error());
  return calibrated;
}

}  // namespace sonarfleet::rig
