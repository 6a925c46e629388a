//! The guard every DDS test and benchmark of this workspace calls first: DDS traffic of
//! tests must never leave the machine, so they run only inside a private network namespace.

/// Whether a DDS test may run: only when `EKF_SLAM_NETNS=1` says it runs inside a private
/// network namespace (`unshare -n bash -c 'ip link set lo up; …'`, as `scripts/test.sh`
/// does). Without it the test prints a note and should return early (it passes, skipped).
///
/// # Panics
/// When `EKF_SLAM_NETNS=1` is set but an interface other than `lo` is visible: the
/// variable is then lying, and opening sockets could reach a real network.
pub fn dds_tests_allowed(test: &str) -> bool {
    if std::env::var_os("EKF_SLAM_NETNS").is_none_or(|v| v != "1") {
        eprintln!(
            "note: skipping DDS test `{test}`: set EKF_SLAM_NETNS=1 inside `unshare -n` to run it"
        );
        return false;
    }
    let dev = std::fs::read_to_string("/proc/self/net/dev").expect("read /proc/self/net/dev");
    let interfaces: Vec<&str> = dev
        .lines()
        .skip(2)
        .filter_map(|l| l.split(':').next())
        .map(str::trim)
        .collect();
    assert!(
        interfaces.iter().all(|i| *i == "lo"),
        "EKF_SLAM_NETNS=1 but network interfaces {interfaces:?} are visible: run the DDS \
         tests inside `unshare -n bash -c 'ip link set lo up; ...'`"
    );
    true
}
