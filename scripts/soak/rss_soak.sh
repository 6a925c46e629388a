#!/usr/bin/env bash
# Soak run of the node pair as two processes: sim_node drives the lab yard's loop for
# DURATION_S simulated seconds at full speed (speed 0: as fast as its flow control lets the
# estimator go), slam_node estimates, and the slam_node process's resident set size
# (VmRSS of /proc/PID/status) is sampled every INTERVAL_S wall-clock seconds into a CSV,
# then plotted (scripts/soak/plot_rss.py, plain SVG) with its start, end, peak and slope.
#
#   scripts/soak/rss_soak.sh [BIN_DIR] [DURATION_S] [OUT_PREFIX]
#   defaults: target/release, 3600, docs/figures/soak_rss
#   env: INTERVAL_S=2; SLAM_PARAMS, SIM_PARAMS = the params files (config/slam_node.yaml,
#   config/sim_node.yaml; give the ones of the binaries' checkout if they are older)
#
# The DDS traffic stays inside a private network namespace made here (loopback only).
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$(realpath "${1:-target/release}")
duration=${2:-3600}
out=${3:-docs/figures/soak_rss}
interval=${INTERVAL_S:-2}
slam_params=$(realpath "${SLAM_PARAMS:-config/slam_node.yaml}")
sim_params=$(realpath "${SIM_PARAMS:-config/sim_node.yaml}")
work=$(mktemp -d /tmp/rss_soak.XXXXXX)
# The lab yard, unchanged but for its length: one loop every 32 s, a scan a second.
sed -e "s/^name: lab_yard/name: lab_yard_soak/" \
    -e "s/^  duration_s: 32.0/  duration_s: ${duration}.0/" \
    config/scenarios/lab_yard.yaml > "$work/scenario.yaml"
grep -q "duration_s: ${duration}.0" "$work/scenario.yaml"

if [ "$(id -u)" = 0 ]; then ns=(unshare --net); else ns=(unshare --net --map-root-user); fi
"${ns[@]}" bash -s "$bin" "$work" "$interval" "$slam_params" "$sim_params" <<'INNER'
set -euo pipefail
bin=$1 work=$2 interval=$3 slam_params=$4 sim_params=$5
ip link set lo up
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
"$bin/slam_node" --ros-args --params-file "$slam_params" \
  -p use_sim_time:=true -p input_reliability:=reliable -p map_publish_rate_hz:=0.0 \
  -p "initial_pose:=[4.0, 0.0, 1.5707963267948966]" > "$work/slam.log" 2>&1 &
slam=$!
"$bin/sim_node" --ros-args --params-file "$sim_params" \
  -p "scenario:=$work/scenario.yaml" -p speed:=0.0 -p exit_when_done:=true \
  -p evaluate:=false > "$work/sim.log" 2>&1 &
sim=$!
start=$(date +%s.%N)
echo "wall_s,rss_kib,cpu_s" > "$work/rss.csv"
tick=$(getconf CLK_TCK)
sleep 1
kill -0 "$slam" || { cat "$work/slam.log"; kill "$sim"; exit 1; }
while kill -0 "$sim" 2>/dev/null && kill -0 "$slam" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$slam/status")
  cpu=$(awk -v t="$tick" '{printf "%.2f", ($14 + $15) / t}' "/proc/$slam/stat")
  now=$(date +%s.%N)
  echo "$(echo "$now - $start" | bc),$rss,$cpu" >> "$work/rss.csv"
  sleep "$interval"
done
wait "$sim" || echo "sim_node exited with $?"
kill -INT "$slam"
wait "$slam" || echo "slam_node exited with $?"
INNER
cp "$work/rss.csv" "$out.csv"
tail -n 3 "$work/sim.log" || true
grep "shutting down" "$work/slam.log" || tail -n 5 "$work/slam.log"
python3 scripts/soak/plot_rss.py "$out.csv" "$out.svg" "slam_node RSS, lab yard ${duration} s simulated at full speed"
echo "logs in $work"
