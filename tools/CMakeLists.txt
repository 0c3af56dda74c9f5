# Tools that work on recorded LCM logs. logstat/ is the library (with its tests);
# *_main.cc here are the executables (fleet-logstat).
sf_library(NAME sonarfleet_tools DIRS logstat load logger DEPS sonarfleet_bridge)
sf_executables(DIR . DEPS sonarfleet_tools)
add_test(NAME tools.fleet_logstat_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_logstat_cli_test.sh $<TARGET_FILE:fleet-logstat>)
set_tests_properties(tools.fleet_logstat_bad_input PROPERTIES LABELS unit TIMEOUT 60)
