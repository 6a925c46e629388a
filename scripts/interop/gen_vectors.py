#!/usr/bin/env python3
"""Writes the CDR conformance vectors tests/vectors/<case>.hex with rclpy's own serializer.

Run (after scripts/interop/setup.sh), from the repository root:

    unshare -n bash -c 'ip link set lo up; source .interop/env.sh; \
        .interop/venv/bin/python scripts/interop/gen_vectors.py'

Every case below is mirrored exactly by msgs/tests/conformance.rs, which checks that the
Rust types serialize to these bytes and deserialize from them. Values come from index
formulas that both files define identically (keep them in sync):

    f(i)   = (i - 10) / 7.0                 float64 fields
    g(i)   = f(i) rounded to float32        float32 fields
    n(i)   = 37 * i - 500                   int32 fields
    u(i)   = 1000003 * i                    uint32 fields
    b(i,k) = [(7 * i + 13 * j) % 256 for j in range(k)]   uint8[] fields
    time(i) = Time(sec=n(i), nanosec=12345 * i + 6789), duration(i) likewise
    point(i) / vector3(i) = (f(i), f(i+1), f(i+2)); quat(i) = (f(i), ..., f(i+3))
    pose(i) = Pose(point(i), quat(i+3)); color(i) = (g(i), ..., g(i+3))
    cov36(i) = [f(i + k) for k in range(36)]
    (the composite builders are the functions below, one per type)

Fast-CDR leaves some alignment padding bytes uninitialized, so the raw output is not
deterministic. The cases are therefore serialized in two child processes whose glibc malloc
fills fresh memory with 0x00 and 0xaa respectively (GLIBC_TUNABLES perturb, tcache off): the
bytes that differ are the uninitialized padding. The vector keeps the 0x00 run (padding
zeroed, as RustDDS writes it) and lists those offsets in its "# uninitialized:" line. A third,
unperturbed run must agree with it on every other byte.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "tests" / "vectors"
CHILD_ENV = "EKF_SLAM_GEN_VECTORS_CHILD"


# ----------------------------------------------------------------------------- formulas
def f(i):
    return (i - 10) / 7.0


def g(i):
    return f(i)  # rclpy rounds to float32 when serializing


def n(i):
    return 37 * i - 500


def u(i):
    return 1000003 * i


def b(i, k):
    return [(7 * i + 13 * j) % 256 for j in range(k)]


# The float64 per-detection arrays of UpdateDetails with their entries per detection: the
# j-th holds f(800 + 20 * j + k) for k < 3 * size (three detections).
UPDATE_DETAILS_FLOATS = [
    ("predicted", 2), ("innovation", 2), ("innovation_covariance", 4),
    ("measurement_noise", 4), ("detection_nis", 1), ("h_robot", 6), ("h_landmark", 4),
    ("gain_robot", 6), ("gain_landmark", 4), ("landmark_position", 2), ("g_robot", 6),
    ("g_measurement", 4), ("robot_covariance", 9), ("landmark_covariance", 4),
    ("landmark_robot_covariance", 6),
]


# ----------------------------------------------------------------------------- builders
def cases():
    from builtin_interfaces.msg import Duration, Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from ekf_slam_msgs.msg import Associations, EvaluationState, SlamState, UpdateDetails
    from ekf_slam_msgs.srv import LoadMap, SaveMap, SetPose
    from lifecycle_msgs.msg import State, Transition, TransitionDescription, TransitionEvent
    from lifecycle_msgs.srv import (ChangeState, GetAvailableStates, GetAvailableTransitions,
                                    GetState)
    from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ListParametersResult,
                                    Parameter, ParameterDescriptor, ParameterEvent,
                                    ParameterType, ParameterValue, SetParametersResult)
    from rcl_interfaces.srv import (DescribeParameters, GetParameters, GetParameterTypes,
                                    ListParameters, SetParameters, SetParametersAtomically)
    from geometry_msgs.msg import (Point, Pose, PoseStamped, PoseWithCovariance,
                                   PoseWithCovarianceStamped, Quaternion, Transform,
                                   TransformStamped, Twist, TwistWithCovariance, Vector3)
    from mrpt_msgs.msg import ObservationRangeBearing, SingleRangeBearingObservation
    from nav_msgs.msg import Odometry, Path as NavPath
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CompressedImage
    from std_msgs.msg import ColorRGBA, Header
    from std_srvs.srv import Trigger
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import Marker, MarkerArray, MeshFile, UVCoordinate

    def time(i):
        return Time(sec=n(i), nanosec=12345 * i + 6789)

    def duration(i):
        return Duration(sec=n(i), nanosec=12345 * i + 6789)

    def header(i, frame):
        return Header(stamp=time(i), frame_id=frame)

    def color(i):
        return ColorRGBA(r=g(i), g=g(i + 1), b=g(i + 2), a=g(i + 3))

    def point(i):
        return Point(x=f(i), y=f(i + 1), z=f(i + 2))

    def vector3(i):
        return Vector3(x=f(i), y=f(i + 1), z=f(i + 2))

    def quat(i):
        return Quaternion(x=f(i), y=f(i + 1), z=f(i + 2), w=f(i + 3))

    def pose(i):
        return Pose(position=point(i), orientation=quat(i + 3))

    def cov36(i):
        return [f(i + k) for k in range(36)]

    def pose_stamped(i, frame):
        return PoseStamped(header=header(i, frame), pose=pose(i + 1))

    def pose_cov(i):
        return PoseWithCovariance(pose=pose(i), covariance=cov36(i + 7))

    def twist(i):
        return Twist(linear=vector3(i), angular=vector3(i + 3))

    def twist_cov(i):
        return TwistWithCovariance(twist=twist(i), covariance=cov36(i + 6))

    def transform(i):
        return Transform(translation=vector3(i), rotation=quat(i + 3))

    def transform_stamped(i, frame, child):
        return TransformStamped(header=header(i, frame), child_frame_id=child,
                                transform=transform(i + 1))

    def image(i, fmt, k):
        return CompressedImage(header=header(i, "camera"), format=fmt, data=b(i, k))

    def uv(i):
        return UVCoordinate(u=g(i), v=g(i + 1))

    def marker(i):
        return Marker(
            header=header(i, "map"), ns="landmarks_ü", id=n(i + 1),
            type=Marker.TRIANGLE_LIST, action=Marker.DELETEALL, pose=pose(i + 2),
            scale=vector3(i + 9), color=color(i + 12), lifetime=duration(i + 16),
            frame_locked=True, points=[point(i + 20 + 3 * k) for k in range(3)],
            colors=[color(i + 30 + 4 * k) for k in range(3)],
            texture_resource="embedded://tex.png", texture=image(i + 45, "png", 6),
            uv_coordinates=[uv(i + 50 + 2 * k) for k in range(3)],
            text="Repère ① – ok", mesh_resource="package://ekf_slam/mesh.dae",
            mesh_file=MeshFile(filename="mesh.dae", data=b(i + 60, 7)),
            mesh_use_embedded_materials=True)

    def key_value(i):
        return KeyValue(key=f"key {n(i)}", value=f"value {n(i + 1)} ü")

    def diagnostic_status(i, level, k):
        return DiagnosticStatus(level=level, name=f"slam_node: part {n(i)}",
                                message="Σ NIS 3.5 > 2.1", hardware_id="",
                                values=[key_value(i + 1 + 2 * j) for j in range(k)])

    def single(i):
        return SingleRangeBearingObservation(range=f(i), yaw=f(i + 1), pitch=f(i + 2), id=n(i))

    return {
        "builtin_interfaces__Time": time(3),
        "builtin_interfaces__Duration": duration(4),
        "std_msgs__Header": header(5, "base_link"),
        "std_msgs__Header__empty_frame": header(6, ""),
        "std_msgs__Header__non_ascii": header(7, "carte_é_地図"),
        "std_msgs__ColorRGBA": color(8),
        "geometry_msgs__Point": point(9),
        "geometry_msgs__Vector3": vector3(10),
        "geometry_msgs__Quaternion": quat(11),
        "geometry_msgs__Quaternion__default": Quaternion(),
        "geometry_msgs__Pose": pose(12),
        "geometry_msgs__PoseStamped": pose_stamped(13, "map"),
        "geometry_msgs__PoseWithCovariance": pose_cov(14),
        "geometry_msgs__PoseWithCovarianceStamped":
            PoseWithCovarianceStamped(header=header(15, "odom"), pose=pose_cov(16)),
        "geometry_msgs__Twist": twist(17),
        "geometry_msgs__TwistWithCovariance": twist_cov(18),
        "geometry_msgs__Transform": transform(19),
        "geometry_msgs__TransformStamped": transform_stamped(20, "map", "base_link"),
        "nav_msgs__Odometry": Odometry(header=header(21, "odom"), child_frame_id="base_footprint",
                                       pose=pose_cov(22), twist=twist_cov(23)),
        "nav_msgs__Path": NavPath(header=header(24, "map"),
                                  poses=[pose_stamped(25 + 10 * k, "map") for k in range(3)]),
        "nav_msgs__Path__empty": NavPath(header=header(26, "map"), poses=[]),
        "sensor_msgs__CompressedImage": image(27, "png", 11),
        "visualization_msgs__UVCoordinate": uv(28),
        "visualization_msgs__MeshFile": MeshFile(filename="mesh.stl", data=b(30, 5)),
        "visualization_msgs__Marker": marker(31),
        "visualization_msgs__Marker__default": Marker(),
        "visualization_msgs__MarkerArray": MarkerArray(markers=[marker(100), Marker()]),
        "tf2_msgs__TFMessage": TFMessage(transforms=[transform_stamped(200, "map", "odom"),
                                                     transform_stamped(210, "odom", "base_link")]),
        "tf2_msgs__TFMessage__empty": TFMessage(transforms=[]),
        "rosgraph_msgs__Clock": Clock(clock=time(220)),
        "mrpt_msgs__SingleRangeBearingObservation": single(221),
        "mrpt_msgs__ObservationRangeBearing": ObservationRangeBearing(
            header=header(230, "base_link"), sensor_pose_on_robot=pose(231),
            min_sensor_distance=f(238), max_sensor_distance=f(239), sensor_std_range=f(240),
            sensor_std_yaw=f(241), sensor_std_pitch=f(242),
            sensed_data=[single(250 + 4 * k) for k in range(3)]),
        "ekf_slam_msgs__SlamState__full": SlamState(
            header=header(300, "map"), landmark_ids=[3, -17], mean=[f(310 + k) for k in range(7)],
            covariance_layout=SlamState.COVARIANCE_FULL,
            covariance=[f(320 + k) for k in range(49)]),
        "ekf_slam_msgs__SlamState__blocks": SlamState(
            header=header(400, "map"), landmark_ids=[5, 8, 13],
            mean=[f(410 + k) for k in range(9)], covariance_layout=SlamState.COVARIANCE_BLOCKS,
            covariance=[f(420 + k) for k in range(39)]),
        "ekf_slam_msgs__SlamState__default": SlamState(),
        "ekf_slam_msgs__EvaluationState": EvaluationState(
            header=header(500, "map"), position_error_m=f(501), heading_error_rad=f(502),
            map_rms_m=f(503), landmarks_mapped=u(504), landmarks_total=u(505),
            pose_nees=f(506), wrong_associations=u(507)),
        "ekf_slam_msgs__Associations": Associations(
            header=header(600, "map"), outcomes=[0, 1, 2, 3],
            landmark_ids=[n(601), n(602), n(603), -1],
            reject_reasons=["", "", "", "innovation_gate"],
            confirmed_ids=[n(610)], removed_ids=[n(611), n(612)],
            nis_dof=u(613), nis=f(614), innovation_log_det=f(615)),
        "ekf_slam_msgs__Associations__default": Associations(),
        "ekf_slam_msgs__UpdateDetails": UpdateDetails(
            header=header(700, "map"), jacobians="invariant+iterated 3", prior_pose=[f(701), f(702), f(703)], nis_dof=u(704),
            nis=f(705), prior_state_rows=[0, 1, 2, n(706), n(707)],
            prior_mean=[f(710 + k) for k in range(5)],
            prior_covariance=[f(720 + k) for k in range(25)],
            outcomes=[0, 1, 3], landmark_ids=[n(750), n(751), -1],
            reject_reasons=["", "", "outside_gate"],
            measured=[f(752 + k) for k in range(6)], state_indices=[n(758), n(759), -1],
            fused_rows=[3, 0, 0],
            **{name: [f(800 + 20 * j + k) for k in range(3 * size)]
               for j, (name, size) in enumerate(UPDATE_DETAILS_FLOATS)}),
        "ekf_slam_msgs__UpdateDetails__default": UpdateDetails(),
        "ekf_slam_msgs__SetPose_Request": SetPose.Request(
            pose=PoseWithCovarianceStamped(header=header(800, "map"), pose=pose_cov(801))),
        "ekf_slam_msgs__SaveMap_Request": SaveMap.Request(filename="/tmp/maps/yard ①.yaml"),
        "ekf_slam_msgs__SaveMap_Response": SaveMap.Response(success=True,
                                                            message="saved 12 landmarks"),
        "ekf_slam_msgs__LoadMap_Request": LoadMap.Request(),
        "ekf_slam_msgs__LoadMap_Response": LoadMap.Response(success=False,
                                                            message="cannot read x.yaml"),
        "ekf_slam_msgs__SetPose_Response": SetPose.Response(
            success=False, message="pose in frame `odom`, expected `map`"),
        "std_srvs__Trigger_Request": Trigger.Request(),
        "std_srvs__Trigger_Response": Trigger.Response(success=True, message="Repère ① – reset"),
        "std_srvs__Trigger_Response__failure": Trigger.Response(success=False, message=""),
        "lifecycle_msgs__State": State(id=State.PRIMARY_STATE_ACTIVE, label="active"),
        "lifecycle_msgs__Transition": Transition(id=Transition.TRANSITION_ON_CONFIGURE_SUCCESS,
                                                 label="transition_success ①"),
        "lifecycle_msgs__TransitionDescription": TransitionDescription(
            transition=Transition(id=Transition.TRANSITION_CONFIGURE, label="configure"),
            start_state=State(id=State.PRIMARY_STATE_UNCONFIGURED, label="unconfigured"),
            goal_state=State(id=State.TRANSITION_STATE_CONFIGURING, label="configuring")),
        "lifecycle_msgs__TransitionEvent": TransitionEvent(
            timestamp=2**63 + u(900),
            transition=Transition(id=Transition.TRANSITION_ACTIVE_SHUTDOWN, label="shutdown"),
            start_state=State(id=State.PRIMARY_STATE_ACTIVE, label="active"),
            goal_state=State(id=State.TRANSITION_STATE_SHUTTINGDOWN, label="shuttingdown")),
        "lifecycle_msgs__TransitionEvent__default": TransitionEvent(),
        "lifecycle_msgs__GetState_Request": GetState.Request(),
        "lifecycle_msgs__GetState_Response": GetState.Response(
            current_state=State(id=State.PRIMARY_STATE_INACTIVE, label="inactive")),
        "lifecycle_msgs__ChangeState_Request": ChangeState.Request(
            transition=Transition(id=Transition.TRANSITION_CREATE, label="activate")),
        "lifecycle_msgs__ChangeState_Response": ChangeState.Response(success=True),
        "lifecycle_msgs__GetAvailableStates_Request": GetAvailableStates.Request(),
        "lifecycle_msgs__GetAvailableStates_Response": GetAvailableStates.Response(
            available_states=[State(id=State.PRIMARY_STATE_UNCONFIGURED, label="unconfigured"),
                              State(id=State.TRANSITION_STATE_ERRORPROCESSING,
                                    label="errorprocessing"),
                              State(id=State.PRIMARY_STATE_FINALIZED, label="finalized")]),
        "lifecycle_msgs__GetAvailableTransitions_Request": GetAvailableTransitions.Request(),
        "lifecycle_msgs__GetAvailableTransitions_Response": GetAvailableTransitions.Response(
            available_transitions=[
                TransitionDescription(
                    transition=Transition(id=Transition.TRANSITION_CLEANUP, label="cleanup"),
                    start_state=State(id=State.PRIMARY_STATE_INACTIVE, label="inactive"),
                    goal_state=State(id=State.TRANSITION_STATE_CLEANINGUP, label="cleaningup")),
                TransitionDescription(
                    transition=Transition(id=Transition.TRANSITION_INACTIVE_SHUTDOWN,
                                          label="shutdown"),
                    start_state=State(id=State.PRIMARY_STATE_INACTIVE, label="inactive"),
                    goal_state=State(id=State.TRANSITION_STATE_SHUTTINGDOWN,
                                     label="shuttingdown"))]),
        "lifecycle_msgs__GetAvailableTransitions_Response__empty":
            GetAvailableTransitions.Response(available_transitions=[]),
        "rcl_interfaces__ParameterValue": ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, bool_value=True, integer_value=-(2**40) + n(1000),
            double_value=f(1001), string_value="σ ①", byte_array_value=[bytes([x]) for x in b(1002, 3)],
            bool_array_value=[True, False, True], integer_array_value=[n(1003), 2**62],
            double_array_value=[f(1004), f(1005)], string_array_value=["a", "", "bc"]),
        "rcl_interfaces__ParameterValue__default": ParameterValue(),
        "rcl_interfaces__Parameter": Parameter(
            name="motion_noise_std.v_mps",
            value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=f(1010))),
        "rcl_interfaces__ParameterDescriptor": ParameterDescriptor(
            name="mahalanobis_threshold", type=ParameterType.PARAMETER_DOUBLE,
            description="gate (> 0); can change at run time", additional_constraints="",
            read_only=False, dynamic_typing=False,
            floating_point_range=[FloatingPointRange(from_value=f(1020), to_value=1.7e308,
                                                     step=0.0)]),
        "rcl_interfaces__ParameterDescriptor__integer": ParameterDescriptor(
            name="odom_qos_depth", type=ParameterType.PARAMETER_INTEGER, description="depth",
            additional_constraints="≥ 1", read_only=True, dynamic_typing=True,
            integer_range=[IntegerRange(from_value=1, to_value=2**63 - 1, step=2**64 - 1)]),
        "rcl_interfaces__ParameterEvent": ParameterEvent(
            stamp=time(1030), node="/ns/slam_node",
            new_parameters=[Parameter(name="a", value=ParameterValue(
                type=ParameterType.PARAMETER_BOOL, bool_value=True))],
            changed_parameters=[
                Parameter(name="mahalanobis_threshold", value=ParameterValue(
                    type=ParameterType.PARAMETER_DOUBLE, double_value=f(1031))),
                Parameter(name="input_reliability", value=ParameterValue(
                    type=ParameterType.PARAMETER_STRING, string_value="reliable"))],
            deleted_parameters=[]),
        "rcl_interfaces__SetParametersResult": SetParametersResult(
            successful=False, reason="`input_reliability` is read-only at run time"),
        "rcl_interfaces__ListParametersResult": ListParametersResult(
            names=["a", "b.c"], prefixes=["b"]),
        "rcl_interfaces__ListParameters_Request": ListParameters.Request(
            prefixes=["motion_noise_std"], depth=ListParameters.Request.DEPTH_RECURSIVE),
        "rcl_interfaces__ListParameters_Response": ListParameters.Response(
            result=ListParametersResult(names=["use_sim_time", "b.c", "b.d.e"],
                                        prefixes=["b", "b.d"])),
        "rcl_interfaces__GetParameters_Request": GetParameters.Request(
            names=["mahalanobis_threshold", "no_such"]),
        "rcl_interfaces__GetParameters_Response": GetParameters.Response(values=[
            ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=n(1040)),
            ParameterValue()]),
        "rcl_interfaces__GetParameterTypes_Request": GetParameterTypes.Request(names=["x"]),
        "rcl_interfaces__GetParameterTypes_Response": GetParameterTypes.Response(
            types=[ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_NOT_SET,
                   ParameterType.PARAMETER_STRING_ARRAY]),
        "rcl_interfaces__DescribeParameters_Request": DescribeParameters.Request(
            names=["odom_qos_depth", "no_such"]),
        "rcl_interfaces__DescribeParameters_Response": DescribeParameters.Response(
            descriptors=[ParameterDescriptor(name="no_such")]),
        "rcl_interfaces__SetParameters_Request": SetParameters.Request(parameters=[
            Parameter(name="map_publish_rate_hz", value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=f(1050)))]),
        "rcl_interfaces__SetParameters_Response": SetParameters.Response(results=[
            SetParametersResult(successful=True, reason=""),
            SetParametersResult(successful=False, reason="no")]),
        "rcl_interfaces__SetParametersAtomically_Request": SetParametersAtomically.Request(
            parameters=[]),
        "rcl_interfaces__SetParametersAtomically_Response": SetParametersAtomically.Response(
            result=SetParametersResult(successful=True, reason="")),
        "diagnostic_msgs__KeyValue": key_value(700),
        "diagnostic_msgs__DiagnosticStatus": diagnostic_status(710, DiagnosticStatus.WARN, 3),
        "diagnostic_msgs__DiagnosticStatus__default": DiagnosticStatus(),
        "diagnostic_msgs__DiagnosticArray": DiagnosticArray(
            header=header(720, ""),
            status=[diagnostic_status(730, DiagnosticStatus.OK, 2),
                    diagnostic_status(740, DiagnosticStatus.ERROR, 0),
                    diagnostic_status(750, DiagnosticStatus.STALE, 1)]),
        "diagnostic_msgs__DiagnosticArray__empty": DiagnosticArray(header=header(760, "base"),
                                                                   status=[]),
    }


# ----------------------------------------------------------------------------- driver
def child():
    """Serializes every case; prints {case: [ros type, hex]} as JSON."""
    from rclpy.serialization import serialize_message
    out = {}
    for name, msg in cases().items():
        pkg, kind = type(msg).__module__.split(".")[:2]  # kind: msg, or srv for a service part
        out[name] = [f"{pkg}/{kind}/{type(msg).__name__}", serialize_message(msg).hex()]
    json.dump(out, sys.stdout)


def run_child(tunables):
    env = dict(os.environ, **{CHILD_ENV: "1"})
    if tunables:
        env["GLIBC_TUNABLES"] = tunables
    else:
        env.pop("GLIBC_TUNABLES", None)
    res = subprocess.run([sys.executable, __file__], env=env, check=True, capture_output=True,
                         text=True)
    return json.loads(res.stdout)


def main():
    zero = run_child("glibc.malloc.tcache_count=0:glibc.malloc.perturb=255")  # fresh memory 00
    fill = run_child("glibc.malloc.tcache_count=0:glibc.malloc.perturb=85")  # fresh memory aa
    plain = run_child(None)
    import rclpy
    version = getattr(rclpy, "__version__", None) or _dist_version("ros-rclpy")
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.hex"):
        old.unlink()
    for name, (ros_type, hz) in zero.items():
        a, c, p = bytes.fromhex(hz), bytes.fromhex(fill[name][1]), bytes.fromhex(plain[name][1])
        assert len(a) == len(c) == len(p), name
        uninit = [k for k in range(len(a)) if a[k] != c[k]]
        assert all(a[k] == 0 for k in uninit), name
        bad = [k for k in range(len(a)) if k not in uninit and a[k] != p[k]]
        assert not bad, f"{name}: unperturbed run differs at {bad}"
        lines = [f"# type: {ros_type}",
                 f"# serialized by rclpy {version} serialize_message (rmw_fastrtps_cpp), "
                 f"{len(a)} bytes",
                 "# uninitialized: " + " ".join(map(str, uninit))]
        lines += [a[k:k + 32].hex() for k in range(0, len(a), 32)]
        (OUT / f"{name}.hex").write_text("\n".join(lines) + "\n")
    print(f"wrote {len(zero)} vectors to {OUT}")


def _dist_version(dist):
    from importlib.metadata import version
    return version(dist)


if __name__ == "__main__":
    child() if os.environ.get(CHILD_ENV) else main()
