#pragma once
// calibration-rig upload: hands the rig's map (and a robot's calibration) to the fleet
// server (issue 5 item 1), signed with the rig's key.
namespace sonarfleet::rig {

// calibration-rig upload --server-key KEYS.yaml --map MAP.yaml [--calibration CAL.yaml]
//     [--description TEXT] [--url URL] [--timeout-s S] [--json]
// KEYS.yaml must hold a key of role rig (and should hold the server's, to check its
// acknowledgement). Waits until the server's MAP_MANIFEST shows the new version (and
// CALIBRATION_<robot_id> the calibration). Returns 0 done, 1 failed (unreadable input,
// refused or timed out), 2 bad usage.
int RunUpload(int argc, char** argv);

}  // namespace sonarfleet::rig
