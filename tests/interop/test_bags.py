"""rosbag2 MCAP bags: ours read by other tools, and theirs read by us. No DDS.

Two independent implementations check our writer (crate `rosbag`, through the helper
binary `bag_interop`, see rosbag/examples/bag_interop.rs):

* PyPI `rosbags` (its own rosbag2 + MCAP reader and CDR decoder): `AnyReader` builds its
  types from the definitions stored in the bag and rejects a topic whose recorded
  REP-2011 hash does not match them; a Kilted typestore with our custom types registered
  from their .msg text decodes the same bytes;
* PyPI `mcap` + `mcap_ros2.decoder` (Foxglove's reader and ros2msg decoder).

Each decoded value must equal the value written (the JSON sidecar `bag_interop` writes).
The other direction: `rosbags` writes a bag with odometry and detections (plain, zstd
chunks, file and message compression) and `bag_interop dump` must read back the same
values.
"""
import dataclasses
import json
import math
import os
import subprocess
from pathlib import Path

import numpy
import pytest
import yaml

from conftest import BIN_DIR, REPO

BAG_INTEROP = BIN_DIR / "examples" / "bag_interop"
DEFINITIONS = REPO / "rosbag" / "definitions"
OWN_MSGS = REPO / "msgs" / "msg"

# Types of our bags that the rosbags Kilted typestore does not ship, with their .msg files.
CUSTOM_TYPES = {
    "mrpt_msgs/msg/ObservationRangeBearing": DEFINITIONS / "mrpt_msgs" / "ObservationRangeBearing.msg",
    "mrpt_msgs/msg/SingleRangeBearingObservation":
        DEFINITIONS / "mrpt_msgs" / "SingleRangeBearingObservation.msg",
    **{f"ekf_slam_msgs/msg/{p.stem}": p for p in sorted(OWN_MSGS.glob("*.msg"))},
}


def run_helper(*args):
    if not BAG_INTEROP.exists():
        pytest.fail(f"{BAG_INTEROP} does not exist: build it with "
                    f"`cargo build --release -p rosbag --example bag_interop` (run_suite.sh does)")
    res = subprocess.run([str(BAG_INTEROP), *map(str, args)], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0, f"bag_interop {' '.join(map(str, args))}: {res.stderr}"
    return res.stdout


def plain(value):
    """A decoded message as JSON-like data: dataclasses (rosbags) and __slots__ objects
    (mcap_ros2) become dicts in field order, numpy arrays and bytes become lists."""
    if dataclasses.is_dataclass(value):
        # rosbags: message fields have no default; constants and `__msgtype__` have one.
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING}
    if hasattr(value, "__slots__") and not isinstance(value, (str, bytes)):
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if hasattr(value, "tolist"):  # numpy array or scalar
        return value.tolist()
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def kilted_typestore():
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_KILTED)
    custom = {}
    for name, path in CUSTOM_TYPES.items():
        custom.update(get_types_from_msg(path.read_text(), name))
    store.register(custom)
    return store


@pytest.fixture(scope="module", params=["none", "zstd", "lz4"])
def our_bag(request, tmp_path_factory):
    """A bag of every topic type, written by our crate with the given chunk compression."""
    root = tmp_path_factory.mktemp(f"ours-{request.param}")
    bag, expected = root / "bag", root / "expected.json"
    run_helper("write-sample", bag, expected, request.param)
    doc = json.loads(expected.read_text())
    # Readers return log-time order; the sample writes its topics out of that order.
    doc["messages"].sort(key=lambda m: m["log_time_ns"])
    return bag, doc


def test_metadata_yaml_has_what_ros2_bag_play_reads(our_bag):
    """rosbag2_storage's YAML decoder (yaml.hpp, `convert<BagMetadata>::decode`) reads
    these keys for metadata version 9; a missing one makes `ros2 bag play` fail."""
    bag, expected = our_bag
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    for key in ("duration", "starting_time", "message_count", "topics_with_message_count",
                "relative_file_paths", "compression_format", "compression_mode", "files",
                "custom_data", "ros_distro"):
        assert key in info, key
    assert info["message_count"] == len(expected["messages"])
    times = [m["log_time_ns"] for m in expected["messages"]]
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(times)
    assert info["duration"]["nanoseconds"] == max(times) - min(times)
    for rel in info["relative_file_paths"]:
        assert (bag / rel).is_file()
    assert [f["path"] for f in info["files"]] == info["relative_file_paths"]
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == set(expected["topics"])
    for name, t in topics.items():
        meta = t["topic_metadata"]
        for key in ("name", "type", "serialization_format", "offered_qos_profiles",
                    "type_description_hash"):
            assert key in meta, (name, key)
        assert meta["type"] == expected["topics"][name]["type"]
        assert meta["serialization_format"] == "cdr"
        assert t["message_count"] == sum(m["topic"] == name for m in expected["messages"])
        for q in meta["offered_qos_profiles"]:  # version 9: a list, policies by name
            for key in ("history", "depth", "reliability", "durability", "deadline", "lifespan",
                        "liveliness", "liveliness_lease_duration",
                        "avoid_ros_namespace_conventions"):
                assert key in q, (name, key)


def test_same_metadata_keys_as_the_rosbags_writer(our_bag, tmp_path):
    """Another version-9 writer produces the same key layout."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_KILTED)
    theirs = tmp_path / "theirs"
    with Writer(theirs, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        w.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=store)
    ours = yaml.safe_load((our_bag[0] / "metadata.yaml").read_text())
    them = yaml.safe_load((theirs / "metadata.yaml").read_text())
    a, b = ours["rosbag2_bagfile_information"], them["rosbag2_bagfile_information"]
    assert set(a) == set(b)
    ta, tb = a["topics_with_message_count"][0], b["topics_with_message_count"][0]
    assert set(ta) == set(tb)
    assert set(ta["topic_metadata"]) == set(tb["topic_metadata"])
    assert set(a["files"][0]) == set(b["files"][0])


def test_rosbags_anyreader_reads_every_topic(our_bag):
    from rosbags.highlevel import AnyReader

    bag, expected = our_bag
    with AnyReader([bag]) as reader:  # types from the bag; hashes checked against them
        conns = {c.topic: c for c in reader.connections}
        assert set(conns) == set(expected["topics"])
        for name, c in conns.items():
            want = expected["topics"][name]
            assert c.msgtype == want["type"]
            assert c.digest.startswith("RIHS01_")
            qos = c.ext.offered_qos_profiles
            assert [(q.history.name.lower(), q.depth, q.reliability.name.lower(),
                     q.durability.name.lower()) for q in qos] == \
                [(q["history"], q["depth"], q["reliability"], q["durability"])
                 for q in want["qos"]]
        got = [(c.topic, t, plain(reader.deserialize(raw, c.msgtype)))
               for c, t, raw in reader.messages()]
    want = [(m["topic"], m["log_time_ns"], m["value"]) for m in expected["messages"]]
    assert got == want


def test_rosbags_kilted_typestore_decodes_and_hashes_alike(our_bag):
    """Decoding with rosbags' own Kilted definitions plus our custom .msg files gives the
    same values, and its REP-2011 hash of every type equals the one we recorded."""
    from rosbags.rosbag2 import Reader

    bag, expected = our_bag
    store = kilted_typestore()
    with Reader(bag) as reader:
        for c in reader.connections:
            assert store.hash_rihs01(c.msgtype) == c.digest, c.msgtype
        got = [(c.topic, t, plain(store.deserialize_cdr(raw, c.msgtype)))
               for c, t, raw in reader.messages()]
    assert sorted(got, key=lambda x: x[1]) == \
        [(m["topic"], m["log_time_ns"], m["value"]) for m in expected["messages"]]
    assert len(got) == len(expected["messages"]) > 0


def test_type_hashes_equal_rosidl(our_bag):
    """Our hashes against the `<Type>.json` rosidl generated for every type, including the
    interface packages setup.sh builds (tf2_msgs and mrpt_msgs mirrors, ekf_slam_msgs)."""
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    info = yaml.safe_load((our_bag[0] / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    checked = 0
    for t in info["topics_with_message_count"]:
        meta = t["topic_metadata"]
        pkg, _, name = meta["type"].split("/")
        found = [p / "share" / pkg / "msg" / f"{name}.json" for p in prefixes]
        found = [f for f in found if f.is_file()]
        assert found, f"no rosidl type description for {meta['type']} under {prefixes}"
        desc = json.loads(found[0].read_text())
        want = next(h["hash_string"] for h in desc["type_hashes"] if h["type_name"] == meta["type"])
        assert meta["type_description_hash"] == want, meta["type"]
        checked += 1
    assert checked == len(info["topics_with_message_count"])


def test_mcap_ros2_decoder_reads_every_topic(our_bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag, expected = our_bag
    [rel] = yaml.safe_load((bag / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]["relative_file_paths"]
    with open(bag / rel, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == "cdr"
            assert schema.encoding == "ros2msg"
            assert schema.name == expected["topics"][channel.topic]["type"]
            assert "offered_qos_profiles" in channel.metadata
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        got = [(ch.topic, msg.log_time, msg.publish_time, plain(decoded))
               for _, ch, msg, decoded in reader.iter_decoded_messages()]
        rosbag2 = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    assert got == [(m["topic"], m["log_time_ns"], m["publish_time_ns"], m["value"])
                   for m in expected["messages"]]
    # The bag metadata travels inside the .mcap too, as rosbag2_storage_mcap stores it.
    [record] = rosbag2
    inner = yaml.safe_load(record.metadata["serialized_metadata"])
    assert inner["message_count"] == len(expected["messages"])


# --------------------------------------------------------------------------- the other way
def odometry(store, k):
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=1_600_000_000 + k, nanosec=250_000_000)
    cov = numpy.array([0.001 * (i + k) for i in range(36)], dtype="float64")
    pose = t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](x=0.5 * k, y=-1.25, z=0.0),
        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.6, w=0.8))
    twist = t["geometry_msgs/msg/Twist"](
        linear=t["geometry_msgs/msg/Vector3"](x=1.0, y=0.0, z=0.0),
        angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=-0.125 * k))
    return t["nav_msgs/msg/Odometry"](
        header=t["std_msgs/msg/Header"](stamp=stamp, frame_id="odom"),
        child_frame_id="base_link",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov[::-1].copy()))


def detections(store, k):
    t = store.types
    obs = t["mrpt_msgs/msg/SingleRangeBearingObservation"]
    return t["mrpt_msgs/msg/ObservationRangeBearing"](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=1_600_000_000 + k, nanosec=260_000_000),
            frame_id="base_link"),
        sensor_pose_on_robot=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)),
        min_sensor_distance=0.0, max_sensor_distance=20.0,
        sensor_std_range=0.1, sensor_std_yaw=0.035, sensor_std_pitch=0.0,
        sensed_data=[obs(range=1.0 + i + k, yaw=0.1 * i - 0.2, pitch=0.0, id=i if i != 1 else -1)
                     for i in range(k % 3 + 1)])


@pytest.mark.parametrize("compression", ["none", "storage", "file", "message"])
def test_we_read_a_bag_rosbags_writes(tmp_path, compression):
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, \
        QosReliability, QosTime

    store = kilted_typestore()
    bag = tmp_path / "theirs"
    infinite = QosTime(9223372036, 854775807)
    qos = [Qos(QosHistory.KEEP_LAST, 50, QosReliability.RELIABLE, QosDurability.VOLATILE,
               infinite, infinite, QosLiveliness.AUTOMATIC, infinite, False)]
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    if compression != "none":
        writer.set_compression(CompressionMode[compression.upper()], CompressionFormat.ZSTD)
    expected = []
    with writer as w:
        odom = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=store,
                                offered_qos_profiles=qos)
        det = w.add_connection("/landmark_detections", "mrpt_msgs/msg/ObservationRangeBearing",
                               typestore=store)
        for k in range(5):
            t0 = 1_600_000_000_000_000_000 + k * 1_000_000_000
            for conn, msg, t in ((odom, odometry(store, k), t0), (det, detections(store, k), t0 + 5)):
                w.write(conn, t, store.serialize_cdr(msg, conn.msgtype))
                expected.append((conn.topic, t, plain(msg)))

    doc = json.loads(run_helper("dump", bag))
    assert doc["topics"]["/odom"]["type"] == "nav_msgs/msg/Odometry"
    assert doc["topics"]["/odom"]["qos"] == [
        {"history": "keep_last", "depth": 50, "reliability": "reliable", "durability": "volatile"}]
    assert doc["topics"]["/odom"]["message_count"] == 5
    assert doc["topics"]["/landmark_detections"]["type"] == "mrpt_msgs/msg/ObservationRangeBearing"
    assert doc["topics"]["/landmark_detections"]["type_description_hash"] == \
        store.hash_rihs01("mrpt_msgs/msg/ObservationRangeBearing")
    got = [(m["topic"], m["log_time_ns"], m["value"]) for m in doc["messages"]]
    assert got == expected


EKF_SLAM = BIN_DIR / "ekf-slam"


def test_run_bag_estimates_from_a_bag_rosbags_writes(tmp_path):
    """A robot run written by `rosbags` (no code of ours on the writing side): wheel
    odometry as exact poses driving straight at 0.5 m/s, and noise-free detections of two
    landmarks. `ekf-slam run --bag` (the slam node's defaults: pose-delta odometry, the
    detections' own σ) must apply every message and put the robot and both landmarks where
    they are."""
    if not EKF_SLAM.exists():
        pytest.skip(f"{EKF_SLAM} missing: `cargo build --release --bin ekf-slam` (run_suite.sh does)")
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = kilted_typestore()
    t = store.types
    landmarks = {0: (3.0, 1.0), 1: (4.0, -1.0)}
    bag = tmp_path / "robot"
    steps, dt, v = 20, 0.1, 0.5
    t0 = 1_600_000_000_000_000_000

    def header(ns, frame):
        stamp = t["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        return t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def pose(x, y):
        return t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))

    cov = numpy.zeros(36, dtype="float64")
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        odom = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=store)
        det = w.add_connection("/landmark_detections", "mrpt_msgs/msg/ObservationRangeBearing",
                               typestore=store)
        for k in range(steps + 1):
            ns = t0 + k * int(dt * 1e9)
            x = v * dt * k
            twist = t["geometry_msgs/msg/Twist"](
                linear=t["geometry_msgs/msg/Vector3"](x=v, y=0.0, z=0.0),
                angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0))
            msg = t["nav_msgs/msg/Odometry"](
                header=header(ns, "odom"), child_frame_id="base_link",
                pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose(x, 0.0), covariance=cov),
                twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov))
            w.write(odom, ns, store.serialize_cdr(msg, odom.msgtype))
            if k % 2 == 0:
                obs = t["mrpt_msgs/msg/SingleRangeBearingObservation"]
                sensed = [obs(range=math.hypot(lx - x, ly), yaw=math.atan2(ly, lx - x), pitch=0.0,
                              id=i) for i, (lx, ly) in landmarks.items()]
                msg = t["mrpt_msgs/msg/ObservationRangeBearing"](
                    header=header(ns, "base_link"), sensor_pose_on_robot=pose(0.0, 0.0),
                    min_sensor_distance=0.0, max_sensor_distance=20.0,
                    sensor_std_range=0.1, sensor_std_yaw=0.035, sensor_std_pitch=0.0,
                    sensed_data=sensed)
                w.write(det, ns + 1000, store.serialize_cdr(msg, det.msgtype))

    res = subprocess.run([str(EKF_SLAM), "run", "--json", "--bag", str(bag)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["odometry_applied"] == steps + 1
    assert out["detection_messages_applied"] == steps // 2 + 1
    assert out["dropped"] == 0 and out["pending_detections"] == 0
    assert out["pose"] == pytest.approx([v * dt * steps, 0.0, 0.0], abs=1e-9)
    got = {lm["id"]: (lm["x_m"], lm["y_m"]) for lm in out["landmarks"]}
    assert got.keys() == landmarks.keys()
    for i, xy in landmarks.items():
        assert got[i] == pytest.approx(xy, abs=1e-9)


def test_rosbags_reads_every_topic_of_an_exported_dataset_bag(tmp_path):
    """`ekf-slam export-bag` on the committed MR.CLAM excerpt: `rosbags`' AnyReader (types
    from the bag, hashes checked against them) decodes every message of every topic the
    replay node publishes; each message's log time is its stamp plus its place in the step
    (/clock +0, /odom +1, /landmark_detections +2, /tf +3 ns), and the counts are those of
    the metadata."""
    if not EKF_SLAM.exists():
        pytest.skip(f"{EKF_SLAM} missing: `cargo build --release --bin ekf-slam` (run_suite.sh does)")
    from rosbags.highlevel import AnyReader

    scenario = tmp_path / "excerpt.yaml"
    scenario.write_text(
        "name: excerpt\n"
        "description: the synthetic excerpt\n"
        "dataset: {format: mrclam, dir: tests/data/mrclam_excerpt, robot: 1,"
        " max_abs_bearing_rad: 0.45}\n"
        "filter:\n"
        "  motion_model: odometry\n"
        "  motion_noise_std: {v_mps: 0.02, omega_radps: 0.05}\n"
        "  observation_noise_std: {range_m: 0.03, bearing_rad: 0.004}\n"
        "  association: known\n")
    bag = tmp_path / "bag"
    res = subprocess.run([str(EKF_SLAM), "export-bag", str(scenario), "--out", str(bag)],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert res.returncode == 0, res.stderr
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in meta["topics_with_message_count"]}
    offset = {"/clock": 0, "/odom": 1, "/landmark_detections": 2, "/tf": 3}
    types = {"/clock": "rosgraph_msgs/msg/Clock", "/odom": "nav_msgs/msg/Odometry",
             "/landmark_detections": "mrpt_msgs/msg/ObservationRangeBearing",
             "/tf": "tf2_msgs/msg/TFMessage"}
    assert set(counts) == set(types)
    seen = {name: 0 for name in types}
    with AnyReader([bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert set(conns) == set(types)
        for name, c in conns.items():
            assert c.msgtype == types[name]
            assert c.digest.startswith("RIHS01_")
        reliability = {c.topic: c.ext.offered_qos_profiles[0].reliability.name.lower()
                       for c in conns.values()}
        assert reliability == {"/clock": "best_effort", "/odom": "reliable",
                               "/landmark_detections": "reliable", "/tf": "reliable"}
        last = 0
        for c, t, raw in reader.messages():
            msg = reader.deserialize(raw, c.msgtype)
            if c.topic == "/clock":
                stamp = msg.clock
            elif c.topic == "/tf":
                assert len(msg.transforms) == 1
                tf = msg.transforms[0]
                assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "base_link")
                stamp = tf.header.stamp
            else:
                stamp = msg.header.stamp
            if c.topic == "/landmark_detections":
                assert msg.sensed_data and all(abs(o.yaw) <= 0.45 for o in msg.sensed_data)
                assert msg.sensor_std_range == 0.03 and msg.sensor_std_yaw == 0.004
            if c.topic == "/odom":
                assert math.isfinite(msg.pose.pose.position.x)
            assert t == stamp.sec * 1_000_000_000 + stamp.nanosec + offset[c.topic]
            assert t > last
            last = t
            seen[c.topic] += 1
    assert seen == counts
    assert counts["/clock"] == counts["/odom"] == counts["/tf"] + 1
    assert counts["/landmark_detections"] > 100
