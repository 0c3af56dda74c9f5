// fleetctl COMMAND [FLAGS]: the teacher's tool for the fleet (fleetctl COMMAND --help).
//   keygen --out KEYS.yaml                      new fleet key file (server, operator, rig keys)
//   submit --id ID --x X --y Y [...] --key K    submit a signed task, wait for the server's answer
//   cancel|pause|resume --id ID | --robot R | all --key K
//   robots [--json]                             live table: pose, localization, state, task, battery, last seen
//   tasks [--json]                              every task the server announces
//   map upload|download|list                    the shared map's versions (fleetctl map --help)
#include <cstdio>
#include <cstring>

#include "fleet-server/node/fleetctl.h"
#include "fleet-server/node/fleetctl_maps.h"

using namespace sonarfleet::server;

int main(int argc, char** argv) {
  struct Entry {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
  };
  const Entry commands[] = {
      {"keygen", FleetctlKeygen, "write a new fleet key file"},
      {"submit", FleetctlSubmit, "submit a signed task"},
      {"cancel", FleetctlTaskCommand, "cancel a task (--id), a robot's task (--robot) or all"},
      {"pause", FleetctlTaskCommand, "pause likewise"},
      {"resume", FleetctlTaskCommand, "resume likewise"},
      {"robots", FleetctlRobots, "live table of the robots"},
      {"tasks", FleetctlTasks, "the tasks the server announces"},
      {"map", FleetctlMap, "upload, download or list the shared map's versions"},
  };
  if (argc >= 2) {
    for (const auto& c : commands)
      if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  }
  const bool help = argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0);
  if (argc >= 2 && !help) std::fprintf(stderr, "fleetctl: unknown command '%s'\n", argv[1]);
  std::FILE* out = help ? stdout : stderr;
  std::fprintf(out, "usage: fleetctl COMMAND [FLAGS]   (flags: --url URL for LCM, --key KEYS.yaml to sign)\n");
  for (const auto& c : commands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
  return help ? 0 : 2;
}
