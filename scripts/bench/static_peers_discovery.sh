#!/usr/bin/env bash
# How long sim_node and slam_node take to find each other on two hosts: two child
# network namespaces joined by a veth pair (10.77.0.1 runs sim_node, 10.77.0.2
# slam_node), started one second apart, with the lag read from sim_node's log stamps.
#
#   scripts/bench/static_peers_discovery.sh [BIN_DIR]     (default target/debug)
#
# Runs itself inside `unshare -n` (root, or a user namespace). Modes: `mcast` (multicast
# on the link, SUBNET), `static` (multicast off, no multicast route, ROS_STATIC_PEERS set to
# the other host), `none` (multicast off, no static peers: sim_node gives up after 30 s).
# Each of mcast and static runs three times in both orders; none once.
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/debug}")
if [ -z "${STATIC_PEERS_IN_NETNS:-}" ]; then
  if [ "$(id -u)" = 0 ]; then ns=(unshare --net); else ns=(unshare --net --map-root-user); fi
  exec env STATIC_PEERS_IN_NETNS=1 "${ns[@]}" "$0" "$BIN"
fi
ip link set lo up
LOG=$(mktemp -d)

# one MODE DOMAIN ORDER(slamfirst|simfirst) MATCH_TIMEOUT_S
one() {
  local mode=$1 d=$2 order=$3 mt=$4 mc=off pa="" pb=""
  unshare --net sleep 600 & local A=$!
  unshare --net sleep 600 & local B=$!
  sleep 0.3
  for p in $A $B; do nsenter -t "$p" -n ip link set lo up; done
  nsenter -t $A -n ip link add va type veth peer name vb netns $B
  [ "$mode" = mcast ] && mc=on
  nsenter -t $A -n ip addr add 10.77.0.1/24 dev va
  nsenter -t $A -n ip link set va multicast $mc up
  nsenter -t $B -n ip addr add 10.77.0.2/24 dev vb
  nsenter -t $B -n ip link set vb multicast $mc up
  if [ "$mode" = mcast ]; then
    nsenter -t $A -n ip route add 224.0.0.0/4 dev va
    nsenter -t $B -n ip route add 224.0.0.0/4 dev vb
  fi
  [ "$mode" = static ] && pa=10.77.0.2 pb=10.77.0.1
  local S P
  startslam() {
    date +%s.%N >"$LOG/slam_start"
    env ROS_DOMAIN_ID=$d ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ROS_STATIC_PEERS=$pb \
      nsenter -t $B -n "$BIN/slam_node" >"$LOG/slam.log" 2>&1 &
    S=$!
  }
  runsim() {
    env ROS_DOMAIN_ID=$d ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET ROS_STATIC_PEERS=$pa \
      timeout 120 nsenter -t $A -n "$BIN/sim_node" --speed 0 --exit-when-done \
      --ros-args -p match_timeout_s:=$mt >"$LOG/sim.log" 2>&1
  }
  if [ "$order" = simfirst ]; then
    runsim & P=$!
    sleep 1
    startslam
    wait $P
  else
    startslam
    sleep 1
    runsim
  fi
  kill -INT "$S"; wait "$S"
  kill $A $B; wait $A $B 2>/dev/null
  python3 - "$mode" "$order" "$LOG" <<'PY'
import re, sys
mode, order, log = sys.argv[1:]
text = open(f"{log}/sim.log").read()
waiting = float(re.search(r"\[([\d.]+)\] \[sim_node\]: waiting for", text).group(1))
m = re.search(r"\[([\d.]+)\] \[sim_node\]: published .* in ([\d.]+) s wall", text)
if not m:
    gave_up = re.search(r"timed out after .*", text)
    print(f"{mode:6} {order:9} no match: {gave_up.group(0) if gave_up else 'sim_node failed'}")
    sys.exit()
first_step = float(m.group(1)) - float(m.group(2))
slam_start = float(open(f"{log}/slam_start").read())
print(f"{mode:6} {order:9} sim_node waits {first_step - waiting:.3f} s; first step "
      f"{first_step - slam_start:.3f} s after slam_node's start")
PY
}

d=200
for order in slamfirst simfirst; do
  for mode in mcast static; do
    for _ in 1 2 3; do
      d=$((d + 1))
      one $mode $d $order 60.0
    done
  done
done
one none 220 slamfirst 30.0
rm -rf "$LOG"
