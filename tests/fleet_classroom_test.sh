#!/usr/bin/env bash
# multiprocess.fleet_classroom: the whole fleet in lockstep on the classroom world (ROBOTS
# agents, fleet-server with an SQLite --db, TASKS seeded random free targets from fleetctl).
# Every task must be done, with zero collisions (robot-robot or wall, from fleet-sim's summary)
# and no task left unfinished at the sim-time bound, and no goal reported reached while the
# robot was truly elsewhere, beyond one (goals_elsewhere: more than 0.5 m from where it believed
# it was, by the simulator's truth, fleet-render; -1, not scored, fails too). In 25 runs of 8
# robots x 40 tasks at 5083938 (seeds 1-25) one run had 1 and the others 0; before the rival
# audit runs had 2-8, so more than one is a regression. One is printed as a NOTE.
# Issue 5 item 8's size is 8 robots and 40 tasks, each process on its own host namespace
# (--hosts); `scripts/eval fleet-classroom` is the same run on one namespace.
#   tests/fleet_classroom_test.sh BIN ROOT [ROBOTS TASKS [--hosts]]
# A failed run's logs are kept (tests/lib/failed_runs.sh).
set -euo pipefail
bin="$1"; root="$2"; robots="${3:-4}"; tasks="${4:-12}"; hosts=("${@:5}")
. "$root/tests/lib/failed_runs.sh"
failed_runs_begin "classroom-$robots-$tasks${hosts:+-hosts}" "$bin"
json="$("$root/tests/fleet_run.sh" "$bin" "$root" --robots "$robots" --tasks "$tasks" --seed 2 \
  --max-sim-s 900 --max-wall-s 300 --out "$FAILED_RUN_DIR" "${hosts[@]}" | tail -n1)"
echo "$json"
status=0
python3 - "$json" <<'PY' || status=1
import json, sys
r = json.loads(sys.argv[1])
fails = [f"{k} = {r[k]}, want {v}" for k, v in
         [("tasks_known", r["tasks"]), ("tasks_done", r["tasks"]), ("collisions", 0), ("deadlocks", 0), ("unfinished", 0)] if r[k] != v]
if not 0 <= r["goals_elsewhere"] <= 1: fails.append(f"goals_elsewhere = {r['goals_elsewhere']}, want at most 1")
elif r["goals_elsewhere"]: print("NOTE: goals_elsewhere = 1 (a goal reported reached at a wrong place)")
for f in fails: print("FAIL:", f)
sys.exit(1 if fails else 0)
PY
exit $status
