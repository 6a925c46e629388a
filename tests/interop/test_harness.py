"""Self-checks of the harness, independent of our nodes: if these fail, the suite's own
wiring (netns, rclpy, Cyclone, the IDL declarations) is broken, not slam_node/sim_node."""
import math
import os
import subprocess
import sys
from pathlib import Path

from conftest import RosPeer, new_domain, qos_reliable, visible_interfaces, wait_until
from cyclone_peer import CyclonePeer
from cyclone_types import PoseWithCovarianceStamped as CycPose
from geometry import yaw_of

HERE = Path(__file__).resolve().parent


def test_only_loopback_visible():
    assert visible_interfaces() == ["lo"]
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_rclpy_roundtrip_between_contexts():
    """Two rclpy contexts on one domain see each other (Fast DDS over lo)."""
    from geometry_msgs.msg import PoseWithCovarianceStamped

    d = new_domain()
    a, b = RosPeer(d, "harness_a"), RosPeer(d, "harness_b")
    try:
        rec = b.record(PoseWithCovarianceStamped, "/harness/pose", qos_reliable(10))
        pub = a.publisher(PoseWithCovarianceStamped, "/harness/pose", qos_reliable(10))
        a.wait_for_subscribers(pub, 1, timeout=20)
        m = PoseWithCovarianceStamped()
        m.header.frame_id = "map"
        m.pose.covariance = [float(i) for i in range(36)]
        wait_until(lambda: (pub.publish(m), len(rec) > 0)[1], 10, "the sample", poll=0.1)
        assert list(rec.last.pose.covariance) == [float(i) for i in range(36)]
    finally:
        a.close()
        b.close()


def test_cyclone_reads_ros_pose_from_fastdds(tmp_path):
    """The Cyclone peer's IDL declaration of PoseWithCovarianceStamped reads what rclpy
    writes (stand-in publisher in its own process, without XTypes type propagation, as
    RustDDS announces none)."""
    d = new_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(d),
               FASTDDS_DEFAULT_PROFILES_FILE=str(HERE / "fastdds_no_type_propagation.xml"))
    log = open(tmp_path / "standin.log", "wb")
    proc = subprocess.Popen([sys.executable, str(HERE / "standin_pose_pub.py"), "/slam/pose", "30"],
                            env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    cyc = CyclonePeer(d)
    try:
        r = cyc.reader("rt/slam/pose", CycPose, depth=100)
        wait_until(lambda: len(r) >= 5, 25, "5 samples on rt/slam/pose via Cyclone",
                   on_timeout=lambda: "\n" + (tmp_path / "standin.log").read_text())
        for s in r.samples:
            k = s.header.stamp.sec
            assert s.header.frame_id == "map"
            assert (s.pose.pose.position.x, s.pose.pose.position.y) == (float(k), float(2 * k))
            q = s.pose.pose.orientation
            assert math.isclose(yaw_of((q.x, q.y, q.z, q.w)), 0.01 * k, abs_tol=1e-12)
            assert list(s.pose.covariance) == [i + k / 1000.0 for i in range(36)]
    finally:
        cyc.close()
        proc.kill()
        proc.wait()
        log.close()
