# ROS map_server map of the Willow Garage office (BSD, ros-planning/navigation_tutorials,
# navigation_stage/stage_config/maps/willow-full-0.05.pgm); see README.md in this folder.
# The resolution comes from navigation_stage's launch files ("willow-full-0.05.pgm 0.05"); the
# original has no origin, so the map's lower-left corner is put at (0, 0).
image: willow-full-0.05.png
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
sonarfleet_format_version: 1  # ignored by map_server; see core/io/map_io.h
