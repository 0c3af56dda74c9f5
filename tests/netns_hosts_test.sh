#!/usr/bin/env bash
# multiprocess.netns_hosts: scripts/lib/netns.sh on its own. Two hosts on a bridge: UDP
# multicast (LCM's group, ttl=1) sent on host a reaches host b; with a's link cut nothing
# arrives; restored, it arrives again; a process left running inside is killed and every
# namespace is gone after netns_destroy. Plain Python sockets, only inside the namespaces.
set -euo pipefail
root="$1"
. "$root/scripts/lib/netns.sh"
net="$(netns_new_name sft)"
trap 'netns_destroy "$net"' EXIT
netns_create "$net" a b
[ "$(netns_hosts "$net" | sort | tr '\n' ' ')" = "a b " ] || { echo "FAIL: hosts: $(netns_hosts "$net")"; exit 1; }
py='
import signal, socket, sys, time
group, port = "239.255.76.67", 7667
if sys.argv[1] == "recv":
    # Counts until SIGTERM (sent once the sender is done), so a slow start cannot lose packets.
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("", port))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(group) + socket.inet_aton("0.0.0.0"))
    s.settimeout(0.2)
    print("ready", flush=True)
    n = 0
    while not stop:
        try:
            if s.recv(100) == b"netns-test": n += 1
        except (socket.timeout, InterruptedError):
            pass
    print(n, flush=True)
else:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
    for _ in range(20):
        s.sendto(b"netns-test", (group, port)); time.sleep(0.05)
'
# Sends 20 datagrams from a while b listens; prints how many b got.
exchange() {
  local fifo; fifo="$(mktemp -u)"; mkfifo "$fifo"
  (netns_exec "$net" b python3 -c "$py" recv) >"$fifo" &
  local rx=$! got ready
  exec 3<"$fifo"; rm -f "$fifo"
  read -r ready <&3
  [ "$ready" = ready ] || { echo "FAIL: receiver did not start" >&2; return 1; }
  netns_run "$net" a python3 -c "$py" send
  sleep 0.5; kill -TERM "$rx"
  read -r got <&3; exec 3<&-; wait "$rx" || true
  echo "$got"
}
fail=0
n="$(exchange)"; echo "linked: $n of 20"; [ "$n" -ge 18 ] || { echo "FAIL: linked hosts got $n of 20"; fail=1; }
netns_cut "$net" a
[ "$(netns_link_state "$net" a)" = down ] || { echo "FAIL: a's link not down"; fail=1; }
n="$(exchange)"; echo "cut: $n of 20"; [ "$n" -eq 0 ] || { echo "FAIL: $n datagrams crossed a cut link"; fail=1; }
netns_restore "$net" a
sleep 0.5  # the veth's carrier comes back asynchronously
n="$(exchange)"; echo "restored: $n of 20"; [ "$n" -ge 18 ] || { echo "FAIL: restored link got $n of 20"; fail=1; }
(netns_exec "$net" b sleep 300) &
sleeper=$!
sleep 0.3
netns_destroy "$net"
if kill -0 "$sleeper" 2>/dev/null && [ "$(ps -o stat= -p "$sleeper" | cut -c1)" != Z ]; then echo "FAIL: a process inside survived netns_destroy"; fail=1; kill "$sleeper"; fi
left="$(ip netns list | grep -c "^$net-" || true)"
[ "$left" -eq 0 ] || { echo "FAIL: $left namespaces left"; fail=1; }
netns_create "$net" "bad_name" 2>/dev/null && { echo "FAIL: a host name with '_' was accepted"; fail=1; }
exit $fail
