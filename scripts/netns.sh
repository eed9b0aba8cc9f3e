#!/usr/bin/env bash
# Two network namespaces for the two-host layout (launch_configs/takeoff_netns.yaml):
#   ifl_onboard  (the robot's computer, 10.232.0.1/30)
#   ifl_control  (the control room,     10.232.0.2/30)
# joined by a veth pair, each with its loopback up. Needs root (or CAP_SYS_ADMIN).
#   bash scripts/netns.sh up      # create (idempotent: recreates)
#   bash scripts/netns.sh down    # delete both (and so the veth pair)
#   bash scripts/netns.sh bytes   # bytes sent + received by the onboard veth end
set -euo pipefail
ON=ifl_onboard CTL=ifl_control
VON=ifl_von VCTL=ifl_vctl
case "${1:-}" in
  up)
    ip netns del "$ON" 2>/dev/null || true
    ip netns del "$CTL" 2>/dev/null || true
    ip netns add "$ON"
    ip netns add "$CTL"
    ip link add "$VON" type veth peer name "$VCTL"
    ip link set "$VON" netns "$ON"
    ip link set "$VCTL" netns "$CTL"
    ip -n "$ON" addr add 10.232.0.1/30 dev "$VON"
    ip -n "$CTL" addr add 10.232.0.2/30 dev "$VCTL"
    for ns in "$ON" "$CTL"; do ip -n "$ns" link set lo up; done
    ip -n "$ON" link set "$VON" up
    ip -n "$CTL" link set "$VCTL" up
    echo "netns: $ON (10.232.0.1) <-> $CTL (10.232.0.2)"
    ;;
  down)
    ip netns del "$ON" 2>/dev/null || true
    ip netns del "$CTL" 2>/dev/null || true
    echo "netns: deleted $ON and $CTL"
    ;;
  bytes)
    rx=$(ip netns exec "$ON" cat /sys/class/net/$VON/statistics/rx_bytes)
    tx=$(ip netns exec "$ON" cat /sys/class/net/$VON/statistics/tx_bytes)
    echo "$((rx + tx))"
    ;;
  *) echo "usage: $0 up|down|bytes" >&2; exit 2 ;;
esac
