#!/usr/bin/env bash
# The project's test command (README): builds everything, then runs the whole Rust test
# suite inside a private network namespace, so DDS traffic of the integration tests can
# only ever reach loopback. Extra arguments go to `cargo test` before its `--` (e.g. a test
# name filter) for the tests, not the benchmarks.
#
# The tests that open DDS sockets are `#[ignore]`d, so a plain `cargo test` outside the
# namespace lists them as ignored instead of passing them untested; here they run with
# `--include-ignored` (each first checks that only `lo` is visible). tests/two_hosts.rs
# goes one level further: it makes two child namespaces of this one, joined by a veth pair
# (with `unshare`, `nsenter` and `ip`), and runs the slam_node and sim_node binaries in them.
set -euo pipefail
cd "$(dirname "$0")/.."

# Build outside the namespace: cargo needs the registry for a cold build.
cargo test --workspace --all-targets --locked --no-run

# root can create a network namespace directly; other users need a user namespace too.
if [ "$(id -u)" = 0 ]; then ns=(unshare --net); else ns=(unshare --net --map-root-user); fi
"${ns[@]}" bash -c '
  set -euo pipefail
  ip link set lo up
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  cargo test --workspace --lib --bins --tests --examples --locked --offline "$@" -- --include-ignored
  # The benchmarks run once each as smoke tests; they are not libtest harnesses (criterion,
  # and dds_latency with its own options), so they get no test flags or filter.
  cargo test --workspace --benches --locked --offline
  # --all-targets leaves out doctests; they run here (no filter: they are few and fast).
  cargo test --workspace --doc --locked --offline
' _ "$@"
