#!/usr/bin/env bash
# fleet-logstat on bad input: a clear message and the documented exit code, never a crash.
# No network: the logs are written here byte by byte (the LCM log format); the healthy case
# is in log_stats_test.
set -euo pipefail
exe="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
expect() {  # expect CODE PATTERN ARGS...: exit code and a stderr line matching PATTERN
  local code="$1" pattern="$2"; shift 2
  local rc=0
  "$exe" "$@" >"$tmp/out" 2>"$tmp/err" || rc=$?
  [ "$rc" -eq "$code" ] || fail "fleet-logstat $*: exit $rc, wanted $code; $(cat "$tmp/err")"
  grep -q -- "$pattern" "$tmp/err" || fail "fleet-logstat $*: no '$pattern' in: $(cat "$tmp/err")"
}
expect 2 "usage" 
expect 2 "unknown flag\|not known\|bogus" "$tmp/x" --bogus 1
expect 2 "clock" "$tmp/x" --clock wall
expect 2 "gap-factor" "$tmp/x" --gap-factor 0
expect 1 "no such file" "$tmp/missing.lcmlog"
printf 'this is not an LCM log\n' >"$tmp/text.lcmlog"
expect 1 "truncated or corrupt" "$tmp/text.lcmlog"
: >"$tmp/empty.lcmlog"
expect 1 "no events" "$tmp/empty.lcmlog"
# One good event, then half of a second one: the good one is counted, the file reported truncated.
python3 - "$tmp/cut.lcmlog" <<'PY'
import struct, sys
def event(num, ts, ch, data):
    return struct.pack(">IqqII", 0xEDA1DA01, num, ts, len(ch), len(data)) + ch + data
good = event(0, 1000, b"FOO", b"abc")
open(sys.argv[1], "wb").write(good + event(1, 2000, b"FOO", b"defghij")[:20])
PY
expect 1 "unreadable after event 1" "$tmp/cut.lcmlog"
grep -q "^FOO " "$tmp/out" || fail "the good event before the cut was not listed"
# A message on a known channel that does not decode: exit 3, and the table says why.
python3 - "$tmp/bad.lcmlog" <<'PY'
import struct, sys
ch, data = b"STATUS_r0", b"\x00" * 12
open(sys.argv[1], "wb").write(struct.pack(">IqqII", 0xEDA1DA01, 0, 1000, len(ch), len(data)) + ch + data)
PY
rc=0; "$exe" "$tmp/bad.lcmlog" >"$tmp/out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] || fail "undecodable message: exit $rc, wanted 3"
grep -q "undecodable on STATUS_r0: 12 bytes do not decode as robot_status_t" "$tmp/out" || fail "$(cat "$tmp/out")"
echo OK
