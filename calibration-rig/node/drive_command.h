#pragma once
// `calibration-rig drive`: the rig's online mode. Drives the reference robot (the simulator's
// over LCM, `fleet-sim --lockstep`) through the calibration on its own laser SLAM pose
// (OnlineRigNode), records the drive as an LCM log, then runs the offline chain on the
// recording (SLAM reference refined on the walls, `calibration-rig calibrate`). --mode survey:
// a covering route over a floor plan with the navigator on the SLAM pose, then
// `calibration-rig map` on the recording.
namespace sonarfleet::rig {

// calibration-rig drive --mode calibrate|survey --out DIR [--robot ID] [--model NAME|PATH]
//   [--start X,Y,THETA_DEG] [--url URL] [--world NAME|PATH] [--report FILE.json] [--margin-m M]
//   [--max-sim-s S] [--wait-s S] [--wall-clock] [--no-progress]
//   survey: --map FLOOR_PLAN.yaml [--calibration CAL.yaml] [--spacing M]
// Returns 0 when everything was calibrated (survey: mapped), 1 when the drive, a calibration
// or the map failed (the reason is printed and in the report), 2 on bad usage.
int RunDrive(int argc, char** argv);

}  // namespace sonarfleet::rig
