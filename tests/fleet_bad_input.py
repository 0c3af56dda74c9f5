#!/usr/bin/env python3
"""fleet_bad_input.py: bad LCM traffic for fleet-server and fleet-agent r0 (inside scripts/isolated only).

Listens on LCM's multicast group for one signed TASK_SUBMIT (fleetctl's) and one DIRECTIVE_r0
(the server's), then sends, on TASK_SUBMIT, TASK_COMMAND, STATUS_r0 and DIRECTIVE_r0: random
bytes, each captured message truncated, a 60 kB oversized payload, a byte flipped in the
signed messages (bad signature) and the captured messages again unchanged (replays).
Raw LCM UDP packets (short-message format "LC02", seq, channel NUL, payload)."""
import os, random, socket, struct, sys, time

GROUP, PORT = "239.255.76.67", 7667


def main():
    wait_s = float(sys.argv[1]) if len(sys.argv) > 1 else 20
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    rx.bind(("", PORT))
    rx.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(GROUP) + socket.inet_aton("0.0.0.0"))
    rx.settimeout(0.5)
    captured, deadline = {}, time.time() + wait_s
    print("listening", flush=True)
    while time.time() < deadline and len(captured) < 2:
        try:
            pkt = rx.recv(65536)
        except socket.timeout:
            continue
        if pkt[:4] != b"LC02":
            continue
        end = pkt.index(b"\0", 8)
        channel = pkt[8:end].decode()
        if channel in ("TASK_SUBMIT", "DIRECTIVE_r0") and channel not in captured:
            captured[channel] = pkt[end + 1:]
            print(f"captured {channel} ({len(pkt) - end - 1} bytes)", flush=True)
    if len(captured) < 2:
        sys.exit(f"fleet_bad_input: captured only {sorted(captured)} in {wait_s} s")
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    seq, rng, sent = [0], random.Random(5), {}

    def send(channel, payload, what):
        seq[0] += 1
        tx.sendto(b"LC02" + struct.pack(">I", seq[0]) + channel.encode() + b"\0" + payload, (GROUP, PORT))
        sent[what] = sent.get(what, 0) + 1
        time.sleep(0.02)

    for channel in ("TASK_SUBMIT", "TASK_COMMAND", "STATUS_r0", "DIRECTIVE_r0"):
        for _ in range(3):
            send(channel, bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))), "random")
        send(channel, os.urandom(60000), "oversized")
    for channel, payload in captured.items():
        for cut in (9, len(payload) // 2, len(payload) - 1):
            send(channel, payload[:cut], "truncated")
        flipped = bytearray(payload)
        flipped[len(flipped) // 2] ^= 0x40  # inside the signed body
        send(channel, bytes(flipped), "bad_signature")
        for _ in range(2):
            send(channel, payload, "replay")
    print("sent " + " ".join(f"{k}={v}" for k, v in sorted(sent.items())), flush=True)


main()
