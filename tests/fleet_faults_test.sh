#!/usr/bin/env bash
# multiprocess.fleet_kill_agent / multiprocess.fleet_kill_server (tests/fleet_run.sh --fault):
# Two robots, four tasks (few enough that traffic between robots, not handled yet, does not
# decide the outcome; see docs/fleet-tests.md), at most 4x real time so that the fault,
# injected on the wall clock (the test polls the database every second), lands mid-task.
#   kill-agent: the agent of the first robot to work on a task is killed with -9 mid-task;
#     its task must be re-dispatched and done by another robot, and every task done.
#   kill-server: fleet-server is killed with -9 after the first task is done and restarted on
#     the same SQLite --db: every submitted task must still be known, and all done.
set -euo pipefail
bin="$1"; root="$2"; fault="$3"
json="$("$root/tests/fleet_run.sh" "$bin" "$root" --robots 2 --tasks 4 --seed 4 --fault "$fault" \
  --speed 4 --max-sim-s 900 --max-wall-s 150 | tail -n1)"
echo "$json"
python3 - "$json" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
want = [("tasks_known", r["tasks"]), ("tasks_done", r["tasks"])]
fails = [f"{k} = {r[k]}, want {v}" for k, v in want if r[k] != v]
if r["fault"] == "kill-agent":
    if not r["victim_task"]:
        fails.append("no agent was killed (no task became active)")
    elif not r["victim_task_done_by"]:
        fails.append(f"the killed robot's task {r['victim_task']} was not done")
    elif r["victim_task_done_by"] == r["victim"]:
        fails.append(f"{r['victim_task']} done by the killed robot {r['victim']}")
for f in fails: print("FAIL:", f)
sys.exit(1 if fails else 0)
PY
