# sonarfleet world (format: maps/README.md): the real Willow Garage office map
# (BSD, see maps/willow-garage/README.md). Written by hand; check the starts with
# maps/tools/check_worlds.cc after any change.
format_version: 1
name: willow
description: "Willow Garage office, Menlo Park: a real SLAM-built map, 58.25 x 47.25 m at 0.05 m; 6 sonar robots in corridors and open areas"
map: willow-garage/willow-full-0.05.yaml
robots:
  - id: r0
    model: default
    start: [26.0, 17.5, 0.0]      # long east-west corridor, south half
  - id: r1
    model: default
    start: [46.6, 35.5, -90.0]    # north-south corridor, east side
  - id: r2
    model: default
    start: [34.5, 41.9, 180.0]    # corridor along the north offices
  - id: r3
    model: default
    start: [19.0, 28.6, 90.0]     # open area, west wing
  - id: r4
    model: default
    start: [9.4, 11.9, 0.0]       # open area, south-west
  - id: r5
    model: default
    start: [41.1, 17.6, 180.0]    # open area, south-east
