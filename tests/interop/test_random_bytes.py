"""Random bytes over DDS: a Cyclone DDS peer writes 10⁴ samples of random bytes under the
DDS type names of slam_node's input topics (odometry, detections, initial pose, TF) while
an rclpy peer feeds a valid run. slam_node stays up, counts what it refuses on
/diagnostics, and still builds the right estimate from the good stream."""
import random

from conftest import qos_reliable, wait_until
from feeder import World
from test_feed import check_pose, final_msgs, run_feed, start_slam

SAMPLES = 10_000
# (DDS topic, DDS type name) of every input slam_node subscribes to by default.
INPUTS = [
    ("rt/odom", "nav_msgs::msg::dds_::Odometry_"),
    ("rt/landmark_detections", "mrpt_msgs::msg::dds_::ObservationRangeBearing_"),
    ("rt/initialpose", "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"),
    ("rt/tf", "tf2_msgs::msg::dds_::TFMessage_"),
]


def test_random_bytes_from_a_cyclone_peer_leave_the_estimate_alone(peer, launcher, domain):
    from cyclone_peer import CyclonePeer
    from cyclone_types import random_bytes_type
    from diagnostic_msgs.msg import DiagnosticArray

    diagnostics = peer.record(DiagnosticArray, "/diagnostics", qos_reliable(100))
    world = World(start=(0.5, -0.5, 0.2))
    slam = start_slam(launcher)
    cyc = CyclonePeer(domain)
    rng = random.Random(16)
    written = [0]
    try:
        writers = []
        for topic, typename in INPUTS:
            kind = random_bytes_type(typename)
            writers.append((cyc.writer(topic, kind, depth=1000), kind))
        wait_until(lambda: launcher.assert_alive()
                   or all(len(w.get_matched_subscriptions()) > 0 for w, _ in writers),
                   30, "slam_node's readers to match the Cyclone writers",
                   on_timeout=launcher.describe)

        def flood(k, ev, feed):
            # Spread the samples over the feed's events, interleaved with the good input.
            while written[0] < SAMPLES * k // 250 and written[0] < SAMPLES:
                w, kind = writers[written[0] % len(writers)]
                n = rng.choice([0, 1, 3, 4, 7, 8, 16, 40, 64, 200, 1000])
                w.write(kind(payload=[rng.randrange(256) for _ in range(n)]))
                written[0] += 1

        feed, final = run_feed(peer, launcher, world, extra=flood)
        while written[0] < SAMPLES:  # a feed with fewer than 250 events leaves some
            flood(10**9, None, feed)
    finally:
        cyc.close()
    assert written[0] == SAMPLES
    assert slam.alive(), launcher.describe()
    state, pose = final_msgs(feed, final)
    check_pose(world, pose, final)
    assert sorted(state.landmark_ids) == sorted(lm.id for lm in world.landmarks)

    from diagnostic_msgs.msg import DiagnosticStatus

    flood_ended = len(diagnostics)

    def quiet_drops():
        """The drop counters of the newest OK `drops` status published after the flood (OK:
        nothing more dropped in its window), or None."""
        statuses = [s for a in diagnostics.msgs[flood_ended:] for s in a.status
                    if s.name == "slam_node: drops" and s.level == DiagnosticStatus.OK]
        if not statuses:
            return None
        values = {kv.key: kv.value for kv in statuses[-1].values}
        return {k: int(v) for k, v in values.items() if k != "in window"}

    wait_until(lambda: launcher.assert_alive() or quiet_drops() is not None, 20,
               "a quiet drops status on /diagnostics after the flood",
               on_timeout=launcher.describe)
    counted = quiet_drops()
    print(f"random samples written {written[0]}, slam_node drops {counted}")
    # Every refusal is one of the random samples (the good feed alone drops nothing), and
    # the undecodable ones are among them.
    assert counted.get("undecodable", 0) > 0, counted
    assert 0 < counted["total"] <= SAMPLES, counted
