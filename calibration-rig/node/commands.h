#pragma once
// The subcommands of calibration-rig. Each one parses its own flags (argv[0] is the
// subcommand's name) and returns the process exit code: 0 done, 1 failed, 2 bad usage.
#include <string>
#include <vector>

namespace sonarfleet::rig {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

// Every subcommand, in the order `calibration-rig --help` lists them.
const std::vector<Command>& Commands();

}  // namespace sonarfleet::rig
