// calibration-rig COMMAND [FLAGS]   (calibration-rig COMMAND --help for its flags)
// Runs on the laser reference robot only: laser SLAM, wheel-kinematics and sonar
// extrinsic calibration, and the sonar map (seed 000, IV and V-A).
#include <cstdio>
#include <cstring>

#include "calibration-rig/node/commands.h"

int main(int argc, char** argv) {
  const auto& commands = sonarfleet::rig::Commands();
  if (argc >= 2) {
    for (const auto& c : commands) {
      if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
    }
  }
  const bool help = argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0);
  std::FILE* out = help ? stdout : stderr;
  if (argc >= 2 && !help) std::fprintf(stderr, "calibration-rig: unknown command '%s'\n", argv[1]);
  std::fprintf(out, "usage: calibration-rig COMMAND [FLAGS]\ncommands:\n");
  for (const auto& c : commands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  return help ? 0 : 2;
}
