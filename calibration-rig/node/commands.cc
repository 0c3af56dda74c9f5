#include "calibration-rig/node/commands.h"

#include "calibration-rig/node/calibrate_command.h"
#include "calibration-rig/node/drive_command.h"
#include "calibration-rig/node/map_command.h"
#include "calibration-rig/node/slam_command.h"
#include "calibration-rig/node/upload_command.h"

namespace sonarfleet::rig {

// Each subcommand lives in its own <name>_command.cc and adds one line here.
const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"calibrate", "wheel kinematics + sonar extrinsics from an LCM log and a reference trajectory", RunCalibrate},
      {"drive", "online: drive the reference robot on its own SLAM pose (calibration or survey), then calibrate / map", RunDrive},
      {"map", "sonar map (and laser map) from an LCM log along a known trajectory", RunMap},
      {"slam", "laser SLAM front end over a CARMEN or LCM log: trajectory + report", RunSlamCommand},
      {"upload", "hand the map (and a calibration) to the fleet server, signed; wait until it serves them", RunUpload},
  };
  return commands;
}

}  // namespace sonarfleet::rig
