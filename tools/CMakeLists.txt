# Tools that work on recorded LCM logs. logstat/ is the library (with its tests);
# *_main.cc here are the executables (fleet-logstat).
sf_library(NAME sonarfleet_tools DIRS logstat DEPS sonarfleet_bridge)
sf_executables(DIR . DEPS sonarfleet_tools)
