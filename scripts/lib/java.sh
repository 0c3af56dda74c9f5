# The Java classpath of lcm-spy, lcm-logplayer-gui and the dashboard plugin. Source it
# after setting BUILD (or ROOT); defines sonarfleet_classpath.
: "${BUILD:=${SONARFLEET_BUILD_DIR:-$ROOT/build}}"
sonarfleet_classpath() {
  local cp="/usr/share/java/lcm.jar:$BUILD/share/java/sonarfleet-types.jar" j
  for j in "$BUILD/share/java/sonarfleet-dashboard.jar" /usr/share/java/jchart2d.jar; do
    [ -f "$j" ] && cp="$cp:$j"
  done
  echo "$cp"
}
