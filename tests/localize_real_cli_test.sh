#!/usr/bin/env bash
# localize-real as a process (issue 4 item 7; no network: LCM log files only): bad usage
# and a missing log are refused with their exit codes, and on the real FR079 log (dense
# scans) the agent's filter, started at the corrected pose, tracks (converges) from at
# least 2 of 3 starts. Global localization on the real logs is NOT asserted: it does not
# work yet (README, *Localization results*, *On real logs*).
set -uo pipefail
bin="$1"; root="$2"
# The real data: where CMake found it (tests/CMakeLists.txt passes it), else beside the checkout.
shared_data="$("$root/scripts/lib/shared_data_dir.sh" "$root")"  # ctest passes the configured one
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
data="$shared_data/carmen-corrected"
"$bin/localize-real" --starts 0 --data "$data" >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" = 2 ] || fail "--starts 0: exit $rc, want 2"
"$bin/localize-real" --data "$tmp" --logs intel --out-dir "$tmp/o" >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" = 1 ] && grep -q "intel-corrected.log.gz" "$tmp/err" || fail "missing log: exit $rc, $(cat "$tmp/err")"
"$bin/localize-real" --data "$data" --logs freiburg-079 --starts 3 --out-dir "$tmp/o" >"$tmp/out" 2>"$tmp/err" ||
  fail "freiburg-079: $(tail -5 "$tmp/err")"
tail -n 1 "$tmp/out"
python3 - "$tmp/out" <<'PY' || fail "freiburg-079 tracking"
import json, sys
d = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert list(d) == ["freiburg-079"], d
r = d["freiburg-079"]
for k in ("converged_rate", "rmse_m", "rmse_deg", "false_localized_rate", "tracking_converged_rate"):
    assert k in r, k
assert r["runs"] == 3 and r["scans"] > 4000, r
assert r["tracking_converged_rate"] >= 0.6, r
PY
[ -s "$tmp/o/freiburg-079-sonar-map.yaml" ] || fail "no map written"
echo PASS
