#!/usr/bin/env bash
# The project's test command (README): builds everything, then runs the whole Rust test
# suite inside a private network namespace, so DDS traffic of the integration tests can
# only ever reach loopback. Extra arguments go to `cargo test` (e.g. a test name filter).
set -euo pipefail
cd "$(dirname "$0")/.."

# Build outside the namespace: cargo needs the registry for a cold build.
cargo test --workspace --all-targets --locked --no-run

# root can create a network namespace directly; other users need a user namespace too.
if [ "$(id -u)" = 0 ]; then ns=(unshare --net); else ns=(unshare --net --map-root-user); fi
"${ns[@]}" bash -c '
  set -euo pipefail
  ip link set lo up
  # DDS tests skip themselves unless they are told they run in a private namespace.
  export EKF_SLAM_NETNS=1 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  cargo test --workspace --all-targets --locked --offline "$@"
  # --all-targets leaves out doctests; they run here (no filter: they are few and fast).
  cargo test --workspace --doc --locked --offline
' _ "$@"
