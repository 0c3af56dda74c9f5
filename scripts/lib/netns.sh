# shellcheck shell=bash
# scripts/lib/netns.sh: one private network namespace per host, joined by a bridge.
# Source it (bash). A "net" is a name prefix NET unique to the run (netns_new_name gives one);
# it owns the namespaces NET-sw (the switch: bridge br0) and NET-<host> for every host, each
# host with one veth pair: eth0 inside the host, v-<host> on the bridge. Nothing is created in
# the machine's own namespace (not even a veth end), and the multicast route 224.0.0.0/4 of
# every host goes over its eth0, so LCM udpm (ttl=1) reaches the other hosts and never the
# machine's network. Needs root (ip netns).
#
#   net="$(netns_new_name sf)"; trap 'netns_destroy "$net"' EXIT
#   netns_create "$net" srv r0 r1
#   netns_exec "$net" r0 fleet-agent ...   # exec: $! is the process itself when run with &
#   netns_cut "$net" r0; netns_restore "$net" r0
#   netns_destroy "$net"                    # kills what still runs inside, deletes everything

# The LCM URL inside the hosts: as scripts/isolated (4 MB receive buffer, a lockstep
# simulation publishes in bursts), but ttl=1 so that packets leave the host for the bridge.
NETNS_LCM_URL="udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304"

netns_log() { echo "netns: $*" >&2; }

# A name no other run uses: PREFIX-<pid>-<random>. Namespace names are global to the machine.
netns_new_name() {
  printf '%s%d-%04x%04x\n' "${1:-sf}" "$$" "$RANDOM" "$RANDOM"
}

# Host names become part of an interface name (v-<host>, at most 15 characters).
netns_check_host() {
  [[ "$1" =~ ^[A-Za-z0-9-]{1,12}$ ]] || { netns_log "host name '$1': want 1-12 of [A-Za-z0-9-]"; return 2; }
}

# netns_create NET HOST...: the switch and one host namespace per HOST, links up, addresses
# 10.77.0.<i>/24 (i from 1), multicast route over eth0. On failure it removes what it made.
netns_create() {
  local net="$1"; shift
  [ $# -ge 1 ] || { netns_log "netns_create NET HOST...: no hosts"; return 2; }
  [ $# -le 250 ] || { netns_log "netns_create: at most 250 hosts"; return 2; }
  local h i=0
  for h in "$@"; do netns_check_host "$h" || return 2; done
  if ip netns list | grep -q "^$net-"; then netns_log "namespaces $net-* exist already"; return 1; fi
  {
    ip netns add "$net-sw" &&
      ip -n "$net-sw" link set lo up &&
      ip -n "$net-sw" link add br0 type bridge mcast_snooping 0 &&
      ip -n "$net-sw" link set br0 up
  } || { netns_log "cannot create the switch $net-sw"; netns_destroy "$net"; return 1; }
  for h in "$@"; do
    i=$((i + 1))
    {
      ip netns add "$net-$h" &&
        ip link add eth0 netns "$net-$h" type veth peer name "v-$h" netns "$net-sw" &&
        ip -n "$net-sw" link set "v-$h" master br0 &&
        ip -n "$net-sw" link set "v-$h" up &&
        ip -n "$net-$h" link set lo up &&
        ip -n "$net-$h" addr add "10.77.0.$i/24" dev eth0 &&
        ip -n "$net-$h" link set eth0 up &&
        ip -n "$net-$h" route add 224.0.0.0/4 dev eth0
    } || { netns_log "cannot create host $h in $net"; netns_destroy "$net"; return 1; }
  done
}

# netns_hosts NET: the hosts of NET, one a line.
netns_hosts() {
  ip netns list | sed -n "s/^$1-\([^ ]*\).*/\1/p" | grep -vx sw || true
}

# netns_exec NET HOST CMD...: runs CMD in HOST (exec, so a backgrounded call's $! is CMD's
# pid), with LCM_DEFAULT_URL set for the bridge and SONARFLEET_ISOLATED=1 (scripts/isolated
# then runs its command as it is).
netns_exec() {
  local net="$1" h="$2"; shift 2
  exec ip netns exec "$net-$h" env SONARFLEET_ISOLATED=1 \
    LCM_DEFAULT_URL="${NETNS_LCM_URL_OVERRIDE:-$NETNS_LCM_URL}" "$@"
}

# netns_run NET HOST CMD...: as netns_exec, in a subshell (returns CMD's status).
netns_run() { (netns_exec "$@"); }

# netns_cut NET HOST / netns_restore NET HOST: takes HOST's port on the bridge down / up
# (the veth end v-HOST). The host keeps its address and route; what it sends is lost.
netns_cut() { ip -n "$1-sw" link set "v-$2" down; }
netns_restore() { ip -n "$1-sw" link set "v-$2" up; }

# netns_link_state NET HOST: "up" or "down" (HOST's port on the bridge).
netns_link_state() {
  if ip -n "$1-sw" -o link show "v-$2" 2>/dev/null | grep -q '[<,]UP[,>]'; then echo up; else echo down; fi
}

# netns_destroy NET: kills every process still in NET's namespaces (they are the run's own),
# then deletes the namespaces (their veths and the bridge go with them). Idempotent.
netns_destroy() {
  local net="$1" ns pids
  [ -n "$net" ] || return 0
  for ns in $(ip netns list 2>/dev/null | awk -v p="$net-" 'index($1, p) == 1 {print $1}'); do
    pids="$(ip netns pids "$ns" 2>/dev/null || true)"
    if [ -n "$pids" ]; then
      kill -TERM $pids 2>/dev/null || true
      sleep 0.3
      pids="$(ip netns pids "$ns" 2>/dev/null || true)"
      [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
    fi
    ip netns del "$ns" 2>/dev/null || netns_log "could not delete namespace $ns"
  done
}
