# fleet-agent: one per sonar robot (node/ = LCM wiring around core/navigation and
# core/localization; fleet_agent_main.cc = flags and the loop; localize_real_main.cc = the
# real-log localization evaluation, which also needs the rig's CARMEN import and mapping).
sf_library(NAME sonarfleet_agent DIRS node DEPS sonarfleet_core sonarfleet_bridge Threads::Threads
  TEST_DEPS sonarfleet_sim)
sf_executables(DIR . DEPS sonarfleet_agent sonarfleet_rig)
