"""Malformed input from an rclpy publisher: slam_node keeps running, keeps a finite
estimate of the right world, warns on /rosout naming the reason, and counts every drop by
reason on /diagnostics (decoded with rclpy's diagnostic_msgs).

Every bad detection carries an ID no true landmark has, so if any of them reached the
filter it would show up in the final map.
"""
import collections
import math
import re

from conftest import wait_until
from feeder import T0_NS, World, odom_msg, scan_msg
from geometry import stamp_ns
from test_feed import STEPS, run_feed, start_slam, check_pose, final_msgs, odom_pose

# reason key (slam_node::node::diagnostics::DropReason::as_str) -> words that also name it
REASONS = {
    "non_finite_detection": r"non[-_ ]?finite|NaN|not finite|infinite",
    "negative_range": r"negative range",
    "bearing_out_of_range": r"bearing.*(out of|outside|range|π|pi)",
    "duplicate_id": r"duplicate",
    "invalid_id": r"invalid id|id .*< ?-1|below -1",
    # older than the last detection applied, or (detection_too_old) further behind the
    # odometry than max_detection_latency_s: either names the stale stamp
    "detection_stamp_backwards": r"backwards|older than|out of order|detection_too_old|"
                                 r"allowed latency|too old",
    "detection_unexpected_frame": r"frame",
    "too_many_detections": r"too many|more than max_detections",
    "bad_sensor_pose": r"sensor[_ ]pose",
    "odometry_unexpected_frame": r"frame",
    "odometry_stamp_not_increasing": r"not (after|increasing)|backwards|stamp",
    "odometry_non_finite": r"non[-_ ]?finite|NaN|not finite",
}
# Drops an item of bad_inputs() counts: one per message or per bad detection, except that
# both copies of a duplicated ID are dropped.
DROPS_PER_ITEM = {"duplicate_id": 2}


def bad_inputs(world):
    """(after event index, kind, builder(stamp_of_last_event) -> msg, reason)."""
    nan, inf = float("nan"), float("inf")

    def det(stamp, dets, frame="base_link"):
        return scan_msg(stamp, dets, world, frame)

    def ok(t):  # the exact detection of a true landmark at t + 10 ms
        x, y, th = world.pose_at((t + 10_000_000 - T0_NS) / 1e9)
        lm = world.landmarks[0]
        return [(math.hypot(lm.x - x, lm.y - y),
                 math.atan2(math.sin(math.atan2(lm.y - y, lm.x - x) - th),
                            math.cos(math.atan2(lm.y - y, lm.x - x) - th)), lm.id)]

    items = [
        ("scan", lambda t: det(t + 10_000_000, ok(t) + [(nan, 0.2, 101)]), "non_finite_detection"),
        ("scan", lambda t: det(t + 10_000_000, [(inf, 0.2, 102)]), "non_finite_detection"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0, nan, 103)]), "non_finite_detection"),
        ("scan", lambda t: det(t + 10_000_000, [(-1.0, 0.2, 104)]), "negative_range"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0, 3.5, 105)]), "bearing_out_of_range"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0, 0.3, 106), (2.5, -0.3, 106)]), "duplicate_id"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0, 0.3, -5)]), "invalid_id"),
        ("scan", lambda t: det(T0_NS + 100_000_000, [(2.0, 0.3, 107)]), "detection_stamp_backwards"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0, 0.3, 108)], frame="camera_link"),
         "detection_unexpected_frame"),
        ("scan", lambda t: det(t + 10_000_000, [(2.0 + i * 1e-4, 0.3, 2000 + i) for i in range(10001)]),
         "too_many_detections"),
        ("bad_sensor_pose", None, "bad_sensor_pose"),
        ("odom", lambda t: odom_msg(t + 30_000_000, (5.0, 5.0, 0.0), 0.0, 0.0, frame="map"),
         "odometry_unexpected_frame"),
        ("odom", lambda t: odom_msg(T0_NS, (5.0, 5.0, 0.0), 0.0, 0.0), "odometry_stamp_not_increasing"),
        ("odom", lambda t: odom_msg(t + 30_000_000, (nan, 0.0, 0.0), 0.0, 0.0), "odometry_non_finite"),
    ]
    return items


def test_bad_input_is_dropped_with_a_warning(peer, launcher):
    from diagnostic_msgs.msg import DiagnosticArray

    from conftest import qos_reliable

    world = World(start=(0.5, -0.5, 0.2))
    # Reliable input, so that every bad message arrives and the drop counts are exact.
    slam = start_slam(launcher, "input_reliability:=reliable")
    diagnostics = peer.record(DiagnosticArray, "/diagnostics", qos_reliable(100))
    items = bad_inputs(world)
    # One bad message every 10 events, after the first 20 (the filter has started).
    schedule = {20 + 10 * i: item for i, item in enumerate(items)}
    sent = []

    def extra(k, ev, feed):
        if k not in schedule:
            return
        kind, build, reason = schedule[k]
        t = ev[1]
        if reason == "detection_stamp_backwards":
            # Backwards relative to what slam_node has applied: wait until its estimate is
            # past the stale stamp (its odometry stream may lag behind ours).
            # The stale stamp is t0 + 0.1 s; be well past it and past max_detection_latency_s
            # (1 s), so that it cannot count as a late-but-usable detection.
            wait_until(lambda: any(stamp_ns(m.header.stamp) > T0_NS + 3_000_000_000
                                   for m in feed.pose.msgs), 20,
                       "slam/pose past t0 + 3 s", on_timeout=launcher.describe)
        if kind == "bad_sensor_pose":
            m = scan_msg(t + 10_000_000, [(2.0, 0.3, 109)], world)
            m.sensor_pose_on_robot.position.x = float("inf")
            feed.publish("scan", m)
        else:
            feed.publish(kind, build(t))
        sent.append(reason)

    assert len(schedule) * 10 + 20 < 2 * STEPS
    feed, final = run_feed(peer, launcher, world, extra=extra)
    assert len(sent) == len(items)
    assert slam.alive(), launcher.describe()

    # The estimate is finite, right, and built from the true landmarks only.
    state, pose = final_msgs(feed, final)
    assert all(math.isfinite(v) for v in state.mean) and all(math.isfinite(v) for v in state.covariance)
    check_pose(world, pose, final)
    true_ids = sorted(lm.id for lm in world.landmarks)
    assert sorted(state.landmark_ids) == true_ids, \
        f"bad detections reached the filter: map IDs {sorted(state.landmark_ids)}"
    assert all(all(math.isfinite(c) for c in m.pose.covariance) for m in feed.pose.msgs)

    # Each reason is named in a /rosout warning of slam_node.
    def warnings():
        return [m for m in feed.rosout.msgs if m.level >= 30 and m.name.split(".")[-1] == "slam_node"]

    def missing():
        text = [w.msg for w in warnings()]
        return [r for r in sorted(set(sent))
                if not any(r in t or re.search(REASONS[r], t, re.I) for t in text)]

    try:
        wait_until(lambda: not missing(), 10, "a /rosout warning per reason")
    except AssertionError:
        raise AssertionError(
            f"no /rosout warning naming {missing()}; warnings were:\n"
            + "\n".join(f"  [{w.level}] {w.name}: {w.msg}" for w in warnings())
            + launcher.describe())

    check_drop_diagnostics(diagnostics, sent, launcher)


def check_drop_diagnostics(diagnostics, sent, launcher):
    """slam_node's `drops` status on /diagnostics counts exactly the injected drops by
    reason: WARN in the windows where they rose, then OK with the same totals once nothing
    more is dropped."""
    from diagnostic_msgs.msg import DiagnosticStatus

    expected = collections.Counter()
    for reason in sent:
        expected[reason] += DROPS_PER_ITEM.get(reason, 1)

    def drops_statuses():
        return [s for a in diagnostics.msgs for s in a.status if s.name == "slam_node: drops"]

    def counts(status):
        values = {kv.key: kv.value for kv in status.values}
        return {k: int(v) for k, v in values.items() if k not in ("total", "in window")}, values

    def settled():
        quiet = [s for s in drops_statuses() if s.level == DiagnosticStatus.OK]
        return quiet and sum(counts(quiet[-1])[0].values()) >= sum(expected.values())

    wait_until(lambda: launcher.assert_alive() or settled(), 10,
               "an OK drops status on /diagnostics with every injected drop counted",
               on_timeout=lambda: "\n".join(f"  [{s.level}] {s.message}"
                                              for s in drops_statuses()) + launcher.describe())
    last = [s for s in drops_statuses() if s.level == DiagnosticStatus.OK][-1]
    by_reason, values = counts(last)
    assert {k: v for k, v in by_reason.items() if v} == dict(expected), \
        f"/diagnostics drops {values}, injected {dict(expected)}"
    assert set(expected) <= set(by_reason) and all(v == 0 for k, v in by_reason.items()
                                                   if k not in expected)
    assert int(values["total"]) == sum(expected.values()) and values["in window"] == "0"
    warned = [s for s in drops_statuses() if s.level == DiagnosticStatus.WARN]
    assert warned, "no WARN drops status while the drops rose"
    named = {m.group(1) for s in warned for m in re.finditer(r"(\w+)=\d+", s.message)}
    assert named == set(expected), f"WARN messages named {named}, injected {set(expected)}"


def test_undecodable_detections_from_a_cyclone_peer(peer, launcher, domain):
    """A Cyclone DDS peer writes a truncated payload under the DDS type name of
    ObservationRangeBearing on rt/landmark_detections: slam_node warns, keeps running and
    still builds the right map from the valid feed that follows."""
    from cyclone_peer import CyclonePeer
    from cyclone_types import Header, TruncatedDetections
    from rcl_interfaces.msg import Log

    from conftest import qos_reliable

    rosout = peer.record(Log, "/rosout", qos_reliable(1000))
    world = World(start=(0.5, -0.5, 0.2))
    slam = start_slam(launcher)
    cyc = CyclonePeer(domain)
    try:
        w = cyc.writer("rt/landmark_detections", TruncatedDetections)
        wait_until(lambda: launcher.assert_alive() or len(w.get_matched_subscriptions()) > 0,
                   30, "slam_node's reader to match the Cyclone writer", on_timeout=launcher.describe)

        def warned():
            return [m.msg for m in rosout.msgs
                    if m.level >= 30 and re.search(r"undecodable|decod|deserializ", m.msg, re.I)]

        # Write until the warning shows (the first samples may go before the reader has
        # matched this writer on its side).
        wait_until(lambda: launcher.assert_alive() or w.write(TruncatedDetections(
            header=Header(frame_id="base_link"))) or warned(), 20,
            "a /rosout warning about the undecodable message", poll=0.2,
            on_timeout=lambda: "\n" + "\n".join(f"  {m.name}: {m.msg}" for m in rosout.msgs)
            + launcher.describe())
    finally:
        cyc.close()
    assert slam.alive(), launcher.describe()
    feed, final = run_feed(peer, launcher, world)
    state, pose = final_msgs(feed, final)
    check_pose(world, pose, final)
    assert sorted(state.landmark_ids) == sorted(lm.id for lm in world.landmarks)
