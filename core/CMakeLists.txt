# The pure library: no LCM outside bridge/.
sf_library(NAME sonarfleet_core
  DIRS common geometry grid io sensors kinematics robot viz control localization planning navigation
       slam calibration mapping security fleet
  DEPS Eigen3::Eigen ${OpenCV_LIBS} ${OCTOMAP_LIBRARIES} yaml-cpp ZLIB::ZLIB OpenSSL::Crypto SQLite::SQLite3)
target_include_directories(sonarfleet_core SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

# The only LCM-aware part of core: channel names and ToLcm()/FromLcm().
sf_library(NAME sonarfleet_bridge
  DIRS bridge
  DEPS sonarfleet_core sonarfleet_lcmtypes)
target_compile_definitions(sonarfleet_bridge PRIVATE SONARFLEET_VERSION="${PROJECT_VERSION}")
# Every executable that links the bridge subscribes through the application-layer message
# drop of core/bridge/process_support.cc (off unless SONARFLEET_DROP_PERCENT is set).
target_link_options(sonarfleet_bridge INTERFACE "LINKER:--wrap=lcm_subscribe")
