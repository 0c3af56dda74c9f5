#!/usr/bin/env bash
# tests/fleet_run.sh BIN ROOT [--world W] [--robots N] [--tasks T] [--seed S] [--fault F]
#                    [--max-sim-s S] [--max-wall-s S] [--speed X] [--out DIR]
# The whole fleet as separate processes over real UDP multicast inside one private network
# namespace (scripts/isolated): fleet-sim in lockstep, one fleet-agent per robot, fleet-server
# with an SQLite --db, and T tasks at seeded random free targets submitted by fleetctl.
# Faults (--fault): none; kill-agent (the agent of the first robot to get a task is killed
# mid-task and its body stands still, answering the lockstep clock with sim-wander --still: the server must
# mark it silent and give the task to another robot); kill-server (kill -9 after the first
# task is done, restarted on the same --db: no task may be lost).
# Prints ONE JSON object on its last line: tasks, tasks_done, collisions, deadlocks (tasks
# unfinished when the run hit its bound), mean_task_s (first assignment to done, sim time), sim_s, ...
# Exit 0 whether or not the fleet succeeded; the callers assert (tests/fleet_*_test.sh).
set -euo pipefail
bin="$1"; root="$2"; shift 2
world=classroom; robots=4; tasks=8; seed=1; fault=none; max_sim_s=600; max_wall_s=200; speed=0; out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --world) world="$2";; --robots) robots="$2";; --tasks) tasks="$2";; --seed) seed="$2";;
    --fault) fault="$2";; --max-sim-s) max_sim_s="$2";; --max-wall-s) max_wall_s="$2";;
    --speed) speed="$2";; --out) out="$2";;
    *) echo "fleet_run.sh: unknown flag '$1'" >&2; exit 2;;
  esac
  shift 2
done
case "$fault" in none|kill-agent|kill-server) ;; *) echo "fleet_run.sh: unknown --fault '$fault'" >&2; exit 2;; esac
tmp="$(mktemp -d)"
if [ -z "$out" ]; then trap 'rm -rf "$tmp"' EXIT; else mkdir -p "$out"; trap 'cp -r "$tmp"/. "$out"/; rm -rf "$tmp"' EXIT; fi
"$bin/sim-map" --world "$world" --out "$tmp/map.yaml" >/dev/null
"$bin/fleetctl" keygen --out "$tmp/keys.yaml" >/dev/null
python3 "$root/tests/fleet_targets.py" "$tmp/map.yaml" "$tasks" "$seed" >"$tmp/targets.txt"
ids="$("$bin/fleet-sim" --world "$world" --robots "$robots" --list-robots | tr '\n' ' ')"

"$root/scripts/isolated" bash -c '
  set -uo pipefail
  bin="$1"; tmp="$2"; world="$3"; robots="$4"; seed="$5"; fault="$6"; max_sim_s="$7"; max_wall_s="$8"
  speed="$9"; ids="${10}"; pids=()
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
  db="$tmp/fleet.db"; q() { sqlite3 -cmd ".timeout 2000" "$db" "$1" 2>/dev/null || echo 0; }
  lcm-logger -q -c "SIM_EVENT|TASK_STATUS" "$tmp/events.lcmlog" &
  logger=$!; pids+=($logger)
  for id in $ids; do
    "$bin/fleet-agent" --robot "$id" --map "$tmp/map.yaml" --seed "$seed" --fleet-key "$tmp/keys.yaml" \
      2>"$tmp/agent-$id.log" &
    pids+=($!); eval "agent_$id=$!"
  done
  start_server() {
    "$bin/fleet-server" --map "$tmp/map.yaml" --fleet-key "$tmp/keys.yaml" --db "$db" --report-period 5 \
      2>>"$tmp/fleet-server.log" &
    server=$!; pids+=($server)
  }
  start_server
  n=0
  while read -r x y; do
    n=$((n + 1))
    # The first ones may go out before the server listens: fleetctl says so, and we retry.
    for attempt in 1 2 3; do
      "$bin/fleetctl" submit --id "t$n" --x "$x" --y "$y" --key "$tmp/keys.yaml" >>"$tmp/fleetctl.log" 2>&1 && break
      echo "submit t$n failed (attempt $attempt)" >>"$tmp/fleetctl.log"
    done
  done <"$tmp/targets.txt"
  # The simulator starts once every task is queued, so that a seeded run is the same run.
  "$bin/fleet-sim" --world "$world" --robots "$robots" --lockstep --speed "$speed" --duration "$max_sim_s" \
    --seed "$seed" --quiet --summary "$tmp/summary.txt" 2>"$tmp/fleet-sim.log" &
  sim=$!; pids+=($sim)
  fault_done=0; t0=$SECONDS
  while kill -0 "$sim" 2>/dev/null && [ $((SECONDS - t0)) -lt "$max_wall_s" ]; do
    finished="$(q "select count(*) from tasks where state in (\"done\",\"failed\",\"canceled\")")"
    [ "${finished:-0}" -ge "$(wc -l <"$tmp/targets.txt")" ] && break
    if [ "$fault" = kill-agent ] && [ $fault_done = 0 ]; then
      victim="$(q "select robot_id from tasks where state = \"active\" order by updated_utime limit 1")"
      if [ -n "$victim" ] && [ "$victim" != 0 ]; then
        task="$(q "select id from tasks where state = \"active\" and robot_id = \"$victim\" limit 1")"
        p="agent_$victim"; kill -9 "${!p}"
        "$bin/sim-wander" --robot "$victim" --world "$world" --seed "$seed" --still 2>"$tmp/wander-$victim.log" &
        pids+=($!)
        echo "{\"victim\": \"$victim\", \"task\": \"$task\"}" >"$tmp/fault.json"; fault_done=1
      fi
    fi
    if [ "$fault" = kill-server ] && [ $fault_done = 0 ] && [ "$(q "select count(*) from tasks where state = \"done\"")" -ge 1 ]; then
      kill -9 "$server"; wait "$server" 2>/dev/null; sleep 1
      echo "fleet-server: (killed with -9, restarting)" >>"$tmp/fleet-server.log"
      start_server; fault_done=1; echo "{\"killed_server\": true}" >"$tmp/fault.json"
    fi
    sleep 1
  done
  echo "$((SECONDS - t0))" >"$tmp/wall_s"
  kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null
  kill -TERM "$server" 2>/dev/null; wait "$server" 2>/dev/null
  for id in $ids; do p="agent_$id"; kill -TERM "${!p}" 2>/dev/null; done
  sleep 0.5; kill -INT "$logger" 2>/dev/null
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done  # sim-wander too
  wait 2>/dev/null
  exit 0' run "$bin" "$tmp" "$world" "$robots" "$seed" "$fault" "$max_sim_s" "$max_wall_s" "$speed" "$ids"

q() { sqlite3 "$tmp/fleet.db" "$1" 2>/dev/null || true; }
done_n="$(q "select count(*) from tasks where state = 'done'")"
known="$(q "select count(*) from tasks")"
failed="$(q "select count(*) from tasks where state in ('failed','canceled')")"
# Task time: first assignment to done, both in sim time (tasks are submitted before the
# simulator starts, on the wall clock).
mean="$(q "select coalesce(round(avg(t.updated_utime - (select min(e.utime) from events e where e.task_id = t.id and e.state = 'assigned')) / 1e6, 2), -1) from tasks t where t.state = 'done'")"
redispatch="$(q "select count(*) from events where state = 'queued' and reason != ''")"
collisions="$(awk '!/^#/ {s += $6} END {print s + 0}' "$tmp/summary.txt" 2>/dev/null || echo -1)"
sim_s="$(sed -n 's/.*sim time \([0-9.]*\) s.*/\1/p' "$tmp/summary.txt" 2>/dev/null || true)"
kinds="$(python3 "$root/tests/fleet_events.py" "$tmp/events.lcmlog" 2>"$tmp/collisions.txt" | tail -n1 || true)"
wall_c="$(sed -n 's/.*"wall_collisions": \([0-9]*\).*/\1/p' <<<"$kinds")"
robot_c="$(sed -n 's/.*"robot_collisions": \([0-9]*\).*/\1/p' <<<"$kinds")"
victim=""; victim_task=""; done_by=""
if [ -f "$tmp/fault.json" ] && grep -q victim "$tmp/fault.json"; then
  victim="$(sed -n 's/.*"victim": "\([^"]*\)".*/\1/p' "$tmp/fault.json")"
  victim_task="$(sed -n 's/.*"task": "\([^"]*\)".*/\1/p' "$tmp/fault.json")"
  done_by="$(q "select robot_id from tasks where id = '$victim_task' and state = 'done'")"
fi
{ echo "== summary"; cat "$tmp/summary.txt" 2>/dev/null; echo "== tasks"; q "select id, state, robot_id, attempts, reason from tasks"
  echo "== collisions"; cat "$tmp/collisions.txt"; echo "== fleet-server"; tail -3 "$tmp/fleet-server.log"; echo "== agents"; tail -qn1 "$tmp"/agent-*.log; } >&2
printf '{"world": "%s", "robots": %s, "tasks": %s, "tasks_known": %s, "tasks_done": %s, "tasks_failed": %s, "collisions": %s, "wall_collisions": %s, "robot_collisions": %s, "deadlocks": %s, "mean_task_s": %s, "sim_s": %s, "wall_s": %s, "redispatches": %s, "fault": "%s", "victim": "%s", "victim_task": "%s", "victim_task_done_by": "%s", "seed": %s}\n' \
  "$world" "$robots" "$tasks" "${known:-0}" "${done_n:-0}" "${failed:-0}" "$collisions" "${wall_c:--1}" "${robot_c:--1}" "$((tasks - ${done_n:-0} - ${failed:-0}))" \
  "${mean:--1}" "${sim_s:--1}" "$(cat "$tmp/wall_s" 2>/dev/null || echo -1)" "${redispatch:-0}" "$fault" "$victim" "$victim_task" "$done_by" "$seed"
