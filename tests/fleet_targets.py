#!/usr/bin/env python3
"""fleet_targets.py MAP.yaml N SEED [CLEARANCE_M] [SPACING_M]: N random free targets, one "x y" per line.

Seeded; a target has every cell within CLEARANCE_M free (a square window) and lies at least
SPACING_M from every other target, so robots parked at finished targets do not block new ones.
Reads the ROS map_server PNG with the standard library only (8-bit PNG, any filter)."""
import os, random, struct, sys, zlib


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"fleet_targets: {path}: not a PNG")
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8:
                sys.exit(f"fleet_targets: {path}: bit depth {depth} unsupported")
            bpp = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[ctype]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([line[x * bpp] for x in range(w)])
        prev = line
    return w, h, rows


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    yaml_path, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    clearance = float(sys.argv[4]) if len(sys.argv) > 4 else 0.5
    spacing = float(sys.argv[5]) if len(sys.argv) > 5 else 0.7
    meta = {}
    for line in open(yaml_path):
        if ":" in line and not line.startswith("#"):
            k, v = line.split(":", 1)
            meta[k.strip()] = v.strip()
    res = float(meta["resolution"])
    ox, oy = [float(v) for v in meta["origin"].strip("[]").split(",")[:2]]
    w, h, rows = read_png(os.path.join(os.path.dirname(yaml_path), meta["image"]))
    r = int(round(clearance / res))
    rng, out = random.Random(seed), []
    for _ in range(200000):
        if len(out) == n:
            break
        col, row = rng.randrange(r, w - r), rng.randrange(r, h - r)
        if any(rows[j][i] < 250 for j in range(row - r, row + r + 1) for i in range(col - r, col + r + 1)):
            continue
        x, y = ox + (col + 0.5) * res, oy + (h - 1 - row + 0.5) * res
        if all((x - a) ** 2 + (y - b) ** 2 >= spacing ** 2 for a, b in out):
            out.append((x, y))
    if len(out) < n:
        sys.exit(f"fleet_targets: only {len(out)} of {n} targets fit in {yaml_path}")
    for x, y in out:
        print(f"{x:.2f} {y:.2f}")


main()
