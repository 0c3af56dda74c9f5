# Sourced by the fleet tests (tests/fleet_*_test.sh): every log of a run is kept when the
# test fails, so that a rare failure (in CI, on a clean clone) can be read afterwards.
#   failed_runs_begin NAME BIN   # sets FAILED_RUN_DIR, a fresh directory for fleet_run.sh --out,
#                                # and an EXIT trap (a script with its own calls failed_runs_exit)
# At exit with a status other than 0 the directory moves to $SONARFLEET_FAILED_RUNS/NAME-<utc
# time> (default BIN/../Testing/failed-runs, beside ctest's own logs) and its path is printed
# to stderr; at exit 0 it is removed.
failed_runs_begin() {
  FAILED_RUN_DIR="$(mktemp -d)"; FAILED_RUN_NAME="$1"; FAILED_RUN_BIN="$2"
  trap 'failed_runs_exit $?' EXIT
}
failed_runs_exit() {
  local status="$1" keep
  [ -n "${FAILED_RUN_DIR:-}" ] && [ -d "$FAILED_RUN_DIR" ] || return 0
  if [ "$status" = 0 ]; then rm -rf "$FAILED_RUN_DIR"; return 0; fi
  keep="${SONARFLEET_FAILED_RUNS:-$FAILED_RUN_BIN/../Testing/failed-runs}/$FAILED_RUN_NAME-$(date -u +%Y%m%dT%H%M%S)"
  mkdir -p "$(dirname "$keep")" && mv "$FAILED_RUN_DIR" "$keep" &&
    echo "the failed run's logs: $(cd "$keep" && pwd) (events.lcmlog, agent-*.log, fleet-server.log, fleet.db)" >&2
}
