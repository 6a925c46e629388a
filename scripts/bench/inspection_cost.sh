#!/usr/bin/env bash
# What the slam/update inspection topic costs slam_node's filter path: the DDS benchmark
# (benches/dds_latency.rs) of a build from before the topic existed, against this build with
# nobody subscribed to slam/update and with the benchmark subscribed to it (--inspect).
# The three run in turn, ROUNDS times, so that they share whatever else the machine does.
#
#   scripts/bench/inspection_cost.sh BASELINE_BENCH_BINARY [ROUNDS] > results/FILE.jsonl
#
# BASELINE_BENCH_BINARY: `cargo bench --bench dds_latency --no-run` built in a checkout of a
# commit before slam/update (for example a409a29). Needs root (a private network namespace
# per run) and a release build of this checkout's benchmark (the same command, here).
set -euo pipefail
baseline=${1:?usage: $0 BASELINE_BENCH_BINARY [ROUNDS]}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/../.." && pwd)
current=$(ls -t "$here"/target/release/deps/dds_latency-* | grep -v '\.d$' | head -1)
run() {
    local label=$1; shift
    local out
    # A run that fails (the benchmark panics when the node stops answering) is kept as such.
    if out=$(nice -n -20 unshare -n bash -c 'ip link set lo up; EKF_SLAM_NETNS=1 "$@"' _ "$@" \
        --samples 500 --seconds 5 --json | tail -1) && [[ $out == \{* ]]; then
        printf '{"run":"%s",%s\n' "$label" "${out#\{}"
    else
        printf '{"run":"%s","failed":true}\n' "$label"
    fi
}
for r in $(seq 1 "$rounds"); do
    run "before the topic" "$baseline"
    run "no subscriber" "$current"
    run "subscribed" "$current" --inspect
done
