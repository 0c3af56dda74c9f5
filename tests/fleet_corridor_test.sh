#!/usr/bin/env bash
# multiprocess.fleet_corridor (issue 5, items 3 and 8): the corridor world (maps/corridor:
# two rooms joined by a 3 m corridor one robot wide), 6 robots, three in each room, swap
# ends: task tN, pinned to robot r(N-1), goes to the start of a robot in the other room. The
# whole fleet runs as in tests/fleet_run.sh (lockstep fleet-sim, agents, fleet-server,
# fleetctl). Every task must be done within the bounds, with no robot-robot contact and no
# deadlock.
#
# tests/fleet_run.sh draws random targets and does not pin tasks to robots; until it can
# (see docs/traffic.md), this script runs it with a ROOT whose tests/fleet_targets.py prints
# the swap targets and a BIN whose fleetctl adds --robot to every submit.
#   tests/fleet_corridor_test.sh BIN ROOT [--eval] [--out DIR] [--hosts]   (--eval: report only,
#   exit 0; --out: keep every log, as fleet_run.sh --out; --hosts: each process on its own host
#   namespace, as fleet_run.sh --hosts)
# The last line is fleet_run.sh's JSON object (tasks, tasks_done, collisions, deadlocks,
# mean_task_s, sim_s, ...).
set -euo pipefail
bin="$(cd "$1" && pwd)"; root="$(cd "$2" && pwd)"; shift 2
mode=check; extra=(); out_given=0
while [ $# -gt 0 ]; do
  case "$1" in
    --eval) mode=--eval;;
    --out) extra+=(--out "$2"); out_given=1; shift;;
    --hosts) extra+=(--hosts);;
    *) echo "fleet_corridor_test.sh: unknown flag '$1'" >&2; exit 2;;
  esac
  shift
done
. "$root/tests/lib/failed_runs.sh"
work="$(mktemp -d)"
if [ "$out_given" = 0 ]; then
  failed_runs_begin "corridor" "$bin"  # a failed run's logs are kept (tests/lib/failed_runs.sh)
  extra+=(--out "$FAILED_RUN_DIR")
fi
trap 'status=$?; rm -rf "$work"; failed_runs_exit $status' EXIT
mkdir -p "$work/bin" "$work/root/tests"
for f in "$bin"/*; do ln -s "$f" "$work/bin/"; done
rm "$work/bin/fleetctl"
cat >"$work/bin/fleetctl" <<EOF
#!/usr/bin/env bash
# fleetctl, with task tN pinned to robot r(N-1) on submit.
robot=""; prev=""
for a in "\$@"; do [ "\$prev" = --id ] && robot="r\$((\${a#t} - 1))"; prev="\$a"; done
if [ "\${1:-}" = submit ] && [ -n "\$robot" ]; then exec "$bin/fleetctl" "\$@" --robot "\$robot"; fi
exec "$bin/fleetctl" "\$@"
EOF
chmod +x "$work/bin/fleetctl"
ln -s "$root/scripts" "$work/root/scripts"
ln -s "$root/tests/fleet_events.py" "$work/root/tests/fleet_events.py"
# r0-r2 (west) take the east starts of r5, r4, r3; r3-r5 take the west starts of r2, r1, r0.
printf '#!/usr/bin/env python3\nprint("8.4 0.6\\n9.4 2.0\\n9.4 3.0\\n1.2 2.6\\n1.2 1.75\\n1.2 0.9")\n' \
  >"$work/root/tests/fleet_targets.py"
json="$("$root/tests/fleet_run.sh" "$work/bin" "$work/root" --world corridor --robots 6 --tasks 6 --seed 1 \
  --max-sim-s 900 --max-wall-s 420 "${extra[@]}" | tail -n1)"
status=0
# Robot-robot contacts are what traffic must prevent. Wall hits are counted and reported
# but not asserted here: they happen while an agent explores to (re)localize, before or
# outside any reserved route (docs/fleet-tests.md, docs/traffic.md).
python3 - "$json" >&2 <<'PY' || status=1
import json, sys
r = json.loads(sys.argv[1])
fails = [f"{k} = {r[k]}, want {v}" for k, v in
         [("tasks_known", 6), ("tasks_done", 6), ("robot_collisions", 0), ("deadlocks", 0), ("unfinished", 0)] if r[k] != v]
if r["wall_collisions"]: print(f"note: {r['wall_collisions']} wall collision(s) (not asserted)")
for f in fails: print("FAIL:", f)
sys.exit(1 if fails else 0)
PY
echo "$json"
[ "$mode" = --eval ] && exit 0
exit $status
