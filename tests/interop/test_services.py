"""slam_node's services (std_srvs/srv/Trigger) called from an rclpy client: ~/pause,
~/resume and ~/reset, each with a request it must refuse; the node keeps running."""
import random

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
