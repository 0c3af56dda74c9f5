#!/usr/bin/env bash
# tests/fleet_run.sh BIN ROOT [--world W] [--robots N] [--tasks T] [--seed S] [--fault F]
#                    [--hosts] [--victim ID] [--max-sim-s S] [--max-wall-s S] [--speed X] [--out DIR]
#                    [--map MAP.yaml [--calibration CAL.yaml]] [--fleet-true-like WORLD:ROBOT]
# The whole fleet as separate processes over real UDP multicast: fleet-sim in lockstep, one
# Env FLEET_RUN_LOG_CHANNELS: lcm-logger channel regex for events.lcmlog (default: SIM_EVENT,
# TASK_STATUS, GROUND_TRUTH_* and STATUS_*, what fleet-render needs to score the run).
# Env FLEET_RUN_AGENT_ARGS: extra fleet-agent flags (e.g. --no-calibration).
# fleet-agent per robot, fleet-server with an SQLite --db, and T tasks at seeded random free
# targets submitted by fleetctl. Without --hosts every process shares one private network
# namespace (scripts/isolated); with --hosts each robot's agent runs in its own namespace
# ("host") and the server, simulator, fleetctl and lcm-logger in a server namespace, joined by
# a bridge (scripts/lib/netns.sh). The simulator is one process, so the robots' bodies live
# on the server host and each agent reaches its body over the bridge too.
# --map: the map the fleet works on is MAP.yaml (the rig's sonar map, scripts/demo) instead of
# the world's ground truth (sim-map): the server starts with no map, `calibration-rig upload`
# hands it MAP.yaml (and CAL.yaml, the rig robot's calibration) and the agents, started with
# no map, fetch the served version. Task targets are still drawn from the world's ground
# truth (free spots of the room, as the teacher knows them).
# --fleet-true-like WORLD:ROBOT: every simulated robot has ROBOT's true wheels and sonar mounts
# (fleet-sim --true-like; scripts/demo: calibration-eval:ref, the robot the rig calibrated), and
# CAL.yaml, relabelled for each robot (robot_id, model default: the model the agents run),
# is uploaded for each of them too, so every agent gets a calibration that is really its own.
# Each agent gets its own MCL seed: seed * 100 + its index.
# Faults (--fault), each on one robot fixed by --victim (default: the first robot) and
# triggered on the fleet's state (the database), not on a wall-clock time:
#   none;
#   kill-agent: once the victim's task is active its agent is killed with -9; its body stands
#     still, answering the lockstep clock with sim-wander --still; the server must mark it
#     silent and give the task to another robot;
#   kill-server: kill -9 after the first task is done, restarted on the same --db: no task
#     may be lost;
#   link-cut (needs --hosts): once the victim's task is active its link is cut (its bridge
#     port down) and its body stands still (sim-wander --still on the server host: the
#     lockstep simulator would wait for the unreachable agent); once the server has marked it
#     silent and re-queued its task, the stand-in stops and the link comes back: the robot
#     must rejoin (the server marks it healthy again) and every task be done;
#   drop20: every process discards 20 % of the messages it receives (SONARFLEET_DROP_PERCENT,
#     core/bridge/process_support.h; the simulated bodies' channels are exempt).
# Prints ONE JSON object on its last line: tasks, tasks_done, collisions, deadlocks (wait
# cycles the server's traffic detected and broke: its "traffic deadlock" lines), unfinished
# (tasks neither done nor failed when the run hit its bound), goals_elsewhere (goals reported
# reached more than 0.5 m from the robot's true place; -1: not scored), mean_task_s (first assignment
# to done, sim time), sim_s, ...
# Exit 0 whether or not the fleet succeeded; the callers assert (tests/fleet_*_test.sh).
set -euo pipefail
bin="$(cd "$1" && pwd)"; root="$(cd "$2" && pwd)"; shift 2
args=("$@")
world=classroom; robots=4; tasks=8; seed=1; fault=none; max_sim_s=600; max_wall_s=200; speed=0; out=""
hosts=0; victim=""; rig_map=""; rig_calibration=""; true_like=""
while [ $# -gt 0 ]; do
  case "$1" in
    --hosts) hosts=1; shift; continue;;
  esac
  [ $# -ge 2 ] || { echo "fleet_run.sh: flag '$1' needs a value" >&2; exit 2; }
  case "$1" in
    --world) world="$2";; --robots) robots="$2";; --tasks) tasks="$2";; --seed) seed="$2";;
    --fault) fault="$2";; --max-sim-s) max_sim_s="$2";; --max-wall-s) max_wall_s="$2";;
    --speed) speed="$2";; --out) out="$2";; --victim) victim="$2";;
    --map) rig_map="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")";;
    --calibration) rig_calibration="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")";;
    --fleet-true-like) true_like="$2";;
    *) echo "fleet_run.sh: unknown flag '$1'" >&2; exit 2;;
  esac
  shift 2
done
case "$fault" in
  none|kill-agent|kill-server|drop20) ;;
  link-cut) [ "$hosts" = 1 ] || { echo "fleet_run.sh: --fault link-cut needs --hosts" >&2; exit 2; };;
  *) echo "fleet_run.sh: unknown --fault '$fault'" >&2; exit 2;;
esac
[ -z "$rig_calibration" ] || [ -n "$rig_map" ] || { echo "fleet_run.sh: --calibration needs --map" >&2; exit 2; }
[ -z "$rig_map" ] || [ -f "$rig_map" ] || { echo "fleet_run.sh: --map $rig_map: no such file" >&2; exit 2; }
if [ "$hosts" = 0 ] && [ "${SONARFLEET_ISOLATED:-}" != 1 ]; then
  # One private namespace for the whole run, this script included.
  exec "$root/scripts/isolated" "$0" "$bin" "$root" "${args[@]}"
fi
. "$root/scripts/lib/netns.sh"

tmp="$(mktemp -d)"; net=""; pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -z "$net" ] || netns_destroy "$net"
  if [ -n "$out" ]; then mkdir -p "$out" && cp -r "$tmp"/. "$out"/; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

"$bin/sim-map" --world "$world" --out "$tmp/map.yaml" >/dev/null
"$bin/fleetctl" keygen --out "$tmp/keys.yaml" >/dev/null
python3 "$root/tests/fleet_targets.py" "$tmp/map.yaml" "$tasks" "$seed" >"$tmp/targets.txt"
ids="$("$bin/fleet-sim" --world "$world" --robots "$robots" --list-robots | tr '\n' ' ')"
[ -n "$victim" ] || victim="${ids%% *}"
case " $ids" in *" $victim "*) ;; *) echo "fleet_run.sh: --victim '$victim' is not one of: $ids" >&2; exit 2;; esac

# on HOST CMD...: CMD on HOST (the robot's id, or srv), exec'd (so `on ... &` gives its pid).
# Under drop20 every process gets its own drop seed.
drop_k=0
on() {
  local h="$1"; shift
  if [ "$fault" = drop20 ]; then
    export SONARFLEET_DROP_PERCENT=20 SONARFLEET_DROP_SEED=$((seed * 1000 + drop_k))
  fi
  if [ "$hosts" = 1 ]; then netns_exec "$net" "$h" "$@"; else exec "$@"; fi
}
if [ "$hosts" = 1 ]; then
  net="$(netns_new_name sf)"
  # shellcheck disable=SC2086
  netns_create "$net" srv $ids
fi

set +e  # from here on a failed step (a kill of a process that already died) is not the end
db="$tmp/fleet.db"; q() { sqlite3 -cmd ".timeout 2000" "$db" "$1" 2>/dev/null || echo 0; }
agent_map=(--map "$tmp/map.yaml"); server_map=(--map "$tmp/map.yaml")
[ -z "$rig_map" ] || { agent_map=(); server_map=(); }  # both get the uploaded map from the server
(on srv lcm-logger -q -c "${FLEET_RUN_LOG_CHANNELS:-SIM_EVENT|TASK_STATUS|GROUND_TRUTH_.*|STATUS_.*}" "$tmp/events.lcmlog") &
logger=$!; pids+=("$logger")
read -r -a agent_args <<<"${FLEET_RUN_AGENT_ARGS:-}"
agent_k=0
for id in $ids; do
  drop_k=$((drop_k + 1))
  (on "$id" "$bin/fleet-agent" --robot "$id" "${agent_map[@]}" --seed $((seed * 100 + agent_k)) \
    --fleet-key "$tmp/keys.yaml" "${agent_args[@]}") 2>"$tmp/agent-$id.log" &
  pids+=("$!"); eval "agent_${id//-/_}=$!"
  agent_k=$((agent_k + 1))
done
start_server() {
  drop_k=$((drop_k + 1))
  (on srv "$bin/fleet-server" "${server_map[@]}" --fleet-key "$tmp/keys.yaml" --db "$db" --report-period 5) \
    2>>"$tmp/fleet-server.log" &
  server=$!; pids+=("$server")
}
start_server
if [ -n "$rig_map" ]; then
  # The rig hands over its map (and calibration); upload waits until the server serves it.
  upload=(--map "$rig_map"); [ -z "$rig_calibration" ] || upload+=(--calibration "$rig_calibration")
  (on srv "$bin/calibration-rig" upload --server-key "$tmp/keys.yaml" "${upload[@]}" \
    --description "the rig's sonar map" --timeout-s 60) >"$tmp/upload.log" 2>&1 ||
    { echo "fleet_run.sh: the upload of $rig_map failed:" >&2; cat "$tmp/upload.log" >&2; exit 1; }
  if [ -n "$true_like" ] && [ -n "$rig_calibration" ]; then
    for id in $ids; do
      sed -e "s/^robot_id: .*/robot_id: $id/" -e "s/^model: .*/model: default/" "$rig_calibration" >"$tmp/$id.calibration.yaml"
      (on srv "$bin/calibration-rig" upload --server-key "$tmp/keys.yaml" --calibration "$tmp/$id.calibration.yaml" \
        --timeout-s 30) >>"$tmp/upload.log" 2>&1 ||
        { echo "fleet_run.sh: the upload of $id's calibration failed:" >&2; cat "$tmp/upload.log" >&2; exit 1; }
    done
  fi
fi
sim_truth=(); [ -z "$true_like" ] || sim_truth=(--true-like "$true_like")
n=0; attempts=3; [ "$fault" = drop20 ] && attempts=6  # a dropped submit or answer is retried
while read -r x y; do
  n=$((n + 1))
  # The first ones may go out before the server listens: fleetctl says so, and we retry.
  for attempt in $(seq "$attempts"); do
    drop_k=$((drop_k + 1))
    (on srv "$bin/fleetctl" submit --id "t$n" --x "$x" --y "$y" --key "$tmp/keys.yaml") >>"$tmp/fleetctl.log" 2>&1 && break
    echo "submit t$n failed (attempt $attempt)" >>"$tmp/fleetctl.log"
  done
done <"$tmp/targets.txt"
# The simulator starts once every task is queued, so that a seeded run is the same run.
drop_k=$((drop_k + 1))
(on srv "$bin/fleet-sim" --world "$world" --robots "$robots" --lockstep --speed "$speed" --duration "$max_sim_s" \
  --seed "$seed" --quiet --summary "$tmp/summary.txt" "${sim_truth[@]}") 2>"$tmp/fleet-sim.log" &
sim=$!; pids+=("$sim")

# The victim's body standing still in the simulator (it answers the lockstep clock), on HOST.
stand_in=""
stand_still() {
  (on "$1" "$bin/sim-wander" --robot "$victim" --world "$world" --seed "$seed" --still) 2>>"$tmp/wander-$victim.log" &
  stand_in=$!; pids+=("$stand_in")
}
victim_task() { q "select id from tasks where state = 'active' and robot_id = '$victim' limit 1"; }
stage=0; t0=$SECONDS
while kill -0 "$sim" 2>/dev/null && [ $((SECONDS - t0)) -lt "$max_wall_s" ]; do
  finished="$(q "select count(*) from tasks where state in ('done','failed','canceled')")"
  [ "${finished:-0}" -ge "$(wc -l <"$tmp/targets.txt")" ] && break
  case "$fault:$stage" in
    kill-agent:0)
      task="$(victim_task)"
      if [ -n "$task" ] && [ "$task" != 0 ]; then
        p="agent_${victim//-/_}"; kill -9 "${!p}"
        stand_still "$victim"
        echo "{\"victim\": \"$victim\", \"task\": \"$task\"}" >"$tmp/fault.json"; stage=1
      fi;;
    kill-server:0)
      if [ "$(q "select count(*) from tasks where state = 'done'")" -ge 1 ]; then
        kill -9 "$server"; wait "$server" 2>/dev/null || true; sleep 1
        echo "fleet-server: (killed with -9, restarting)" >>"$tmp/fleet-server.log"
        start_server; stage=1; echo "{\"killed_server\": true}" >"$tmp/fault.json"
        # No reads while the new server opens the database: TaskStore sets no busy timeout, and
        # one poll holding a read lock then made the restart fail ("database is locked").
        for _ in $(seq 600); do
          [ "$(grep -c "tasks loaded" "$tmp/fleet-server.log")" -ge 2 ] && break
          kill -0 "$server" 2>/dev/null || break
          sleep 0.1
        done
      fi;;
    link-cut:0)
      task="$(victim_task)"
      if [ -n "$task" ] && [ "$task" != 0 ]; then
        netns_cut "$net" "$victim"; stand_still srv
        echo "{\"victim\": \"$victim\", \"task\": \"$task\"}" >"$tmp/fault.json"; stage=1
        cut_seq="$(q "select coalesce(max(seq), 0) from events")"
      fi;;
    link-cut:1)
      # Restore once the server has noticed: the victim marked silent and its task re-queued.
      if [ "$(q "select count(*) from events where seq > $cut_seq and state = 'queued' and reason = 'robot $victim is silent'")" -ge 1 ]; then
        kill -TERM "$stand_in"; wait "$stand_in" 2>/dev/null || true
        netns_restore "$net" "$victim"; stage=2
        restore_seq="$(q "select coalesce(max(seq), 0) from events")"
        echo "{\"victim\": \"$victim\", \"task\": \"$task\", \"restore_seq\": $restore_seq}" >"$tmp/fault.json"
      fi;;
  esac
  sleep 0.1
done
echo "$((SECONDS - t0))" >"$tmp/wall_s"
kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null || true
kill -TERM "$server" 2>/dev/null; wait "$server" 2>/dev/null || true
for id in $ids; do p="agent_${id//-/_}"; kill -TERM "${!p}" 2>/dev/null || true; done
for id in $ids; do p="agent_${id//-/_}"; wait "${!p}" 2>/dev/null || true; done
sleep 0.5; kill -INT "$logger" 2>/dev/null || true
for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done  # sim-wander too
wait 2>/dev/null || true
pids=()
[ -z "$net" ] || { netns_destroy "$net"; net=""; }

q() { sqlite3 "$tmp/fleet.db" "$1" 2>/dev/null || true; }
done_n="$(q "select count(*) from tasks where state = 'done'")"
known="$(q "select count(*) from tasks")"
failed="$(q "select count(*) from tasks where state in ('failed','canceled')")"
# Task time: first assignment to done, both in sim time (tasks are submitted before the
# simulator starts, on the wall clock).
mean="$(q "select coalesce(round(avg(t.updated_utime - (select min(e.utime) from events e where e.task_id = t.id and e.state = 'assigned')) / 1e6, 2), -1) from tasks t where t.state = 'done'")"
redispatch="$(q "select count(*) from events where state = 'queued' and reason not in ('', 'submitted')")"
collisions="$(awk '!/^#/ {s += $6} END {print s + 0}' "$tmp/summary.txt" 2>/dev/null || echo -1)"
sim_s="$(sed -n 's/.*sim time \([0-9.]*\) s.*/\1/p' "$tmp/summary.txt" 2>/dev/null || true)"
kinds="$(python3 "$root/tests/fleet_events.py" "$tmp/events.lcmlog" 2>"$tmp/collisions.txt" | tail -n1 || true)"
wall_c="$(sed -n 's/.*"wall_collisions": \([0-9]*\).*/\1/p' <<<"$kinds")"
robot_c="$(sed -n 's/.*"robot_collisions": \([0-9]*\).*/\1/p' <<<"$kinds")"
deadlocks="$(grep -c "^fleet-server: traffic deadlock" "$tmp/fleet-server.log" || true)"
# Goals an agent reported reached more than 0.5 m from where it truly was (a robot localized
# at a look-alike place), scored with the simulator's truth by fleet-render.
elsewhere="$("$bin/fleet-render" "$tmp/events.lcmlog" --world "$world" --out "$tmp/run.png" --json 2>>"$tmp/render.log" |
  tail -n1 | python3 -c 'import json, sys; print(sum(r["goals_elsewhere"] for r in json.load(sys.stdin)["robots"].values()))' 2>>"$tmp/render.log" || echo -1)"
victim_out=""; victim_task=""; done_by=""; silent=0; rejoined=0; after=0
if [ -f "$tmp/fault.json" ] && grep -q victim "$tmp/fault.json"; then
  victim_out="$victim"
  victim_task="$(sed -n 's/.*"task": "\([^"]*\)".*/\1/p' "$tmp/fault.json")"
  done_by="$(q "select robot_id from tasks where id = '$victim_task' and state = 'done'")"
  silent="$(q "select count(*) from events where state = 'queued' and reason = 'robot $victim is silent'")"
  restore_seq="$(sed -n 's/.*"restore_seq": \([0-9]*\).*/\1/p' "$tmp/fault.json")"
  if [ -n "$restore_seq" ]; then
    # Rejoined: the server saw the victim again (health back from silent), and tasks it
    # was assigned after the restore.
    rejoined="$(grep -c "robot $victim is [a-z_]* (was silent)" "$tmp/fleet-server.log" || true)"
    after="$(q "select count(*) from events where seq > $restore_seq and state = 'done' and robot_id = '$victim'")"
  fi
fi
# drop20: every process prints "sonarfleet-drop: ... dropped D of R received messages" at exit.
drop_r=0; drop_d=0; drop_procs=0
if [ "$fault" = drop20 ]; then
  read -r drop_procs drop_d drop_r < <(cat "$tmp"/*.log | awk '/^sonarfleet-drop:/ {
    for (i = 1; i <= NF; i++) { if ($i == "dropped") d += $(i + 1); if ($i == "of") r += $(i + 1) } n++ }
    END {print n + 0, d + 0, r + 0}')
fi
{ echo "== summary"; cat "$tmp/summary.txt" 2>/dev/null; echo "== tasks"; q "select id, state, robot_id, attempts, reason from tasks"
  echo "== collisions"; cat "$tmp/collisions.txt"; echo "== fleet-server"; grep -h "robot .* is \|killed" "$tmp/fleet-server.log" | tail -8
  grep -h "traffic deadlock" "$tmp/fleet-server.log" | tail -4
  tail -3 "$tmp/fleet-server.log"; echo "== agents"; for f in "$tmp"/agent-*.log; do grep -v "^sonarfleet-drop" "$f" | tail -n1; done
  grep -h "^sonarfleet-drop" "$tmp"/*.log 2>/dev/null | head -12 || true; } >&2
printf '{"world": "%s", "robots": %s, "tasks": %s, "tasks_known": %s, "tasks_done": %s, "tasks_failed": %s, "collisions": %s, "wall_collisions": %s, "robot_collisions": %s, "deadlocks": %s, "unfinished": %s, "goals_elsewhere": %s, "mean_task_s": %s, "sim_s": %s, "wall_s": %s, "redispatches": %s, "fault": "%s", "victim": "%s", "victim_task": "%s", "victim_task_done_by": "%s", "seed": %s, "hosts": %s, "victim_silent_requeues": %s, "victim_rejoined": %s, "victim_done_after_restore": %s, "drop_processes": %s, "drop_received": %s, "drop_dropped": %s}\n' \
  "$world" "$robots" "$tasks" "${known:-0}" "${done_n:-0}" "${failed:-0}" "$collisions" "${wall_c:--1}" "${robot_c:--1}" "${deadlocks:-0}" "$((tasks - ${done_n:-0} - ${failed:-0}))" "${elsewhere:--1}" \
  "${mean:--1}" "${sim_s:--1}" "$(cat "$tmp/wall_s" 2>/dev/null || echo -1)" "${redispatch:-0}" "$fault" "$victim_out" "$victim_task" "$done_by" "$seed" \
  "$([ "$hosts" = 1 ] && echo true || echo false)" "${silent:-0}" "${rejoined:-0}" "${after:-0}" "$drop_procs" "$drop_r" "$drop_d"
