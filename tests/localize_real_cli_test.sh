#!/usr/bin/env bash
# localize-real as a process (issue 4 item 7; no network: LCM log files only): bad usage
# and a missing log are refused with their exit codes; on the real Freiburg 101 log (sparse
# scans, one per 0.5-0.9 m) the agent's filter on the navigation map built along the
# corrected poses tracks from at least 2 of 3 starts at the corrected pose and localizes
# globally from at least 1 of 3 uniform priors, with no false confidence (README,
# *Localization results*, *On real logs*).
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
"$bin/localize-real" --data "$data" --logs freiburg-101 --starts 3 --map nowhere >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q -- "--map must be" "$tmp/err" || fail "--map nowhere: exit $rc, $(cat "$tmp/err")"
"$bin/localize-real" --data "$data" --logs freiburg-101 --starts 3 --out-dir "$tmp/o" >"$tmp/out" 2>"$tmp/err" ||
  fail "freiburg-101: $(tail -5 "$tmp/err")"
tail -n 1 "$tmp/out"
python3 - "$tmp/out" <<'PY' || fail "freiburg-101"
import json, sys
d = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert list(d) == ["freiburg-101"], d
r = d["freiburg-101"]
for k in ("converged_rate", "rmse_m", "rmse_deg", "false_localized_rate", "tracking_converged_rate", "fit_agree"):
    assert k in r, k
assert r["runs"] == 3 and r["scans"] > 250 and r["map"] == "navigation", r
# The readings fit the navigation map at the corrected poses (the sonar map alone: 0.5).
assert r["fit_agree"] >= 0.8, r
# Sparse scans (one per 0.5-0.9 m): tracking from the corrected pose, and global
# localization from a uniform prior at least once, never claiming a wrong place.
assert r["tracking_converged_rate"] >= 0.6, r
assert r["converged_rate"] >= 0.3 and r["rmse_m"] < 0.3, r
assert r["false_localized_rate"] <= 0.02 and r["tracking_false_localized_rate"] <= 0.02, r
PY
[ -s "$tmp/o/freiburg-101-navigation-map.yaml" ] || fail "no map written"
[ -s "$tmp/o/freiburg-101-start0-global.txt" ] || fail "no estimates written"
echo PASS
