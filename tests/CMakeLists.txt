# Multi-process tests: real LCM UDP multicast, each inside its own private network
# namespace (scripts/isolated), never on the machine's network.
add_executable(sim-probe sim_probe_main.cc)
target_link_libraries(sim-probe PRIVATE sonarfleet_bridge)
sf_warnings(sim-probe)

set(isolated ${PROJECT_SOURCE_DIR}/scripts/isolated)
add_test(NAME multiprocess.sim_udpm
  COMMAND ${isolated} ${CMAKE_CURRENT_SOURCE_DIR}/sim_udpm_test.sh ${CMAKE_BINARY_DIR}/bin)
add_test(NAME multiprocess.sim_lockstep_determinism
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim_lockstep_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.sim_udpm multiprocess.sim_lockstep_determinism PROPERTIES
  LABELS multiprocess TIMEOUT 180 RUN_SERIAL TRUE)

add_test(NAME multiprocess.java_types_decode_log
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/java_decode_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/share/java/sonarfleet-types.jar ${CMAKE_CURRENT_SOURCE_DIR}/java)
set_tests_properties(multiprocess.java_types_decode_log PROPERTIES LABELS multiprocess TIMEOUT 180 RUN_SERIAL TRUE)

add_test(NAME multiprocess.agents_localize_and_reach_goals
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/agent_lockstep_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.agents_localize_and_reach_goals PROPERTIES LABELS multiprocess TIMEOUT 300 RUN_SERIAL TRUE)

# Issue 6: fleet-log / fleet-replay end to end (two replays give the same offline localization),
# and lcm-spy with the fleet view under Xvfb (scripts/fleet-spy), each in its own namespace.
add_test(NAME multiprocess.log_replay_determinism
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/log_replay_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.log_replay_determinism PROPERTIES LABELS multiprocess TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME multiprocess.fleet_spy_xvfb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_spy_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/dashboard/fleet-spy-screen.png)
set_tests_properties(multiprocess.fleet_spy_xvfb PROPERTIES LABELS multiprocess TIMEOUT 180 RUN_SERIAL TRUE)

# carmen2lcm as a process (no network: LCM log files only).
add_test(NAME cli.carmen2lcm
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/carmen2lcm_cli_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.carmen2lcm PROPERTIES TIMEOUT 180
  ENVIRONMENT SONARFLEET_SHARED_DATA_DIR=${SF_SHARED_DATA})
# localize-real on a real log (issue 4 item 7; LCM log files only).
add_test(NAME cli.localize_real
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/localize_real_cli_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.localize_real PROPERTIES TIMEOUT 180
  ENVIRONMENT SONARFLEET_SHARED_DATA_DIR=${SF_SHARED_DATA})

# Issue 5, item 8: the whole fleet (fleet-sim lockstep, agents, fleet-server on SQLite, fleetctl)
# as separate processes in one private network namespace (tests/fleet_run.sh). The full-size
# classroom run (8 robots, 40 tasks) is `scripts/eval fleet-classroom`.
add_test(NAME multiprocess.fleet_classroom
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_classroom_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 4 12)
# Issue 5 item 8 at its size: 8 robots, 40 tasks, one network namespace per host.
add_test(NAME multiprocess.fleet_classroom_hosts
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_classroom_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 8 40 --hosts)
# The fault tests run one network namespace per robot host plus one for the server and the
# simulator, joined by a bridge (tests/fleet_run.sh --hosts, scripts/lib/netns.sh).
foreach(fault kill-agent kill-server link-cut drop20)
  string(REPLACE "-" "_" fault_name ${fault})
  add_test(NAME multiprocess.fleet_${fault_name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_faults_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${fault} --hosts)
endforeach()
add_test(NAME multiprocess.netns_hosts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_hosts_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.fleet_link_cut multiprocess.fleet_drop20 PROPERTIES
  LABELS multiprocess TIMEOUT 300 RUN_SERIAL TRUE)
set_tests_properties(multiprocess.netns_hosts PROPERTIES LABELS multiprocess TIMEOUT 180)
add_test(NAME multiprocess.fleet_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_bad_input_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
# Enabled again: with traffic (docs/traffic.md) and the per-reading MCL fit (robots no longer
# leave their tasks to re-localize), 8 of 8 runs did all 12 tasks with zero collisions.
set_tests_properties(multiprocess.fleet_classroom multiprocess.fleet_classroom_hosts multiprocess.fleet_kill_agent multiprocess.fleet_kill_server
  multiprocess.fleet_bad_input PROPERTIES LABELS multiprocess TIMEOUT 300 RUN_SERIAL TRUE)
# kill-agent runs at 2x real time and took 200 s once (the survivor lost its localization
# again and again beside the killed robot's body): bound 360 s (tests/fleet_faults_test.sh).
set_tests_properties(multiprocess.fleet_kill_agent PROPERTIES TIMEOUT 450)

# Issue 5, items 1 and 5: server with no map, the rig uploads, an agent fetches the served map
# and localizes on it, a second version is taken while localized, a restarted server serves
# the newest stored version (tests/map_upload_test.sh).
add_test(NAME multiprocess.map_upload
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/map_upload_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.map_upload PROPERTIES LABELS multiprocess TIMEOUT 300 RUN_SERIAL TRUE)
# Issue 6 item 3: fleet-log --split-mb rotates (fleet-logger), nothing lost at the switches.
# scripts/demo's pipeline (rig -> server -> agents), small.
add_test(NAME multiprocess.demo_pipeline
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_pipeline_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.demo_pipeline PROPERTIES LABELS multiprocess TIMEOUT 400 RUN_SERIAL TRUE)
add_test(NAME multiprocess.fleet_log_rotation
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_log_rotation_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.fleet_log_rotation PROPERTIES LABELS multiprocess TIMEOUT 120 RUN_SERIAL TRUE)
# Issue 5, item 3: traffic. 6 robots swap ends through a corridor one robot wide (maps/corridor).
add_test(NAME multiprocess.fleet_corridor
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fleet_corridor_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} --hosts)
set_tests_properties(multiprocess.fleet_corridor PROPERTIES LABELS multiprocess TIMEOUT 600 RUN_SERIAL TRUE)
# Enabled: 20 of 20 runs passed after the jam and contact fixes (docs/traffic.md, "The corridor jam");
# after the held-back fix 99 of 100, no jam (docs/traffic.md, "Held back for good").
# Issue 3 items 4 and 7: the rig's online mode (calibration-rig drive) against fleet-sim in
# lockstep, one private network namespace: the robot steered on its own SLAM pose, the
# calibration floors checked against the simulator's truth (docs/rig-online.md).
add_test(NAME multiprocess.rig_online
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rig_online_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multiprocess.rig_online PROPERTIES LABELS multiprocess TIMEOUT 180 RUN_SERIAL TRUE)
# The same, then the survey: a covering route through the classroom on the SLAM pose with the
# calibration just made, the navigation map's F1 against the ground truth.
add_test(NAME multiprocess.rig_online_survey
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rig_online_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} --survey)
set_tests_properties(multiprocess.rig_online_survey PROPERTIES LABELS multiprocess TIMEOUT 300 RUN_SERIAL TRUE)
