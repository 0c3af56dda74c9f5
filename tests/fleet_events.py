#!/usr/bin/env python3
"""fleet_events.py LOG: counts fleet-sim's SIM_EVENT collisions in an lcm-logger log.

Prints the collisions one per line to stderr and, last, one JSON object:
{"wall_collisions": N, "robot_collisions": M} (a robot-robot contact is reported by both robots
and counted once per pair within 0.5 s). Decodes sim_event_t by hand (lcmtypes/sim_event_t.lcm)."""
import json, struct, sys


def main():
    data = open(sys.argv[1], "rb").read() if len(sys.argv) > 1 else sys.exit(__doc__)
    pos, wall, contacts, last = 0, 0, 0, {}
    while pos + 28 <= len(data):
        sync, _, _, clen, dlen = struct.unpack(">IqqII", data[pos:pos + 28])
        if sync != 0xEDA1DA01:
            sys.exit(f"fleet_events: {sys.argv[1]}: bad sync at byte {pos}")
        channel = data[pos + 28:pos + 28 + clen].decode()
        body = data[pos + 28 + clen:pos + 28 + clen + dlen]
        pos += 28 + clen + dlen
        if channel != "SIM_EVENT" or len(body) < 21:
            continue
        p = 8  # fingerprint
        utime, = struct.unpack(">q", body[p:p + 8]); p += 8
        n, = struct.unpack(">i", body[p:p + 4]); robot = body[p + 4:p + 3 + n].decode(); p += 4 + n
        kind = body[p]; p += 1
        n, = struct.unpack(">i", body[p:p + 4]); other = body[p + 4:p + 3 + n].decode()
        if kind == 1:
            wall += 1
            print(f"{utime / 1e6:.2f} s: {robot} hit a wall", file=sys.stderr)
        elif kind == 2:
            pair = tuple(sorted((robot, other)))
            if utime - last.get(pair, -10**18) > 500000:  # both robots report it, ticks apart
                contacts += 1
                print(f"{utime / 1e6:.2f} s: {robot} and {other} touched", file=sys.stderr)
            last[pair] = utime
    print(json.dumps({"wall_collisions": wall, "robot_collisions": contacts}))


main()
