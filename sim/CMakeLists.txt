# The simulator: a pure engine (world, physics, sensors), the LCM nodes around it, and
# one executable per *_main.cc (fleet-sim, sim-wander, fleet-render).
sf_library(NAME sonarfleet_sim DIRS engine DEPS sonarfleet_core Threads::Threads)
target_compile_definitions(sonarfleet_sim PRIVATE SONARFLEET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sf_library(NAME sonarfleet_sim_nodes DIRS node DEPS sonarfleet_sim sonarfleet_bridge Threads::Threads)
sf_executables(DIR . DEPS sonarfleet_sim_nodes)
