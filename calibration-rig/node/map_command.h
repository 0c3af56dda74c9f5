#pragma once
// calibration-rig map: the sonar map (and the laser map, when the log has laser scans)
// from an LCM log with known poses (issue 3 item 5, seed 000 V-A).
namespace sonarfleet::rig {

// calibration-rig map --log IN.lcmlog --trajectory FILE --robot ID [--model NAME|PATH.yaml]
//     --out MAP.yaml [--laser-out MAP.yaml] [--sonar-out MAP.yaml] [--octomap MAP.bt]
//     [--report FILE.json] [--resolution M] [--passes 1|2|3]
// --out is the navigation map (mapping::FinishNavigationMap) when the log has laser scans,
// else the sonar map.
// Returns 0 done, 1 failed (unreadable input, nothing to map), 2 bad usage.
int RunMap(int argc, char** argv);

}  // namespace sonarfleet::rig
