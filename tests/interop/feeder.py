"""A small known world and an rclpy publisher that stands in for a robot's drivers.

The robot drives exact circular arcs (constant v, ω); its wheel odometry is perfect (the
odom pose equals the true pose, the odom frame coincides with the map frame at the start)
and a range/bearing sensor at the robot origin reports the landmarks within range with
small seeded Gaussian noise, as `mrpt_msgs/ObservationRangeBearing` in `base_link`.
Stamps are wall-clock-like (around 1.7e9 s), as on a real robot, not simulated from zero.
"""
import math
import random
from dataclasses import dataclass, field

from geometry import quat_from_yaw, wrap

T0_NS = 1_700_000_000 * 1_000_000_000


@dataclass
class Landmark:
    id: int
    x: float
    y: float


@dataclass
class World:
    landmarks: list = field(default_factory=lambda: [
        Landmark(3, 2.0, -1.0),
        Landmark(5, 4.0, 3.0),
        Landmark(8, -1.5, 3.5),
        Landmark(12, 1.0, 6.0),
    ])
    start: tuple = (0.0, 0.0, 0.0)
    v_mps: float = 0.5
    omega_radps: float = 0.2
    dt_s: float = 0.1
    scan_every: int = 5                 # a scan every 5 odometry steps (2 Hz)
    max_range_m: float = 8.0
    sigma_range_m: float = 0.02
    sigma_bearing_rad: float = 0.005
    seed: int = 11

    def pose_at(self, t_s):
        """True pose after t_s seconds of the constant control (exact arc)."""
        x0, y0, th0 = self.start
        v, w = self.v_mps, self.omega_radps
        if abs(w) < 1e-12:
            return (x0 + v * t_s * math.cos(th0), y0 + v * t_s * math.sin(th0), th0)
        th = th0 + w * t_s
        return (x0 + v / w * (math.sin(th) - math.sin(th0)),
                y0 - v / w * (math.cos(th) - math.cos(th0)), wrap(th))

    def scan(self, pose, rng, ids=True):
        """[(range, bearing, id)] of the visible landmarks, shuffled."""
        out = []
        for lm in self.landmarks:
            dx, dy = lm.x - pose[0], lm.y - pose[1]
            r = math.hypot(dx, dy)
            if r > self.max_range_m:
                continue
            rm = abs(r + rng.gauss(0.0, self.sigma_range_m))
            b = wrap(math.atan2(dy, dx) - pose[2] + rng.gauss(0.0, self.sigma_bearing_rad))
            out.append((rm, b, lm.id if ids else -1))
        rng.shuffle(out)
        return out

    def events(self, steps, ids=True, scan_offset_ns=None):
        """Time-ordered ('odom', stamp_ns, pose, v, ω) and ('scan', stamp_ns, detections).

        Scans are stamped `scan_offset_ns` after an odometry stamp (default: half a step, so
        the estimator must split the motion interval) and come before the odometry that
        covers them, as a sensor driver with its own clock would deliver them."""
        rng = random.Random(self.seed)
        dt_ns = round(self.dt_s * 1e9)
        off = dt_ns // 2 if scan_offset_ns is None else scan_offset_ns
        ev = []
        for k in range(steps + 1):
            t = k * dt_ns
            ev.append(("odom", T0_NS + t, self.pose_at(t / 1e9), self.v_mps, self.omega_radps))
            if k > 0 and k % self.scan_every == 0 and k < steps:
                ts = t + off
                ev.append(("scan", T0_NS + ts, self.scan(self.pose_at(ts / 1e9), rng, ids)))
        return ev


def to_time(stamp_ns):
    from builtin_interfaces.msg import Time

    return Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)


def odom_msg(stamp_ns, pose, v, w, frame="odom", child="base_link"):
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.stamp = to_time(stamp_ns)
    m.header.frame_id = frame
    m.child_frame_id = child
    m.pose.pose.position.x, m.pose.pose.position.y = float(pose[0]), float(pose[1])
    qx, qy, qz, qw = quat_from_yaw(pose[2])
    m.pose.pose.orientation.x, m.pose.pose.orientation.y = qx, qy
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = qz, qw
    cov = [0.0] * 36
    for i, s in zip((0, 7, 14, 21, 28, 35), (1e-4, 1e-4, 1e6, 1e6, 1e6, 1e-4)):
        cov[i] = s
    m.pose.covariance = cov
    m.twist.twist.linear.x = float(v)
    m.twist.twist.angular.z = float(w)
    tcov = [0.0] * 36
    for i, s in zip((0, 7, 14, 21, 28, 35), (1e-3, 1e-6, 1e6, 1e6, 1e6, 1e-3)):
        tcov[i] = s
    m.twist.covariance = tcov
    return m


def scan_msg(stamp_ns, detections, world, frame="base_link"):
    from mrpt_msgs.msg import ObservationRangeBearing, SingleRangeBearingObservation

    m = ObservationRangeBearing()
    m.header.stamp = to_time(stamp_ns)
    m.header.frame_id = frame
    m.sensor_pose_on_robot.orientation.w = 1.0
    m.min_sensor_distance = 0.0
    m.max_sensor_distance = float(world.max_range_m)
    m.sensor_std_range = float(world.sigma_range_m)
    m.sensor_std_yaw = float(world.sigma_bearing_rad)
    m.sensor_std_pitch = 0.0
    m.sensed_data = [
        SingleRangeBearingObservation(range=float(r), yaw=float(b), pitch=0.0, id=int(i))
        for r, b, i in detections
    ]
    return m


def clock_msg(stamp_ns):
    from rosgraph_msgs.msg import Clock

    return Clock(clock=to_time(stamp_ns))


class Feed:
    """rclpy publishers of `odom` and `landmark_detections` into a running slam_node, and
    recorders of its outputs (root namespace, default topic names)."""

    def __init__(self, peer, ns="", best_effort=False):
        from ekf_slam_msgs.msg import SlamState
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from mrpt_msgs.msg import ObservationRangeBearing
        from nav_msgs.msg import Odometry
        from rcl_interfaces.msg import Log
        from tf2_msgs.msg import TFMessage

        from conftest import qos_best_effort, qos_reliable

        self.peer = peer
        self.ns = ns
        sensor = qos_best_effort if best_effort else qos_reliable
        self.odom_pub = peer.publisher(Odometry, f"{ns}/odom", sensor(1000))
        self.det_pub = peer.publisher(ObservationRangeBearing, f"{ns}/landmark_detections",
                                      sensor(1000))
        self.pose = peer.record(PoseWithCovarianceStamped, f"{ns}/slam/pose", qos_reliable(1000))
        self.state = peer.record(SlamState, f"{ns}/slam/state", qos_reliable(1000))
        self.tf = peer.record(TFMessage, "/tf", qos_reliable(100))
        self.rosout = peer.record(Log, "/rosout", qos_reliable(1000))

    def wait_matched(self, launcher, timeout=30.0):
        from conftest import wait_until

        wait_until(lambda: self.odom_pub.get_subscription_count() > 0
                   and self.det_pub.get_subscription_count() > 0
                   and self.peer.node.count_publishers(f"{self.ns}/slam/pose") > 0
                   and self.peer.node.count_publishers(f"{self.ns}/slam/state") > 0,
                   timeout, "slam_node to match odom, landmark_detections, slam/pose and "
                   "slam/state", on_timeout=launcher.describe, check=launcher.assert_alive)

    def publish(self, msg_kind, msg, pause_s=0.004):
        import time

        (self.odom_pub if msg_kind == "odom" else self.det_pub).publish(msg)
        time.sleep(pause_s)
