#pragma once
// fleetctl map upload|download|list: the teacher's hands on the shared map.
//   map upload --key KEYS.yaml --map MAP.yaml [--description TEXT] [--timeout-s S]
//       proposes MAP.yaml as the next version, signed with the rig key of KEYS.yaml (as the
//       calibration rig does), and waits until the server serves it.
//   map download --key KEYS.yaml --out MAP.yaml [--timeout-s S]
//       fetches the served version over LCM (verified against the server key of KEYS.yaml).
//   map download --db FLEET.db --version N --out MAP.yaml [--octomap OUT.bt]
//       any stored version, from the server's database (and its OctoMap).
//   map list [--db FLEET.db] [--json]
//       the served version (heard on MAP_MANIFEST) and, with --db, every stored one.
namespace sonarfleet::server {

// argv[0] is "map"; returns the exit code (0 done, 1 failed, 2 bad usage).
int FleetctlMap(int argc, char** argv);

}  // namespace sonarfleet::server
