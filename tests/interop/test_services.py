"""slam_node's services (std_srvs/srv/Trigger) called from an rclpy client: ~/pause,
~/resume and ~/reset, each with a request it must refuse; the node keeps running."""
import random
import time

from conftest import wait_until
from feeder import T0_NS, World, odom_msg, scan_msg
from test_feed import START, final_msgs, odom_pose, run_feed, start_slam


def call(peer, name, timeout=15.0):
    """One Trigger call; returns the response."""
    from std_srvs.srv import Trigger

    client = peer.node.create_client(Trigger, name)
    try:
        assert client.wait_for_service(timeout_sec=timeout), f"no service {name}"
        future = client.call_async(Trigger.Request())
        wait_until(future.done, timeout, f"the response of {name}")
        return future.result()
    finally:
        peer.node.destroy_client(client)


def test_pause_resume_reset_from_rclpy(peer, launcher):
    world = World(start=START)
    slam = start_slam(launcher)
    feed, final = run_feed(peer, launcher, world)
    mapped = len(final_msgs(feed, final)[0].landmark_ids)
    assert mapped > 0

    r = call(peer, "/slam_node/pause")
    assert r.success and r.message.startswith("paused"), r.message
    r = call(peer, "/slam_node/pause")
    assert not r.success and "already paused" in r.message, r.message

    # A scan while paused is ignored, odometry still moves the estimate: the next pose comes
    # out, and the map stays the same.
    dt_ns = round(world.dt_s * 1e9)
    t = final + dt_ns
    pose = world.pose_at((t - T0_NS) / 1e9)
    feed.publish("scan", scan_msg(t, world.scan(pose, random.Random(7)), world))
    feed.publish("odom", odom_msg(t, odom_pose(pose), world.v_mps, world.omega_radps))
    wait_until(lambda: any(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t
                           for m in feed.pose.msgs), 15, "slam/pose after the paused scan",
               check=launcher.assert_alive)

    r = call(peer, "/slam_node/resume")
    assert r.success and r.message.startswith("resumed"), r.message
    r = call(peer, "/slam_node/resume")
    assert not r.success and "not paused" in r.message, r.message

    r = call(peer, "/slam_node/reset")
    assert r.success and f"{mapped} landmarks" in r.message, r.message
    wait_until(lambda: feed.state.msgs and len(feed.state.msgs[-1].landmark_ids) == 0, 15,
               "slam/state with the map cleared", check=launcher.assert_alive)
    assert slam.alive()

    # Each call is in the log, the refusals as warnings.
    def said(level, text):
        return any(m.level == level and text in m.msg and m.name.split(".")[-1] == "slam_node"
                   for m in feed.rosout.msgs)

    wait_until(lambda: said(30, "/slam_node/pause: already paused") and said(
        20, "/slam_node/reset: reset:"), 10, "the service calls on /rosout")


def pose_msg(frame, x, y, yaw, var=(0.25, 0.25, 0.0685)):
    """A PoseWithCovarianceStamped as RViz's "2D Pose Estimate" sends it."""
    import math

    from geometry_msgs.msg import PoseWithCovarianceStamped

    m = PoseWithCovarianceStamped()
    m.header.frame_id = frame
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    cov = [0.0] * 36
    cov[0], cov[7], cov[35] = var
    m.pose.covariance = cov
    return m


def test_set_pose_and_initialpose_from_rclpy(peer, launcher):
    """`~/set_pose` (ekf_slam_msgs/srv/SetPose) and `/initialpose` put the robot at the pose
    and keep the map; a pose in another frame or with a covariance that is not PSD is
    refused with the reason."""
    import numpy as np
    from ekf_slam_msgs.srv import SetPose
    from geometry_msgs.msg import PoseWithCovarianceStamped

    from conftest import qos_reliable
    from geometry import slam_state_covariance

    world = World(start=START)
    slam = start_slam(launcher, "map_publish_rate_hz:=0")
    feed, final = run_feed(peer, launcher, world)
    before = final_msgs(feed, final)[0]
    landmarks = list(before.mean[3:])

    client = peer.node.create_client(SetPose, "/slam_node/set_pose")
    assert client.wait_for_service(timeout_sec=15)

    def set_pose(msg):
        future = client.call_async(SetPose.Request(pose=msg))
        wait_until(future.done, 15, "the response of /slam_node/set_pose")
        return future.result()

    r = set_pose(pose_msg("odom", 1.0, 2.0, 0.3))
    assert not r.success and "expected `map`" in r.message, r.message
    bad = pose_msg("map", 1.0, 2.0, 0.3)
    bad.pose.covariance = [0.0] * 36
    bad.pose.covariance[0], bad.pose.covariance[1] = 1.0, 2.0
    bad.pose.covariance[6], bad.pose.covariance[7] = 2.0, 1.0
    r = set_pose(bad)
    assert not r.success and "positive semi-definite" in r.message, r.message

    def newest_state():
        return feed.state.msgs[-1]

    r = set_pose(pose_msg("map", 1.0, 2.0, 0.3))
    assert r.success and "the map is kept" in r.message, r.message
    wait_until(lambda: np.allclose(newest_state().mean[:3], [1.0, 2.0, 0.3], atol=1e-9), 15,
               "slam/state at the set pose", check=launcher.assert_alive)
    s = newest_state()
    assert np.allclose(s.mean[3:], landmarks, atol=0, rtol=0), "the map moved"
    p = slam_state_covariance(s.covariance_layout, s.covariance, len(s.landmark_ids))
    assert np.allclose(np.diag(p[:3, :3]), [0.25, 0.25, 0.0685], rtol=1e-12)
    assert np.all(p[:3, 3:] == 0.0), "robot-map cross-covariance after set_pose"

    # /initialpose, as RViz publishes it.
    pub = peer.publisher(PoseWithCovarianceStamped, "/initialpose", qos_reliable(10))
    wait_until(lambda: pub.get_subscription_count() > 0, 15, "slam_node on /initialpose")
    time.sleep(1.0)  # slam_node's side of the match (see test_feed.handshake)
    pub.publish(pose_msg("map", -3.0, 0.5, -1.0))
    wait_until(lambda: np.allclose(newest_state().mean[:3], [-3.0, 0.5, -1.0], atol=1e-9), 15,
               "slam/state at the pose from /initialpose", check=launcher.assert_alive)
    assert np.allclose(newest_state().mean[3:], landmarks, atol=0, rtol=0)
    assert slam.alive()


def test_sim_node_pause_and_step_walk_prediction_then_observation(peer, launcher):
    """sim_node's `~/pause`, `~/step` and `~/resume` from rclpy: paused, nothing goes out;
    each step publishes exactly one phase, the prediction (odom) or the observation
    (landmark_detections at the same stamp), and says which."""
    from mrpt_msgs.msg import ObservationRangeBearing
    from nav_msgs.msg import Odometry

    from conftest import CONFIG_DIR, qos_reliable

    odom = peer.record(Odometry, "/odom", qos_reliable(1000))
    dets = peer.record(ObservationRangeBearing, "/landmark_detections", qos_reliable(1000))
    sim = launcher.start("sim_node", ros_args=[
        "--params-file", CONFIG_DIR / "sim_node.yaml", "-p", "speed:=2.0",
        "-p", "evaluate:=false", "-p", "flow_control.pose_topics:=[]",
        "-p", "flow_control.state_topics:=[]"])
    r = call(peer, "/sim_node/step")
    assert not r.success and "not paused" in r.message, r.message
    wait_until(lambda: len(odom) >= 4, 30, "sim_node's odometry", check=launcher.assert_alive)

    assert call(peer, "/sim_node/pause").success
    time.sleep(0.5)  # what was already on the wire
    held = (len(odom), len(dets))
    time.sleep(1.5)
    assert (len(odom), len(dets)) == held, "sim_node published while paused"

    def stamp(m):
        return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec

    phases = []
    for _ in range(12):
        before = (len(odom), len(dets))
        r = call(peer, "/sim_node/step")
        assert r.success, r.message
        wait_until(lambda: (len(odom), len(dets)) != before, 10, "the stepped message")
        time.sleep(0.3)  # nothing else follows
        after = (len(odom), len(dets))
        if r.message.startswith("published the prediction"):
            assert after == (before[0] + 1, before[1]), (r.message, before, after)
            phases.append(("prediction", stamp(odom.msgs[-1])))
        else:
            assert r.message.startswith("published the observation"), r.message
            assert after == (before[0], before[1] + 1), (r.message, before, after)
            phases.append(("observation", stamp(dets.msgs[-1])))
    kinds = [k for k, _ in phases]
    assert "observation" in kinds and "prediction" in kinds, kinds
    for (k0, t0), (k1, t1) in zip(phases, phases[1:]):
        if k1 == "observation":
            assert k0 == "prediction" and t1 == t0, phases  # the scan of the step just predicted
        else:
            assert t1 > t0, phases

    assert call(peer, "/sim_node/resume").success
    n = len(odom)
    wait_until(lambda: len(odom) > n + 3, 15, "odometry after resume", check=launcher.assert_alive)
    assert sim.alive()
