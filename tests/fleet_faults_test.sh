#!/usr/bin/env bash
# multiprocess.fleet_kill_agent / fleet_kill_server / fleet_link_cut / fleet_drop20
# (tests/fleet_run.sh --fault, every process on its own host namespace with --hosts):
# Two robots, four tasks (few enough that traffic between robots, not handled yet, does not
# decide the outcome; see docs/fleet-tests.md), at most 4x real time (kill-agent 2x). The victim is fixed
# (r0, the first robot) and the fault is triggered on the fleet's state in the database.
#   kill-agent: r0's agent is killed with -9 once its task is active; the task must be
#     re-dispatched and done by another robot, and every task done.
#   kill-server: fleet-server is killed with -9 after the first task is done and restarted on
#     the same SQLite --db: every submitted task must still be known, and all done.
#   link-cut: r0's link is cut once its task is active and restored once the server has
#     marked it silent and re-queued the task: the server must have done both, seen r0 again
#     (healthy after silent), r0 must finish a task after the restore, and every task be done.
#   drop20: every process drops 20 % of what it receives (the simulated bodies' channels are
#     exempt): every task done, and the processes' own counts show a 15-25 % drop.
# usage: tests/fleet_faults_test.sh BIN ROOT FAULT [--hosts]
set -euo pipefail
bin="$1"; root="$2"; fault="$3"; shift 3
# kill-agent at 2x: the victim's body stops where the kill (polled on the wall clock) caught
# it, and at 4x it had gone up to 1 m further on a loaded machine, once into the survivor's
# path ("path blocked by obstacles the map does not show", the task failed).
speed=4 wall_s=240; [ "$fault" = kill-agent ] && speed=2 wall_s=360
. "$root/tests/lib/failed_runs.sh"
failed_runs_begin "fault-$fault" "$bin"  # a failed run's logs are kept (tests/lib/failed_runs.sh)
json="$("$root/tests/fleet_run.sh" "$bin" "$root" --robots 2 --tasks 4 --seed 4 --fault "$fault" \
  --speed "$speed" --max-sim-s 900 --max-wall-s "$wall_s" --out "$FAILED_RUN_DIR" "$@" | tail -n1)"
echo "$json"
python3 - "$json" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
want = [("tasks_known", r["tasks"]), ("tasks_done", r["tasks"])]
fails = [f"{k} = {r[k]}, want {v}" for k, v in want if r[k] != v]
if r["fault"] in ("kill-agent", "link-cut"):
    if r["victim"] != "r0" or not r["victim_task"]:
        fails.append(f"no fault on r0 (victim '{r['victim']}', task '{r['victim_task']}': r0's task never became active)")
if r["fault"] == "kill-agent" and r["victim_task"]:
    if not r["victim_task_done_by"]:
        fails.append(f"the killed robot's task {r['victim_task']} was not done")
    elif r["victim_task_done_by"] == r["victim"]:
        fails.append(f"{r['victim_task']} done by the killed robot {r['victim']}")
if r["fault"] == "link-cut":
    if r["victim_silent_requeues"] < 1:
        fails.append("the server never re-queued r0's task as 'robot r0 is silent'")
    if r["victim_rejoined"] < 1:
        fails.append("the server never saw r0 again after the link came back")
    if r["victim_done_after_restore"] < 1:
        fails.append("r0 finished no task after the link came back")
if r["fault"] == "drop20":
    # Processes: each agent, the server, the simulator and fleetctl at least once.
    if r["drop_processes"] < r["robots"] + 3:
        fails.append(f"{r['drop_processes']} processes reported drops, want >= {r['robots'] + 3}")
    # 1000+ droppable messages: Binomial(n, 0.2) has sd <= 1.3 % there, the band is > 3.8 sd.
    if r["drop_received"] < 500:
        fails.append(f"only {r['drop_received']} droppable messages received, want >= 500")
    else:
        pct = 100.0 * r["drop_dropped"] / r["drop_received"]
        if not 15.0 <= pct <= 25.0:
            fails.append(f"{pct:.1f} % of messages dropped, want 15-25 %")
for f in fails: print("FAIL:", f)
sys.exit(1 if fails else 0)
PY
