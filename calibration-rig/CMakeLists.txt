# calibration-rig: runs only on the laser reference robot (issue 3). node/ holds the
# subcommands (slam, calibrate, map) and the LCM wiring; *_main.cc are the executables
# (calibration-rig, carmen2lcm).
# File by file: each subcommand keeps its own usage text and number format, by the same names.
sf_library(NAME sonarfleet_rig DIRS node DEPS sonarfleet_core sonarfleet_bridge sonarfleet_sim Threads::Threads
  TEST_DEPS sonarfleet_sim_nodes NO_UNITY)
sf_executables(DIR . DEPS sonarfleet_rig)
