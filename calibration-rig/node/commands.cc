#include "calibration-rig/node/commands.h"

namespace sonarfleet::rig {

// Each subcommand lives in its own <name>_command.cc and adds one line here.
const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
  };
  return commands;
}

}  // namespace sonarfleet::rig
