# fleet-server (the classroom's central process) and fleetctl (the teacher's tool).
# node/ = LCM wiring around core/fleet; *_main.cc = the executables.
sf_library(NAME sonarfleet_server DIRS node DEPS sonarfleet_core sonarfleet_bridge Threads::Threads)
sf_executables(DIR . DEPS sonarfleet_server)
