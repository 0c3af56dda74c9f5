#pragma once
// fleetctl: the teacher's command-line tool. Each subcommand parses its own flags
// (argv[0] is the subcommand) and returns the exit code: 0 done, 1 failed, 2 bad usage.
namespace sonarfleet::server {

int FleetctlKeygen(int argc, char** argv);
int FleetctlSubmit(int argc, char** argv);
int FleetctlTaskCommand(int argc, char** argv);  // cancel | pause | resume
int FleetctlRobots(int argc, char** argv);
int FleetctlTasks(int argc, char** argv);

}  // namespace sonarfleet::server
