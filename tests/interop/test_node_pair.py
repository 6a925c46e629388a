"""sim_node + slam_node as separate processes, observed by rclpy (Fast DDS) and Cyclone DDS.

One run of the lab_yard scenario (32 s simulated, at 4× real time) in the namespace
/robot1 with the detections topic remapped on both nodes, launched as a user would:

  slam_node --ros-args -r __ns:=/robot1 -r landmark_detections:=sensors/landmarks \
      --params-file config/slam_node.yaml --params-file <lab_yard filter section> \
      -p use_sim_time:=true
  sim_node --ros-args -r __ns:=/robot1 -r landmark_detections:=sensors/landmarks \
      --params-file config/sim_node.yaml -p scenario:=lab_yard -p speed:=4.0 \
      -p min_subscribers:=2

Every output is recorded from before the start (rclpy subscribes first; the simulator waits
for 2 subscribers, slam_node and this observer), then each test checks one aspect of the
recording. The last test stops the nodes with SIGINT and checks they leave cleanly.
"""
import math
import time

import numpy as np
import pytest
import yaml

from conftest import (CONFIG_DIR, STRICT, Launcher, RosPeer, known_issue, new_domain, qos_clock,
                      qos_latched, qos_reliable, wait_until)
from cyclone_peer import CyclonePeer
from cyclone_types import PoseWithCovarianceStamped as CycPose
from geometry import (POSE_XY_YAW, POSE_Z_ROLL_PITCH, Transform, asymmetry, is_psd,
                      pose_cov_blocks, pose_error, quat_norm, slam_state_covariance,
                      stamp_ns, tilt_of, yaw_of)

NS = "/robot1"
# This test's own rclpy node (it only subscribes).
OBSERVER_NODES = ("interop_observer",)
DETECTIONS = f"{NS}/sensors/landmarks"
SCENARIO = "lab_yard"
SPEED = 4.0

T = {  # topic -> (ROS type name, python type import path)
    f"{NS}/odom": ("nav_msgs/msg/Odometry", "nav_msgs.msg.Odometry"),
    DETECTIONS: ("mrpt_msgs/msg/ObservationRangeBearing", "mrpt_msgs.msg.ObservationRangeBearing"),
    f"{NS}/ground_truth/pose": ("geometry_msgs/msg/PoseStamped", "geometry_msgs.msg.PoseStamped"),
    f"{NS}/ground_truth/landmarks": ("visualization_msgs/msg/MarkerArray",
                                     "visualization_msgs.msg.MarkerArray"),
    "/tf": ("tf2_msgs/msg/TFMessage", "tf2_msgs.msg.TFMessage"),
    "/clock": ("rosgraph_msgs/msg/Clock", "rosgraph_msgs.msg.Clock"),
    f"{NS}/slam/pose": ("geometry_msgs/msg/PoseWithCovarianceStamped",
                        "geometry_msgs.msg.PoseWithCovarianceStamped"),
    f"{NS}/slam/path": ("nav_msgs/msg/Path", "nav_msgs.msg.Path"),
    f"{NS}/slam/landmarks": ("visualization_msgs/msg/MarkerArray",
                             "visualization_msgs.msg.MarkerArray"),
    f"{NS}/slam/state": ("ekf_slam_msgs/msg/SlamState", "ekf_slam_msgs.msg.SlamState"),
    f"{NS}/slam/associations": ("ekf_slam_msgs/msg/Associations",
                                "ekf_slam_msgs.msg.Associations"),
    f"{NS}/evaluation": ("ekf_slam_msgs/msg/EvaluationState", "ekf_slam_msgs.msg.EvaluationState"),
    "/rosout": ("rcl_interfaces/msg/Log", "rcl_interfaces.msg.Log"),
}
LATCHED = {f"{NS}/ground_truth/landmarks"}


def msg_type(path):
    mod, name = path.rsplit(".", 1)
    return getattr(__import__(mod, fromlist=[name]), name)


def msg_stamp(m):
    """Stamp (ns) of a message, or of the first marker of a MarkerArray (-1 if empty)."""
    if hasattr(m, "header"):
        return stamp_ns(m.header.stamp)
    return stamp_ns(m.markers[0].header.stamp) if m.markers else -1


def load_scenario():
    with open(CONFIG_DIR / "scenarios" / f"{SCENARIO}.yaml") as f:
        return yaml.safe_load(f)


class PairRun:
    """Recorded outputs of one sim_node + slam_node run."""

    def __init__(self, tmp_dir):
        self.scenario = load_scenario()
        sim = self.scenario["simulation"]
        self.dt_ns = round(sim["dt_s"] * 1e9)
        self.steps = round(sim["duration_s"] / sim["dt_s"])
        self.final_ns = self.steps * self.dt_ns
        self.truth_landmarks = {lm["id"]: (lm["x_m"], lm["y_m"]) for lm in sim["landmarks"]}
        self.domain = new_domain()
        self.launcher = Launcher(self.domain, tmp_dir)
        self.peer = RosPeer(self.domain, OBSERVER_NODES[0])
        self.cyclone = CyclonePeer(self.domain)
        self.rec = {}
        for topic, (_, path) in T.items():
            if topic == "/clock":
                qos = qos_clock()
            elif topic == "/tf":
                qos = qos_reliable(100)
            elif topic in LATCHED:
                qos = qos_latched(1)
            else:
                qos = qos_reliable(1000)
            self.rec[topic] = self.peer.record(msg_type(path), topic, qos)
        self.cyc_pose = self.cyclone.reader(f"rt{NS}/slam/pose", CycPose, depth=1000)

        ip = sim["initial_pose"]
        slam_params = dict(self.scenario["filter"])
        slam_params["initial_pose"] = [ip["x_m"], ip["y_m"], ip["theta_rad"]]
        params_file = tmp_dir / "slam_lab_yard.yaml"
        # The node runs as /robot1/slam_node: a relative `slam_node:` key would not apply
        # (rcl prefixes it with `/`), so use the fully qualified name, as a launch file would.
        params_file.write_text(yaml.safe_dump({f"{NS}/slam_node": {"ros__parameters": slam_params}}))
        remap = ["-r", f"__ns:={NS}", "-r", "landmark_detections:=sensors/landmarks"]
        self.slam = self.launcher.start("slam_node", ros_args=[
            *remap, "--params-file", CONFIG_DIR / "slam_node.yaml", "--params-file", params_file,
            # Reliable, as the demo: the simulator's first samples can go out before
            # slam_node has matched its writers, and only a reliable reader gets them again.
            "-p", "use_sim_time:=true", "-p", "input_reliability:=reliable"])
        # slam_node's outputs must be matched before the simulator starts; the simulator
        # itself waits for its two subscribers (slam_node and us).
        for topic in (f"{NS}/slam/pose", f"{NS}/slam/path", f"{NS}/slam/state",
                      f"{NS}/slam/landmarks", f"{NS}/slam/associations"):
            self.wait_pub(topic)
        self.node_seen = {}  # node -> s after the simulator's start when rclpy first saw it
        self.t_sim = time.monotonic()
        self.sim = self.launcher.start("sim_node", ros_args=[
            *remap, "--params-file", CONFIG_DIR / "sim_node.yaml", "-p", f"scenario:={SCENARIO}",
            "-p", f"speed:={SPEED}", "-p", "min_subscribers:=2"])
        self.wait_pub(f"{NS}/odom")
        # The run: every step's odometry, and a slam/pose at the final stamp. Half-way
        # through, while every node is up, take a snapshot of the ROS graph.
        self.graph = self.publishers = self.nodes = None
        wait_until(lambda: self._alive() and self._snapshot()
                   and len(self.rec[f"{NS}/odom"]) >= self.steps + 1
                   and any(stamp_ns(m.header.stamp) >= self.final_ns
                           for m in self.rec[f"{NS}/slam/pose"].msgs),
                   60 + self.steps * sim["dt_s"] / SPEED,
                   f"the {self.steps}-step run (odom + slam/pose up to t = {self.final_ns / 1e9} s)",
                   poll=0.1, on_timeout=self.describe)
        # Let the rate-limited outputs (path, map, state, evaluation) catch up.
        wait_until(lambda: self._snapshot() and self._latest(f"{NS}/slam/state") >= self.final_ns
                   and self._latest(f"{NS}/evaluation") >= self.final_ns
                   and self._latest(f"{NS}/slam/path") >= self.final_ns, 15,
                   "slam/state, slam/path and evaluation at the final stamp", poll=0.1,
                   on_timeout=self.describe)
        if self.graph is None or self.nodes is None:  # not every node was seen during the run
            self._snapshot(force=True)
        self.graph_after = self.peer.topic_types()

    def _snapshot(self, force=False):
        node = self.peer.node
        names = node.get_node_names_and_namespaces()
        for n in ("slam_node", "sim_node", "evaluator"):
            if n not in self.node_seen and (n, NS) in names:
                self.node_seen[n] = time.monotonic() - self.t_sim
        done = len(self.rec[f"{NS}/odom"])
        # The topics, their types and the echo subscribers a quarter into the run, while
        # every node is up. They depend on the endpoints only, not on which node owns them.
        if self.graph is None and (force or done >= self.steps // 4):
            self.graph = self.peer.topic_types()
            self.echo = self._echo_all()
            self._late_map_mid_run()
        # Who publishes what, once rclpy knows every node (or at the end of the run).
        if self.graph is not None and self.nodes is None and (force or len(self.node_seen) == 3):
            self.publishers = {t: node.get_publishers_info_by_topic(t) for t in self.graph}
            self.nodes = set(node.get_node_names_and_namespaces())
        return True

    def _late_map_mid_run(self):
        """Transient-local subscriptions (depth 100) to the latched map, created mid-run: all
        they should get from before their creation is the one latest sample."""
        from ekf_slam_msgs.msg import SlamState
        from visualization_msgs.msg import MarkerArray

        self.mid_latest = {t: self._latest(t) for t in (f"{NS}/slam/state",
                                                        f"{NS}/slam/landmarks")}
        self.mid_late = {
            f"{NS}/slam/state": self.peer.record(SlamState, f"{NS}/slam/state", qos_latched(100)),
            f"{NS}/slam/landmarks": self.peer.record(MarkerArray, f"{NS}/slam/landmarks",
                                                    qos_latched(100)),
        }

    def _echo_all(self):
        """Like `ros2 topic echo` on every advertised topic: the type from the graph, the
        QoS chosen from the publishers' (reliable / transient local only if all offer it)."""
        import importlib

        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        echo = {}
        node = self.peer.node
        for topic, types in self.graph.items():
            # Every publisher but this test's own nodes: rclpy can list one of ours under
            # _CREATED_BY_BARE_DDS_APP_ while its node information is still on the way.
            infos = [i for i in node.get_publishers_info_by_topic(topic)
                     if i.node_name not in OBSERVER_NODES]
            if not infos or len(types) != 1:
                continue
            pkg, _, name = types[0].split("/")
            cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
            rel = (ReliabilityPolicy.RELIABLE
                   if all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
                   else ReliabilityPolicy.BEST_EFFORT)
            dur = (DurabilityPolicy.TRANSIENT_LOCAL
                   if all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for i in infos)
                   else DurabilityPolicy.VOLATILE)
            echo[topic] = self.peer.record(cls, topic, QoSProfile(depth=10, reliability=rel,
                                                                   durability=dur))
        return echo

    def _alive(self):
        self.launcher.assert_alive()
        return True

    def _latest(self, topic):
        return max((msg_stamp(m) for m in self.rec[topic].msgs), default=-1)

    def wait_pub(self, topic, timeout=30):
        wait_until(lambda: self._alive() and self.peer.node.count_publishers(topic) > 0,
                   timeout, f"a publisher on {topic}", poll=0.05, on_timeout=self.describe)

    def describe(self):
        counts = {t: len(r) for t, r in self.rec.items()}
        return f"\nrecorded: {counts}{self.launcher.describe()}"

    def msgs(self, topic):
        return self.rec[topic].msgs

    def by_stamp(self, topic):
        return {stamp_ns(m.header.stamp): m for m in self.msgs(topic)}

    def close(self):
        self.launcher.stop_all()
        self.cyclone.close()
        self.peer.close()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    r = None
    try:
        r = PairRun(tmp_path_factory.mktemp("pair"))
        yield r
    finally:
        if r is not None:
            r.close()


def fail_with(run, msg):
    return msg + run.describe()


# --------------------------------------------------------------------------- graph
def test_advertised_types_are_the_standard_ones(run):
    """Every topic carries exactly its standard ROS 2 type (what `ros2 topic echo` needs)."""
    graph = run.graph
    wrong = {}
    for topic, (ros_type, _) in T.items():
        types = graph.get(topic)
        if topic == "/clock":
            if types is None or ros_type not in types:
                wrong[topic] = types  # the extra type is test_clock_has_only_the_clock_type
        elif types != [ros_type]:
            wrong[topic] = types
    assert not wrong, fail_with(run, f"topics without exactly their standard type: {wrong}\n"
                                     f"graph: {graph}")
    assert f"{NS}/landmark_detections" not in graph, "remap of landmark_detections ignored"


def test_echo_every_advertised_topic(run):
    """A subscriber built only from the graph (type name → class, QoS from the publishers),
    as `ros2 topic echo` builds it, receives every output of our nodes."""
    # /clock with its two types is test_clock_has_only_the_clock_type's business.
    expected = {t for t in T if t != "/rosout"
                and not (t == "/clock" and len(run.graph.get(t, [])) > 1)}
    missing = sorted(t for t in expected if t not in run.echo)
    silent = sorted(t for t in expected if t in run.echo and len(run.echo[t]) == 0)
    assert not missing and not silent, fail_with(
        run, f"not echoable (several types or no publisher): {missing}; echoed nothing: {silent}")


@known_issue("ros2-client's spinner subscribes /clock as builtin_interfaces/msg/Time in every "
             "node, so /clock has two types: `ros2 topic echo /clock` refuses a topic with more "
             "than one type, and every node logs a RustDDS 'Inconsistent topic update' ERROR")
def test_clock_has_only_the_clock_type(run):
    assert run.graph.get("/clock") == ["rosgraph_msgs/msg/Clock"], run.graph.get("/clock")


def test_publishers_are_our_nodes(run):
    """The publishers of each output are the expected nodes, with the standard type."""
    never = sorted({"slam_node", "sim_node", "evaluator"} - set(run.node_seen))
    if never and not STRICT:
        # Without a node's information rclpy cannot name its publishers: that is the known
        # issue test_nodes_visible_within_2_s reports, not a wrong publisher.
        pytest.xfail(f"known interop issue: rclpy never learnt the nodes {never} during the run")
    expect = {
        f"{NS}/odom": {"sim_node"}, DETECTIONS: {"sim_node"},
        f"{NS}/ground_truth/pose": {"sim_node"}, f"{NS}/ground_truth/landmarks": {"sim_node"},
        f"{NS}/slam/pose": {"slam_node"}, f"{NS}/slam/path": {"slam_node"},
        f"{NS}/slam/landmarks": {"slam_node"}, f"{NS}/slam/state": {"slam_node"},
        f"{NS}/slam/associations": {"slam_node"}, f"{NS}/evaluation": {"evaluator"}, "/tf": {"sim_node", "slam_node"},
        "/clock": {"sim_node"},
    }
    problems = []
    for topic, names in expect.items():
        infos = run.publishers.get(topic, [])
        got = {(i.node_name, i.node_namespace) for i in infos}
        if got != {(n, NS) for n in names}:
            problems.append(f"{topic}: publishers {sorted(got)}, expected {sorted(names)} in {NS}")
        for i in infos:
            if i.topic_type != T[topic][0]:
                problems.append(f"{topic}: {i.node_name} publishes {i.topic_type}")
    for n in ("slam_node", "sim_node", "evaluator"):
        if (n, NS) not in run.nodes:
            problems.append(f"node {NS}/{n} not in the graph ({sorted(run.nodes)}); first seen "
                            f"{run.node_seen.get(n, 'never')} s after sim_node started")
    assert not problems, fail_with(run, "\n".join(problems))


@known_issue("now and then (~1 full suite run in 10, under load) rclpy sees sim_node's and the "
             "evaluator's endpoints but not their nodes for seconds (publishers listed as "
             "_CREATED_BY_BARE_DDS_APP_): their ros_discovery_info sample reaches Fast DDS late")
def test_nodes_visible_within_2_s(run):
    late = {n: round(t, 2) for n, t in run.node_seen.items() if t > 2.0}
    never = sorted({"slam_node", "sim_node", "evaluator"} - set(run.node_seen))
    assert not late and not never, (f"seen by rclpy only this long (s) after sim_node started: "
                                     f"{late}; never seen: {never}")


@known_issue("when the evaluator finishes (end of the run) it closes its node and drops its "
             "participant, but rclpy (Fast DDS) keeps its /robot1/evaluation writer (≥ 30 s "
             "observed, until the participant lease expires), shown as a publisher of node _NODE_NAME_UNKNOWN_: the same "
             "ignored RustDDS disposes as in test_fastdds_sees_the_endpoints_of_exited_nodes_leave")
def test_no_ghost_publishers_after_the_evaluator_finishes(run):
    node = run.peer.node
    wait_until(lambda: ("evaluator", NS) not in node.get_node_names_and_namespaces(), 20,
               "the evaluator to finish after the run")
    wait_until(lambda: all(i.node_name != "_NODE_NAME_UNKNOWN_"
                           for t in run.graph_after
                           for i in node.get_publishers_info_by_topic(t)), 10,
               "no publisher without a node (the finished evaluator's writer)")


# --------------------------------------------------------------------------- sim_node
def test_odometry(run):
    msgs = run.msgs(f"{NS}/odom")
    assert len(msgs) == run.steps + 1, f"{len(msgs)} odometry messages, expected {run.steps + 1}"
    stamps = [stamp_ns(m.header.stamp) for m in msgs]
    assert stamps == [k * run.dt_ns for k in range(run.steps + 1)], "odom stamps are not k·dt"
    for m in msgs:
        assert (m.header.frame_id, m.child_frame_id) == ("odom", "base_link")
        q = m.pose.pose.orientation
        assert math.isclose(quat_norm((q.x, q.y, q.z, q.w)), 1.0, abs_tol=1e-9)
        for cov in (m.pose.covariance, m.twist.covariance):
            c = np.asarray(cov).reshape(6, 6)
            assert asymmetry(c) < 1e-12 and is_psd(c)
    moving = msgs[1:]
    assert all(np.asarray(m.pose.covariance).reshape(6, 6)[np.ix_(POSE_XY_YAW, POSE_XY_YAW)]
               .trace() > 0 for m in moving), "odom pose covariance not filled"
    assert all(m.twist.covariance[0] > 0 and m.twist.covariance[35] > 0 for m in moving), \
        "odom twist covariance not filled"
    v = run.scenario["simulation"]["controls"]["constant"]["v_mps"]
    mean_v = float(np.mean([m.twist.twist.linear.x for m in moving]))
    assert abs(mean_v - v) < 0.1, f"mean measured speed {mean_v}, commanded {v}"


def test_detections(run):
    msgs = run.msgs(DETECTIONS)
    sim = run.scenario["simulation"]
    expected_scans = round(sim["duration_s"] / sim["sensor"]["period_s"])
    assert len(msgs) == expected_scans, f"{len(msgs)} scans, expected {expected_scans}"
    n = 0
    for m in msgs:
        assert m.header.frame_id == "base_link"
        assert stamp_ns(m.header.stamp) % run.dt_ns == 0
        assert math.isclose(m.sensor_std_range, sim["sensor"]["noise_std"]["range_m"])
        assert math.isclose(m.sensor_std_yaw, sim["sensor"]["noise_std"]["bearing_rad"])
        assert math.isclose(m.max_sensor_distance, sim["sensor"]["max_range_m"])
        assert m.sensor_pose_on_robot.orientation.w == 1.0
        for d in m.sensed_data:
            assert d.id in run.truth_landmarks, f"unknown landmark id {d.id}"
            assert 0.0 <= d.range and -math.pi <= d.yaw <= math.pi
            n += 1
    assert n >= 20, f"only {n} detections in the whole run"


def test_ground_truth_pose(run):
    msgs = run.msgs(f"{NS}/ground_truth/pose")
    assert len(msgs) >= run.steps
    ip = run.scenario["simulation"]["initial_pose"]
    first = run.by_stamp(f"{NS}/ground_truth/pose").get(0)
    for m in msgs:
        assert m.header.frame_id == "map"
    if first is not None:
        p = first.pose
        q = p.orientation
        assert pose_error((p.position.x, p.position.y, yaw_of((q.x, q.y, q.z, q.w))),
                          (ip["x_m"], ip["y_m"], ip["theta_rad"]))[0] < 1e-9


def test_ground_truth_landmarks_late_subscriber(run):
    """A subscriber that joins after the run still gets the latched true landmarks."""
    from visualization_msgs.msg import Marker, MarkerArray

    late = run.peer.record(MarkerArray, f"{NS}/ground_truth/landmarks", qos_latched(1))
    wait_until(lambda: len(late) > 0, 15, "the latched ground_truth/landmarks",
               on_timeout=run.describe)
    m = late.last
    spheres = [k for k in m.markers if k.type == Marker.SPHERE_LIST]
    assert len(spheres) == 1 and spheres[0].ns == "ground_truth"
    pts = {(round(p.x, 6), round(p.y, 6)) for p in spheres[0].points}
    assert pts == {(round(x, 6), round(y, 6)) for x, y in run.truth_landmarks.values()}
    labels = [k for k in m.markers if k.type == Marker.TEXT_VIEW_FACING]
    assert len(labels) == len(run.truth_landmarks)
    assert len({(k.ns, k.id) for k in m.markers}) == len(m.markers), "duplicate (ns, id)"
    assert all(k.header.frame_id == "map" for k in m.markers)


def late_map(run):
    """Late transient-local subscriptions (depth 100) on slam/landmarks and slam/state, once."""
    from ekf_slam_msgs.msg import SlamState
    from visualization_msgs.msg import MarkerArray

    if not hasattr(run, "late_map"):
        markers = run.peer.record(MarkerArray, f"{NS}/slam/landmarks", qos_latched(100))
        state = run.peer.record(SlamState, f"{NS}/slam/state", qos_latched(100))
        wait_until(lambda: any(stamp_ns(m.header.stamp) == run.final_ns for m in state.msgs)
                   and any(stamp_ns(k.header.stamp) == run.final_ns
                           for m in markers.msgs for k in m.markers), 15,
                   "the latched final slam/landmarks and slam/state", on_timeout=run.describe)
        time.sleep(0.5)  # anything else the writers replay arrives within this
        run.late_map = (markers, state)
    return run.late_map


def test_slam_map_late_subscriber(run):
    """The latest map (slam/landmarks, slam/state) is latched for late subscribers too."""
    markers, state = late_map(run)
    final = [m for m in state.msgs if stamp_ns(m.header.stamp) == run.final_ns][-1]
    assert sorted(final.landmark_ids) == sorted(run.truth_landmarks)
    m = [m for m in markers.msgs if any(stamp_ns(k.header.stamp) == run.final_ns
                                        for k in m.markers)][-1]
    means = [k for k in m.markers if k.ns == "landmark_means"]
    assert means and len(means[0].points) == len(run.truth_landmarks)
    # The newest sample comes last, so a keep-last-1 subscriber (RViz) ends on the final map.
    assert stamp_ns(state.last.header.stamp) == run.final_ns


@known_issue("slam_node's latched slam/state and slam/landmarks (reliable, transient local, "
             "keep last 1) replay every sample of the last few seconds (7-12 in our runs) to a "
             "late subscriber, "
             "not only the last one: with 1000 landmarks that is megabytes per joining RViz")
def test_latched_map_replays_only_the_last_sample(run):
    """A subscriber that joins while the map is being published gets, of what was published
    before it joined, only the latest sample (keep last 1)."""
    problems = []
    for topic, rec in run.mid_late.items():
        before = [msg_stamp(m) / 1e9 for m in rec.msgs if 0 <= msg_stamp(m) <= run.mid_latest[topic]]
        if len(before) > 1:
            problems.append(f"{topic}: {len(before)} samples from before the subscription "
                            f"(stamps {before})")
    assert not problems, "\n".join(problems)


def test_clock(run):
    msgs = run.msgs("/clock")
    assert len(msgs) >= 2, fail_with(run, f"{len(msgs)} /clock messages")
    t = [stamp_ns(m.clock) for m in msgs]
    assert all(b >= a for a, b in zip(t, t[1:])), "/clock went backwards"
    assert t[-1] > t[0] and t[-1] <= run.final_ns
    assert t[-1] >= run.final_ns * 0.5, f"/clock stopped at {t[-1] / 1e9} s"


# --------------------------------------------------------------------------- TF
def tf_edges(run):
    edges = {}
    for m in run.msgs("/tf"):
        for ts in m.transforms:
            tr = Transform((ts.transform.translation.x, ts.transform.translation.y,
                            ts.transform.translation.z),
                           (ts.transform.rotation.x, ts.transform.rotation.y,
                            ts.transform.rotation.z, ts.transform.rotation.w))
            edges.setdefault((ts.header.frame_id, ts.child_frame_id), {})[
                stamp_ns(ts.header.stamp)] = tr
    return edges


def test_tf_tree_map_odom_base_link(run):
    edges = tf_edges(run)
    assert ("map", "odom") in edges, f"no map → odom on /tf (edges: {sorted(edges)})"
    assert ("odom", "base_link") in edges, f"no odom → base_link on /tf (edges: {sorted(edges)})"
    parents = {}
    for parent, child in edges:
        parents.setdefault(child, set()).add(parent)
    multi = {c: p for c, p in parents.items() if len(p) > 1}
    assert not multi, f"frames with more than one parent (not a tree): {multi}"
    assert all(not f.startswith("/") for e in edges for f in e), "frame ids with a leading /"
    # REP-105: map → odom ∘ odom → base_link is the SLAM estimate of map → base_link.
    poses = run.by_stamp(f"{NS}/slam/pose")
    mo, ob = edges[("map", "odom")], edges[("odom", "base_link")]
    common = sorted(set(mo) & set(ob) & set(poses))
    assert len(common) >= 10, (f"only {len(common)} stamps with map→odom, odom→base_link and "
                               f"slam/pose (map→odom stamps {sorted(mo)[:5]}…, "
                               f"odom→base_link {sorted(ob)[:5]}…)")
    worst = 0.0
    for s in common:
        composed = (mo[s] * ob[s]).xy_yaw()
        p = poses[s].pose.pose
        est = (p.position.x, p.position.y, yaw_of((p.orientation.x, p.orientation.y,
                                                  p.orientation.z, p.orientation.w)))
        d, a = pose_error(composed, est)
        worst = max(worst, d, a)
        assert tilt_of(mo[s].q) < 1e-9 and abs(mo[s].t[2]) < 1e-9
    assert worst < 1e-6, f"map→odom·odom→base_link differs from slam/pose by {worst}"
    # odom → base_link is the odometry pose.
    odom = run.by_stamp(f"{NS}/odom")
    for s, tr in ob.items():
        if s in odom:
            p = odom[s].pose.pose
            d, a = pose_error(tr.xy_yaw(), (p.position.x, p.position.y,
                                            yaw_of((p.orientation.x, p.orientation.y,
                                                    p.orientation.z, p.orientation.w))))
            assert d < 1e-9 and a < 1e-9, f"/tf odom→base_link ≠ odom pose at {s}"


# --------------------------------------------------------------------------- slam_node
def test_slam_pose_covariance_layout(run):
    msgs = run.msgs(f"{NS}/slam/pose")
    assert len(msgs) >= run.steps // 2, f"only {len(msgs)} slam/pose messages"
    grew = False
    for m in msgs:
        assert m.header.frame_id == "map"
        q = m.pose.pose.orientation
        assert math.isclose(quat_norm((q.x, q.y, q.z, q.w)), 1.0, abs_tol=1e-9)
        assert tilt_of((q.x, q.y, q.z, q.w)) < 1e-9 and m.pose.pose.position.z == 0.0
        full, p3 = pose_cov_blocks(m.pose.covariance)
        assert np.all(np.isfinite(full))
        assert asymmetry(full) < 1e-12, f"slam/pose covariance not symmetric:\n{full}"
        assert is_psd(full) and is_psd(p3), f"slam/pose covariance not PSD:\n{full}"
        cross = full[np.ix_(POSE_XY_YAW, POSE_Z_ROLL_PITCH)]
        assert np.all(cross == 0.0), f"x/y/θ correlated with z/roll/pitch:\n{full}"
        grew |= p3[0, 0] > 0 and p3[1, 1] > 0 and p3[2, 2] > 0
    assert grew, "the x/y/θ variances never became positive (block not at rows 0, 1, 5?)"
    stamps = [stamp_ns(m.header.stamp) for m in msgs]
    assert all(b >= a for a, b in zip(stamps, stamps[1:])), "slam/pose stamps went backwards"


def test_one_estimate_per_stamp(run):
    """Each stamp goes out once, carrying the scan's correction: tf2 listeners (RViz,
    tf2_ros.Buffer) drop a transform at a stamp they already hold (TF_REPEATED_DATA)."""
    poses = [stamp_ns(m.header.stamp) for m in run.msgs(f"{NS}/slam/pose")]
    mo = [stamp_ns(ts.header.stamp) for m in run.msgs("/tf") for ts in m.transforms
          if (ts.header.frame_id, ts.child_frame_id) == ("map", "odom")]
    dup_p = sorted({s / 1e9 for s in poses if poses.count(s) > 1})
    dup_t = sorted({s / 1e9 for s in mo if mo.count(s) > 1})
    assert not dup_p and not dup_t, (f"stamps published more than once: slam/pose {dup_p[:8]}…, "
                                     f"map → odom {dup_t[:8]}…")


def test_associations_per_scan(run):
    """slam/associations, decoded by rclpy with the interface package built from msgs/msg:
    one message per detections message, at its stamp, one entry per detection. Known IDs
    (lab yard): the map ID is the detection's ID, the first sighting initializes, the
    later ones update."""
    from ekf_slam_msgs.msg import Associations

    dets = run.by_stamp(DETECTIONS)
    msgs = run.msgs(f"{NS}/slam/associations")
    stamps = [stamp_ns(m.header.stamp) for m in msgs]
    assert stamps == sorted(set(stamps)), "one slam/associations per stamp, in order"
    assert set(stamps) == set(dets), (f"{len(stamps)} slam/associations for {len(dets)} "
                                      f"detection messages")
    seen = set()
    for m in msgs:
        assert m.header.frame_id == "map"
        d = dets[stamp_ns(m.header.stamp)].sensed_data
        assert len(m.outcomes) == len(m.landmark_ids) == len(m.reject_reasons) == len(d)
        assert sorted(m.confirmed_ids) == sorted(x.id for x, o in zip(d, m.outcomes)
                                                 if o == Associations.INITIALIZED)
        assert len(m.removed_ids) == 0
        for o, lid, why, x in zip(m.outcomes, m.landmark_ids, m.reject_reasons, d):
            assert o in (Associations.INITIALIZED, Associations.UPDATED), (o, why)
            assert lid == x.id and why == ""
            assert (o == Associations.INITIALIZED) == (x.id not in seen)
            seen.add(x.id)
    assert seen, "no detection was associated"


def test_slam_pose_near_truth(run):
    truth = run.by_stamp(f"{NS}/ground_truth/pose")
    poses = run.by_stamp(f"{NS}/slam/pose")
    common = sorted(set(truth) & set(poses))
    assert common, "no slam/pose stamp matches a ground_truth/pose stamp"
    worst = 0.0
    for s in common:
        a, b = poses[s].pose.pose, truth[s].pose
        d, h = pose_error((a.position.x, a.position.y, yaw_of((a.orientation.x, a.orientation.y,
                                                                a.orientation.z, a.orientation.w))),
                          (b.position.x, b.position.y, yaw_of((b.orientation.x, b.orientation.y,
                                                                b.orientation.z, b.orientation.w))))
        worst = max(worst, d)
        assert h < math.radians(20), f"heading error {math.degrees(h):.1f}° at {s / 1e9} s"
    assert worst < 1.0, f"position error up to {worst:.2f} m"


def test_slam_path_growth(run):
    msgs = run.msgs(f"{NS}/slam/path")
    assert len(msgs) >= 3, f"only {len(msgs)} slam/path messages"
    lengths = [len(m.poses) for m in msgs]
    assert all(b >= a for a, b in zip(lengths, lengths[1:])), f"path shrank: {lengths}"
    assert lengths[-1] > lengths[0]
    header_stamps = [stamp_ns(m.header.stamp) for m in msgs]
    assert all(b >= a for a, b in zip(header_stamps, header_stamps[1:]))
    poses = run.by_stamp(f"{NS}/slam/pose")
    for m in msgs:
        assert m.header.frame_id == "map"
        st = [stamp_ns(p.header.stamp) for p in m.poses]
        assert all(b > a for a, b in zip(st, st[1:])), "path stamps not increasing"
        assert all(p.header.frame_id == "map" for p in m.poses)
        if st:
            assert stamp_ns(m.header.stamp) == st[-1]
    last = msgs[-1]
    assert stamp_ns(last.header.stamp) == run.final_ns
    matched = 0
    for p in last.poses:
        s = stamp_ns(p.header.stamp)
        if s in poses:
            q = poses[s].pose.pose.position
            assert math.hypot(q.x - p.pose.position.x, q.y - p.pose.position.y) < 1e-9
            matched += 1
    assert matched >= len(last.poses) // 2


def test_slam_state_consistency(run):
    from ekf_slam_msgs.msg import SlamState

    msgs = run.msgs(f"{NS}/slam/state")
    assert len(msgs) >= 3
    poses = run.by_stamp(f"{NS}/slam/pose")
    compared = 0
    for m in msgs:
        L = len(m.landmark_ids)
        assert m.header.frame_id == "map"
        assert len(m.mean) == 3 + 2 * L, f"len(mean) = {len(m.mean)} with {L} landmarks"
        assert len(set(m.landmark_ids)) == L, "duplicate landmark IDs"
        assert set(m.landmark_ids) <= set(run.truth_landmarks), m.landmark_ids
        assert m.covariance_layout == (SlamState.COVARIANCE_FULL if L <= 50
                                       else SlamState.COVARIANCE_BLOCKS)
        p = slam_state_covariance(m.covariance_layout, m.covariance, L)
        assert np.all(np.isfinite(m.mean))
        assert asymmetry(p) < 1e-9 and is_psd(p), "SlamState covariance not symmetric PSD"
        s = stamp_ns(m.header.stamp)
        if s in poses:
            pm = poses[s].pose.pose
            pose = (pm.position.x, pm.position.y, yaw_of((pm.orientation.x, pm.orientation.y,
                                                          pm.orientation.z, pm.orientation.w)))
            d, a = pose_error(pose, tuple(m.mean[:3]))
            assert d < 1e-9 and a < 1e-9, "slam/state mean ≠ slam/pose at the same stamp"
            _, p3 = pose_cov_blocks(poses[s].pose.covariance)
            assert np.allclose(p3, p[:3, :3], rtol=1e-12, atol=1e-15), \
                "slam/state robot covariance ≠ slam/pose x/y/θ block"
            compared += 1
    assert compared >= 1, "no slam/state stamp matches a slam/pose stamp"
    final = msgs[-1]
    assert sorted(final.landmark_ids) == sorted(run.truth_landmarks), \
        f"final map has {sorted(final.landmark_ids)}"
    for l, lid in enumerate(final.landmark_ids):
        x, y = final.mean[3 + 2 * l], final.mean[4 + 2 * l]
        tx, ty = run.truth_landmarks[lid]
        assert math.hypot(x - tx, y - ty) < 1.0, f"landmark {lid} at ({x:.2f}, {y:.2f})"


def test_slam_landmark_markers(run):
    from visualization_msgs.msg import Marker

    msgs = run.msgs(f"{NS}/slam/landmarks")
    assert len(msgs) >= 3
    states = run.by_stamp(f"{NS}/slam/state")
    checked = 0
    for m in msgs:
        mk = [k for k in m.markers if k.action != Marker.DELETEALL]
        assert all(k.action == Marker.ADD for k in mk)
        assert all(k.header.frame_id == "map" for k in m.markers)
        by_ns = {}
        for k in mk:
            by_ns.setdefault(k.ns, []).append(k)
        if not mk:
            continue
        assert set(by_ns) == {"landmark_means", "landmark_ellipses", "landmark_labels"}, \
            f"marker namespaces {sorted(by_ns)}"
        (means,), (ell,) = by_ns["landmark_means"], by_ns["landmark_ellipses"]
        labels = by_ns["landmark_labels"]
        assert means.type == Marker.SPHERE_LIST and ell.type == Marker.LINE_LIST
        L = len(means.points)
        assert L > 0 and len(labels) == min(L, 100)
        assert all(k.type == Marker.TEXT_VIEW_FACING for k in labels)
        assert len(ell.points) % (2 * L) == 0 and len(ell.points) >= 16 * L
        assert len({k.id for k in labels}) == len(labels)
        assert means.scale.x > 0 and means.color.a > 0 and ell.scale.x > 0 and ell.color.a > 0
        s = stamp_ns(means.header.stamp)
        st = states.get(s)
        if st is not None:
            assert len(st.landmark_ids) == L
            assert sorted(k.text for k in labels) == sorted(str(i) for i in st.landmark_ids)
            for l in range(L):
                assert math.isclose(means.points[l].x, st.mean[3 + 2 * l], abs_tol=1e-9)
                assert math.isclose(means.points[l].y, st.mean[4 + 2 * l], abs_tol=1e-9)
            # Each ellipse is centred on its mean.
            per = len(ell.points) // L
            for l in range(L):
                pts = ell.points[l * per:(l + 1) * per]
                cx = float(np.mean([p.x for p in pts]))
                cy = float(np.mean([p.y for p in pts]))
                assert math.hypot(cx - means.points[l].x, cy - means.points[l].y) < 1e-6
            checked += 1
    assert checked >= 1, "no slam/landmarks stamp matches a slam/state stamp"
    final = [k for k in msgs[-1].markers if k.ns == "landmark_means"]
    assert final and len(final[0].points) == len(run.truth_landmarks)


# --------------------------------------------------------------------------- evaluator
def test_evaluation(run):
    msgs = run.msgs(f"{NS}/evaluation")
    assert len(msgs) >= 3
    truth = run.by_stamp(f"{NS}/ground_truth/pose")
    poses = run.by_stamp(f"{NS}/slam/pose")
    compared = 0
    for m in msgs:
        assert m.header.frame_id == "map"
        assert math.isfinite(m.position_error_m) and math.isfinite(m.heading_error_rad)
        assert math.isfinite(m.map_rms_m) or m.landmarks_mapped == 0
        s = stamp_ns(m.header.stamp)
        if not math.isfinite(m.pose_nees):
            # Undefined only while the pose covariance is singular (P0 = 0, first steps).
            p3 = pose_cov_blocks(poses[s].pose.covariance)[1] if s in poses else None
            assert p3 is not None and np.linalg.matrix_rank(p3, tol=1e-12) < 3, \
                f"pose_nees {m.pose_nees} at {s / 1e9} s with a regular covariance"
        assert m.landmarks_total == len(run.truth_landmarks)
        assert m.landmarks_mapped <= m.landmarks_total
        assert m.wrong_associations == 0
        assert -math.pi < m.heading_error_rad <= math.pi
        if s in truth and s in poses:
            a, b = poses[s].pose.pose.position, truth[s].pose.position
            assert math.isclose(m.position_error_m, math.hypot(a.x - b.x, a.y - b.y),
                                rel_tol=1e-6, abs_tol=1e-9)
            compared += 1
    assert compared >= 1
    assert msgs[-1].landmarks_mapped == len(run.truth_landmarks)
    assert math.isfinite(msgs[-1].map_rms_m) and msgs[-1].map_rms_m < 1.0


def test_rosout_from_both_nodes(run):
    names = {m.name for m in run.msgs("/rosout")}
    for n in ("slam_node", "sim_node"):
        assert any(x.split(".")[-1] == n for x in names), \
            fail_with(run, f"no /rosout message from {n} (loggers seen: {sorted(names)})")
    assert "robot1.slam_node" in names, f"slam_node's logger name: {sorted(names)}"


# --------------------------------------------------------------------------- Cyclone DDS
def test_cyclone_peer_receives_slam_pose(run):
    """A plain Cyclone DDS reader on rt/robot1/slam/pose gets the same poses as rclpy."""
    wait_until(lambda: len(run.cyc_pose) > 0, 10, "Cyclone samples on rt/robot1/slam/pose",
               on_timeout=run.describe)
    def key(stamp, pose, cov):
        p, q = pose.position, pose.orientation
        return (stamp.sec, stamp.nanosec, p.x, p.y, p.z, q.x, q.y, q.z, q.w, tuple(cov))

    rclpy_keys = {key(m.header.stamp, m.pose.pose, m.pose.covariance)
                  for m in run.msgs(f"{NS}/slam/pose")}
    samples = run.cyc_pose.samples
    assert len(samples) >= len(rclpy_keys) // 2, \
        f"Cyclone got {len(samples)} poses, rclpy {len(rclpy_keys)}"
    assert all(s.header.frame_id == "map" for s in samples)
    # Bit-identical to a pose rclpy received (same stamp, pose and all 36 covariance values).
    same = sum(key(s.header.stamp, s.pose.pose, s.pose.covariance) in rclpy_keys for s in samples)
    assert same >= len(samples) - 2, f"only {same} of {len(samples)} Cyclone samples equal rclpy's"
    assert any(s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec == run.final_ns
               for s in samples), "Cyclone did not get the final pose"


# --------------------------------------------------------------------------- shutdown
def test_sigint_ends_both_nodes_cleanly(run):
    """SIGINT (Ctrl-C, launch) ends each node with status 0, its nodes leave the ROS graph,
    and a Cyclone DDS peer sees its endpoints go at once."""
    node = run.peer.node
    for proc, names in ((run.sim, ("sim_node", "evaluator")), (run.slam, ("slam_node",))):
        code = proc.stop(timeout=10)
        assert code == 0, fail_with(run, f"{proc.name} exited with {code} after SIGINT")
        wait_until(lambda: not any((n, NS) in node.get_node_names_and_namespaces()
                                   for n in names), 15,
                   f"{names} to leave the ROS graph after SIGINT")
    wait_until(lambda: run.cyclone.matched_publications(run.cyc_pose) == 0, 10,
               "Cyclone to see slam_node's slam/pose writer leave")


@known_issue("rclpy (Fast DDS) keeps the DDS endpoints of an exited node for ~50 s (until the "
             "participant lease expires): the participant/endpoint disposes RustDDS sends at "
             "shutdown have no effect on Fast DDS (Cyclone DDS drops the endpoints at once), "
             "so `ros2 topic info` lists ghost publishers/subscribers and reliable writers keep serving them")
def test_fastdds_sees_the_endpoints_of_exited_nodes_leave(run):
    node = run.peer.node
    for p in (run.sim, run.slam):
        p.stop(timeout=10)
    wait_until(lambda: node.count_publishers(f"{NS}/odom") == 0
               and node.count_publishers(f"{NS}/slam/pose") == 0
               and node.count_subscribers(f"{NS}/odom") <= 1, 10,   # ≤ 1: our own recorder
               "Fast DDS to drop the exited nodes' publishers")
