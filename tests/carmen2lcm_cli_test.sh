#!/usr/bin/env bash
# carmen2lcm as a process: exit codes (0 done, 1 failed, 2 bad usage), no output file left
# after a failure, and fleet-agent --replay runs on a --virtual-sonar log without crashing.
# No network: LCM log files only.
set -uo pipefail
bin="$1"; root="$2"
# The real data: where CMake found it (tests/CMakeLists.txt passes it), else beside the checkout.
shared_data="$("$root/scripts/lib/shared_data_dir.sh" "$root")"  # ctest passes the configured one
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_rc() {  # expected_rc what cmd...
  local want="$1" what="$2"; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  [ "$rc" = "$want" ] || fail "$what: exit $rc, want $want ($(cat "$tmp/err"))"
}
expect_rc 1 "missing input" "$bin/carmen2lcm" "$tmp/missing.log" "$tmp/a.lcmlog"
grep -q "missing.log: cannot open" "$tmp/err" || fail "missing input: unclear error: $(cat "$tmp/err")"
printf 'ODOM 0 0 0 0 0 0 1 h 1\nFLASER 181 1 2\n' >"$tmp/bad.log"
expect_rc 1 "malformed line" "$bin/carmen2lcm" "$tmp/bad.log" "$tmp/a.lcmlog"
grep -q "bad.log:2: FLASER" "$tmp/err" || fail "malformed line: unclear error: $(cat "$tmp/err")"
head -c 3000 "$shared_data/carmen-corrected/aces-corrected.log.gz" >"$tmp/cut.gz"
expect_rc 1 "truncated gzip" "$bin/carmen2lcm" "$tmp/cut.gz" "$tmp/a.lcmlog"
ls "$tmp"/a.lcmlog* >/dev/null 2>&1 && fail "an output file was left after a failure"
expect_rc 2 "no arguments" "$bin/carmen2lcm"
expect_rc 2 "unknown flag" "$bin/carmen2lcm" "$tmp/bad.log" "$tmp/a.lcmlog" --bogus 1
expect_rc 1 "bad robot model" "$bin/carmen2lcm" "$tmp/bad.log" "$tmp/a.lcmlog" --virtual-sonar "$tmp/none.yaml"
expect_rc 0 "real log" "$bin/carmen2lcm" "$shared_data/carmen-corrected/aces-corrected.log.gz" \
  "$tmp/aces.lcmlog" --virtual-sonar "$root/config/robots/reference.yaml"
grep -q "440 scans" "$tmp/err" || fail "real log: $(cat "$tmp/err")"
expect_rc 0 "replay" "$bin/fleet-agent" --replay "$tmp/aces.lcmlog" --robot r0 --map "$root/maps/classroom.yaml" \
  --model reference --trajectory "$tmp/aces.traj"
grep -q "440 updates" "$tmp/err" || fail "replay: $(cat "$tmp/err")"
[ "$(grep -vc '^#' "$tmp/aces.traj")" = 440 ] || fail "replay: trajectory lines"
echo "carmen2lcm CLI: ok"
