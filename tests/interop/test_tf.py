"""Detections in a sensor frame: an rclpy driver publishes the camera mount on /tf_static and
its detections in `camera_link`. slam_node must use them through that mount and give the
estimate of the same detections published in `base_link` with the mount in
`sensor_pose_on_robot` (the mrpt convention), bit for bit up to rounding."""
import math

import numpy as np

from conftest import qos_latched, qos_reliable, wait_until
from feeder import World, scan_msg
from geometry import quat_from_yaw
from test_feed import START, final_msgs, run_feed, start_slam

MOUNT = (0.3, -0.1, 0.5)  # camera_link in base_link: x, y (m), yaw (rad)


def in_camera(detections):
    """(range, bearing, id) seen from base_link -> the same points seen from camera_link."""
    x0, y0, a = MOUNT
    out = []
    for r, b, i in detections:
        px, py = r * math.cos(b) - x0, r * math.sin(b) - y0
        cx, cy = math.cos(a) * px + math.sin(a) * py, -math.sin(a) * px + math.cos(a) * py
        out.append((math.hypot(cx, cy), math.atan2(cy, cx), i))
    return out


def camera_frame_scan(t, detections, world):
    return scan_msg(t, in_camera(detections), world, frame="camera_link")


def mounted_scan(t, detections, world):
    m = scan_msg(t, in_camera(detections), world)
    p = m.sensor_pose_on_robot
    p.position.x, p.position.y = MOUNT[0], MOUNT[1]
    qx, qy, qz, qw = quat_from_yaw(MOUNT[2])
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = qx, qy, qz, qw
    return m


def publish_mount(peer, launcher):
    """The driver's static transform, as tf2_ros's StaticTransformBroadcaster sends it; waits
    until slam_node's /diagnostics counts it, so that no scan comes before the mount."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    diagnostics = peer.record(DiagnosticArray, "/diagnostics", qos_reliable(100))

    def mount_received():
        for array in diagnostics.msgs:
            for st in array.status:
                if st.name == "camera/slam_node: inputs":
                    kv = {v.key: v.value for v in st.values}
                    if int(kv.get("/tf_static messages received", "0")) >= 1:
                        return True
        return False

    def send(feed):
        pub = peer.publisher(TFMessage, "/tf_static", qos_latched(1))
        ts = TransformStamped()
        ts.header.frame_id, ts.child_frame_id = "base_link", "camera_link"
        ts.transform.translation.x, ts.transform.translation.y = MOUNT[0], MOUNT[1]
        q = quat_from_yaw(MOUNT[2])
        r = ts.transform.rotation
        r.x, r.y, r.z, r.w = q
        pub.publish(TFMessage(transforms=[ts]))
        wait_until(lambda: pub.get_subscription_count() > 0, 15, "slam_node on /tf_static",
                   check=launcher.assert_alive)
        feed.keep = pub  # alive for the whole run, as a broadcaster is
        wait_until(mount_received, 15, "slam_node's /diagnostics counting the /tf_static mount",
                   check=launcher.assert_alive)
    return send


def test_detections_in_camera_link_use_the_mount_from_tf_static(peer, launcher):
    world = World(start=START)
    start_slam(launcher, "map_publish_rate_hz:=0", ns="/camera")
    feed_c, final_c = run_feed(peer, launcher, world, ns="/camera", make_scan=camera_frame_scan,
                               before=publish_mount(peer, launcher))
    start_slam(launcher, "map_publish_rate_hz:=0", ns="/mounted")
    feed_m, final_m = run_feed(peer, launcher, world, ns="/mounted", make_scan=mounted_scan)
    assert final_c == final_m
    a, b = final_msgs(feed_c, final_c)[0], final_msgs(feed_m, final_m)[0]
    assert len(a.landmark_ids) == len(world.landmarks), f"mapped {list(a.landmark_ids)}"
    assert list(a.landmark_ids) == list(b.landmark_ids)
    # Compared on the state after the last scan (see
    # test_feed.test_best_effort_publishers_give_the_reliable_estimate).
    sa = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m for m in feed_c.state.msgs}
    sb = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m for m in feed_m.state.msgs}
    last = max(set(sa) & set(sb))
    assert np.allclose(sa[last].mean, sb[last].mean, rtol=1e-9, atol=1e-9)
    assert np.allclose(sa[last].covariance, sb[last].covariance, rtol=1e-9, atol=1e-12)
