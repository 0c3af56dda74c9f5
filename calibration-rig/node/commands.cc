#include "calibration-rig/node/commands.h"

#include "calibration-rig/node/slam_command.h"

namespace sonarfleet::rig {

// Each subcommand lives in its own <name>_command.cc and adds one line here.
const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"slam", "laser SLAM front end over a CARMEN or LCM log: trajectory + report", RunSlamCommand},
  };
  return commands;
}

}  // namespace sonarfleet::rig
