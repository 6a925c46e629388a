"""An rclpy publisher standing in for a robot's odometry and landmark detector feeds
slam_node (running alone); the estimate must match the small known world of feeder.World.

The odom frame is deliberately not the map frame: odom = A·map with A = (1, 2, 0.3 rad),
and slam_node is told the true start in map (`-p initial_pose:=…`), so its map → odom on
/tf must come out as A⁻¹.
"""
import math
import time

import numpy as np
import pytest

from conftest import CONFIG_DIR, known_issue, wait_until
from feeder import T0_NS, Feed, World, odom_msg, scan_msg
from geometry import (Transform, asymmetry, is_psd, pose_cov_blocks, pose_error,
                      slam_state_covariance, stamp_ns, yaw_of)

A = Transform.from_xy_yaw(1.0, 2.0, 0.3)       # odom ← map
START = (0.5, -0.5, 0.2)                          # true start in map
STEPS = 200                                       # 20 s at 10 Hz, 39 scans


def start_slam(launcher, *params, ns=None):
    ros_args = ["--params-file", CONFIG_DIR / "slam_node.yaml",
                "-p", "initial_pose:=[%r,%r,%r]" % START]
    if ns:
        ros_args += ["-r", f"__ns:={ns}"]
    for p in params:
        ros_args += ["-p", p]
    return launcher.start("slam_node", ros_args=ros_args,
                          name="slam_node" + (ns or "").replace("/", "_"))


def odom_pose(map_pose):
    return (A * Transform.from_xy_yaw(*map_pose)).xy_yaw()


def handshake(feed, launcher, world, ids=True, make_scan=scan_msg):
    """Publishes the first odometry and a scan at the same stamp t0, and waits until
    slam_node has turned each into an output (slam/pose, then slam/state with landmarks).

    Needed because a sample that a Fast DDS writer sends in the first moments after it has
    matched slam_node's reader is only delivered at the writer's next heartbeat, 3 s later
    (see test_first_samples_after_match_are_not_delayed); with the time origin and the first
    map confirmed, the rest of the feed can be published at full speed."""
    pose = world.pose_at(0.0)
    # Fast DDS reports the match as soon as it has matched slam_node's reader; slam_node
    # (RustDDS) matches the writer a moment later and drops what arrives before. A reliable
    # subscription gets it again at the next heartbeat, a best-effort one (the shipped
    # input_reliability) never does: give slam_node's discovery a moment first.
    time.sleep(1.0)
    feed.publish("odom", odom_msg(T0_NS, odom_pose(pose), world.v_mps, world.omega_radps))
    wait_until(lambda: launcher.assert_alive() or any(
        stamp_ns(m.header.stamp) == T0_NS for m in feed.pose.msgs), 15,
        "slam/pose at t0 (the first odometry)", on_timeout=launcher.describe)
    rng = __import__("random").Random(world.seed + 1)
    feed.publish("scan", make_scan(T0_NS, world.scan(pose, rng, ids), world))
    wait_until(lambda: launcher.assert_alive() or any(
        stamp_ns(m.header.stamp) == T0_NS and len(m.landmark_ids) > 0 for m in feed.state.msgs),
        15, "slam/state with landmarks at t0 (the first scan)", on_timeout=launcher.describe)


def run_feed(peer, launcher, world, ids=True, extra=None, ns="", best_effort=False,
             make_scan=scan_msg, before=None):
    """Publishes the world's events (odometry in the odom frame) and waits for the estimate
    at the final stamp. `extra(k, ev, feed)` may publish more after event k; `make_scan`
    builds each detections message; `before(feed)` runs once the feed has matched."""
    feed = Feed(peer, ns, best_effort)
    feed.wait_matched(launcher)
    if before:
        before(feed)
    handshake(feed, launcher, world, ids, make_scan)
    events = world.events(STEPS, ids=ids)
    for k, ev in enumerate(events):
        if k == 0:
            continue  # the handshake's odometry
        if ev[0] == "odom":
            _, t, pose, v, w = ev
            feed.publish("odom", odom_msg(t, odom_pose(pose), v, w))
        else:
            _, t, dets = ev
            feed.publish("scan", make_scan(t, dets, world))
        if extra:
            extra(k, ev, feed)
    final = events[-1][1]
    last_scan = max(ev[1] for ev in events if ev[0] == "scan")
    wait_until(lambda: any(stamp_ns(m.header.stamp) == final for m in feed.pose.msgs), 30,
               "slam/pose at the final stamp", on_timeout=launcher.describe,
               check=launcher.assert_alive)
    # slam/state changes with the map only (after a scan), throttled: its last stamp is
    # that of the estimate when it went out, somewhere in [last scan, final].
    wait_until(lambda: any(stamp_ns(m.header.stamp) >= last_scan for m in feed.state.msgs), 15,
               "slam/state after the last scan", on_timeout=launcher.describe,
               check=launcher.assert_alive)
    return feed, final


def final_msgs(feed, final):
    """The newest slam/state and the last slam/pose at the final stamp."""
    state = max(feed.state.msgs, key=lambda m: stamp_ns(m.header.stamp))
    pose = [m for m in feed.pose.msgs if stamp_ns(m.header.stamp) == final][-1]
    return state, pose


def check_pose(world, pose_msg, final, tol_m=0.1, tol_rad=0.03):
    p = pose_msg.pose.pose
    est = (p.position.x, p.position.y, yaw_of((p.orientation.x, p.orientation.y,
                                               p.orientation.z, p.orientation.w)))
    truth = world.pose_at((final - T0_NS) / 1e9)
    d, a = pose_error(est, truth)
    assert pose_msg.header.frame_id == "map"
    assert d < tol_m and a < tol_rad, f"final pose {est}, truth {truth}: {d:.3f} m, {a:.3f} rad"
    assert all(math.isfinite(c) for c in pose_msg.pose.covariance)


def check_map_to_odom(feed, final):
    mo = [ts for m in feed.tf.msgs for ts in m.transforms
          if (ts.header.frame_id, ts.child_frame_id) == ("map", "odom")]
    assert mo, "slam_node published no map → odom on /tf"
    last = max(mo, key=lambda ts: stamp_ns(ts.header.stamp))
    assert stamp_ns(last.header.stamp) == final
    tr = last.transform
    got = Transform((tr.translation.x, tr.translation.y, tr.translation.z),
                    (tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w)).xy_yaw()
    d, a = pose_error(got, A.inverse().xy_yaw())
    assert d < 0.1 and a < 0.03, f"map → odom {got}, expected {A.inverse().xy_yaw()}"


def test_known_ids_estimate(peer, launcher):
    world = World(start=START)
    slam = start_slam(launcher)
    feed, final = run_feed(peer, launcher, world)
    state, pose = final_msgs(feed, final)
    check_pose(world, pose, final)
    truth = {lm.id: (lm.x, lm.y) for lm in world.landmarks}
    assert sorted(state.landmark_ids) == sorted(truth), f"map IDs {list(state.landmark_ids)}"
    for l, lid in enumerate(state.landmark_ids):
        x, y = state.mean[3 + 2 * l], state.mean[4 + 2 * l]
        e = math.hypot(x - truth[lid][0], y - truth[lid][1])
        assert e < 0.1, f"landmark {lid} at ({x:.3f}, {y:.3f}), truth {truth[lid]}: {e:.3f} m"
    check_map_to_odom(feed, final)
    assert slam.alive()


def test_unknown_ids_nearest_neighbour(peer, launcher):
    """id = −1 everywhere; `-p association:=nearest_neighbour` must build the same map.

    Also `-p state_full_covariance_max_landmarks:=2`: slam/state switches to the block
    covariance layout once the map has more than 2 landmarks."""
    from ekf_slam_msgs.msg import SlamState

    world = World(start=START)
    slam = start_slam(launcher, "association:=nearest_neighbour",
                      "state_full_covariance_max_landmarks:=2")
    feed, final = run_feed(peer, launcher, world, ids=False)
    state, pose = final_msgs(feed, final)
    check_pose(world, pose, final)
    L = len(state.landmark_ids)
    assert state.covariance_layout == SlamState.COVARIANCE_BLOCKS
    p = slam_state_covariance(state.covariance_layout, state.covariance, L)
    same = [m for m in feed.pose.msgs if m.header.stamp == state.header.stamp][-1]
    assert np.allclose(p[:3, :3], pose_cov_blocks(same.pose.covariance)[1], rtol=1e-12, atol=1e-15)
    for l in range(L):
        blk = p[3 + 2 * l:5 + 2 * l, 3 + 2 * l:5 + 2 * l]
        assert asymmetry(blk) < 1e-12 and is_psd(blk) and blk[0, 0] > 0
    assert L == len(world.landmarks), f"{L} landmarks mapped: {list(state.landmark_ids)}"
    assert len(set(state.landmark_ids)) == L and all(i >= 0 for i in state.landmark_ids)
    est = np.array(state.mean[3:]).reshape(L, 2)
    used = set()
    for lm in world.landmarks:
        d = np.hypot(est[:, 0] - lm.x, est[:, 1] - lm.y)
        j = int(np.argmin(d))
        assert d[j] < 0.1, f"no mapped landmark near {lm} (nearest {est[j]}, {d[j]:.3f} m)"
        assert j not in used, f"two true landmarks share map landmark {j}"
        used.add(j)
    check_map_to_odom(feed, final)
    assert slam.alive()


def test_best_effort_publishers_give_the_reliable_estimate(peer, launcher):
    """A `SensorDataQoS` driver (best-effort odometry and detections) feeds slam_node with its
    shipped input_reliability (best_effort); the same data published reliable into a slam_node
    with `input_reliability:=reliable` must give the same estimate.

    Compared on slam/state after the last scan (`map_publish_rate_hz:=0`: a state after
    every scan): when a prediction-only slam/pose goes out depends on wall-clock settling,
    the estimate after a scan does not."""
    world = World(start=START)
    out = {}
    for ns, best_effort in (("/sensor_qos", True), ("/reliable", False)):
        extra = [] if best_effort else ["input_reliability:=reliable"]
        start_slam(launcher, "map_publish_rate_hz:=0", *extra, ns=ns)
        feed, final = run_feed(peer, launcher, world, ns=ns, best_effort=best_effort)
        missing = ({ev[1] for ev in world.events(STEPS) if ev[0] == "odom"}
                   - {stamp_ns(m.header.stamp) for m in feed.pose.msgs})
        assert not missing, f"{ns}: no slam/pose at {len(missing)} odometry stamps"
        check_pose(world, final_msgs(feed, final)[1], final)
        out[ns] = {stamp_ns(m.header.stamp): m for m in feed.state.msgs}
    be, rel = out["/sensor_qos"], out["/reliable"]
    last = max(set(be) & set(rel))
    assert last >= max(ev[1] for ev in world.events(STEPS) if ev[0] == "scan")
    a, b = be[last], rel[last]
    assert list(a.landmark_ids) == list(b.landmark_ids) and len(a.landmark_ids) > 0
    assert np.allclose(a.mean, b.mean, rtol=1e-12, atol=1e-12), (a.mean, b.mean)
    assert np.allclose(a.covariance, b.covariance, rtol=1e-12, atol=1e-15)


def test_reliable_input_names_a_best_effort_publisher(peer, launcher):
    """With `input_reliability:=reliable`, best-effort publishers cannot match: slam_node says
    so once per publisher on /rosout, with the parameter that fixes it."""
    start_slam(launcher, "input_reliability:=reliable")
    feed = Feed(peer, best_effort=True)

    def warnings():
        return [m.msg for m in feed.rosout.msgs
                if m.level >= 30 and m.name.split(".")[-1] == "slam_node"
                and "cannot match" in m.msg]

    def about(topic):
        return [w for w in warnings() if w.startswith(f"{topic}: a publisher (best effort")]

    wait_until(lambda: launcher.assert_alive() or (about("/odom") and about(
        "/landmark_detections")), 20, "a QoS warning about each best-effort publisher",
        on_timeout=lambda: "\n".join(warnings()) or launcher.describe())
    for topic in ("/odom", "/landmark_detections"):
        assert "Set input_reliability: best_effort" in about(topic)[0], about(topic)[0]
    assert feed.odom_pub.get_subscription_count() == 0
    time.sleep(3.0)  # three more discovery checks
    assert len(about("/odom")) == 1 and len(about("/landmark_detections")) == 1, warnings()


@known_issue("a sample that an rclpy (Fast DDS) publisher sends right after it has matched "
             "slam_node's subscription usually reaches slam_node only 3.0 s later (Fast DDS's "
             "heartbeat period): it is dropped while slam_node (RustDDS) has not yet matched "
             "the writer, and RustDDS's preemptive ACKNACK on matching does not make Fast DDS "
             "resend it")
def test_first_samples_after_match_are_not_delayed(peer, launcher):
    """A publisher that starts right after the match (as `ros2 topic pub` or a driver does)
    must not lose max_detection_wait_s (1 s) of input: measure the first odometry's latency."""
    world = World(start=START)
    start_slam(launcher)
    feed = Feed(peer)
    feed.wait_matched(launcher)
    t0 = time.monotonic()
    feed.publish("odom", odom_msg(T0_NS, odom_pose(world.pose_at(0.0)), 0.5, 0.2), pause_s=0)
    wait_until(lambda: launcher.assert_alive() or len(feed.pose) > 0, 15,
               "slam/pose for the first odometry", poll=0.005, on_timeout=launcher.describe)
    latency = time.monotonic() - t0
    assert latency < 1.0, f"the first odometry took {latency:.2f} s to produce slam/pose"
