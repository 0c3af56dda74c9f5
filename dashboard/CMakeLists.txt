# The lcm-spy fleet view plugin and launcher (Java), in its own jar beside the types jar:
# build/share/java/sonarfleet-dashboard.jar. scripts/fleet-spy puts both on lcm-spy's classpath.
file(GLOB dashboard_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sonarfleet/dashboard/*.java)
find_file(JCHART2D_JAR jchart2d.jar PATHS /usr/share/java)
add_jar(sonarfleet-dashboard
  SOURCES ${dashboard_src}
  INCLUDE_JARS ${LCM_JAR} sonarfleet-types
  OUTPUT_DIR ${CMAKE_BINARY_DIR}/share/java)
add_dependencies(sonarfleet-dashboard sonarfleet-types)

# Headless rendering checks (no display, no network).
file(GLOB dashboard_test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/sonarfleet/dashboard/*.java)
add_jar(sonarfleet-dashboard-tests
  SOURCES ${dashboard_test_src}
  INCLUDE_JARS ${LCM_JAR} sonarfleet-types sonarfleet-dashboard
  OUTPUT_DIR ${CMAKE_BINARY_DIR}/share/java)
set(dashboard_cp "${LCM_JAR}:${CMAKE_BINARY_DIR}/share/java/sonarfleet-types.jar:${CMAKE_BINARY_DIR}/share/java/sonarfleet-dashboard.jar:${CMAKE_BINARY_DIR}/share/java/sonarfleet-dashboard-tests.jar")
add_test(NAME dashboard.fleet_view_render
  COMMAND ${Java_JAVA_EXECUTABLE} -Djava.awt.headless=true -cp ${dashboard_cp} sonarfleet.dashboard.RenderCheck
          ${PROJECT_SOURCE_DIR}/maps/classroom.yaml ${PROJECT_SOURCE_DIR}/config/robots/default.yaml
          ${CMAKE_BINARY_DIR}/dashboard/fleet_view_render.png)
set_tests_properties(dashboard.fleet_view_render PROPERTIES LABELS unit TIMEOUT 60)
