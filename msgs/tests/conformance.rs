//! Byte-for-byte conformance of the message types with rclpy's serializer.
//!
//! Each case builds the same value as `scripts/interop/gen_vectors.py` (same names, same
//! index formulas, documented there and below) and checks, against the vector
//! `tests/vectors/<case>.hex` that rclpy's `serialize_message` produced:
//! - the ROS type name in the vector's `# type:` line is `T::ros_type_name()`;
//! - `to_cdr(value)` (ros2-client's CDR adapter + encapsulation header) equals the vector;
//! - `from_cdr(vector)` gives the value back.
//!
//! Formulas: f(i) = (i - 10) / 7 (float64), g(i) = f(i) as f32, n(i) = 37 i - 500 (int32),
//! u(i) = 1000003 i (uint32), b(i, k) = [(7 i + 13 j) mod 256 for j < k] (uint8[]).

use std::{fmt::Debug, fs, path::PathBuf};

use msgs::{
    builtin_interfaces::{Duration, Time},
    diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue},
    ekf_slam_msgs::{
        Associations, EvaluationState, LoadMapRequest, LoadMapResponse, SaveMapRequest,
        SaveMapResponse, SetPoseRequest, SetPoseResponse, SlamState, UpdateDetails,
    },
    from_cdr,
    geometry_msgs::{
        Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion,
        Transform, TransformStamped, Twist, TwistWithCovariance, Vector3,
    },
    lifecycle_msgs::{
        ChangeStateRequest, ChangeStateResponse, GetAvailableStatesRequest,
        GetAvailableStatesResponse, GetAvailableTransitionsRequest,
        GetAvailableTransitionsResponse, GetStateRequest, GetStateResponse, State, Transition,
        TransitionDescription, TransitionEvent,
    },
    mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation},
    nav_msgs::{Odometry, Path},
    rcl_interfaces::{
        parameter_type as PT, DescribeParametersRequest, DescribeParametersResponse,
        FloatingPointRange, GetParameterTypesRequest, GetParameterTypesResponse,
        GetParametersRequest, GetParametersResponse, IntegerRange, ListParametersRequest,
        ListParametersResponse, ListParametersResult, Parameter, ParameterDescriptor,
        ParameterEvent, ParameterValue, SetParametersAtomicallyRequest,
        SetParametersAtomicallyResponse, SetParametersRequest, SetParametersResponse,
        SetParametersResult,
    },
    rosgraph_msgs::Clock,
    sensor_msgs::CompressedImage,
    std_msgs::{ColorRGBA, Header},
    std_srvs::{TriggerRequest, TriggerResponse},
    tf2_msgs::TFMessage,
    to_cdr,
    visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate},
    RosMessage,
};
use serde::{de::DeserializeOwned, Serialize};

// ------------------------------------------------------------------------------ formulas
fn f(i: i32) -> f64 {
    (f64::from(i) - 10.0) / 7.0
}
fn g(i: i32) -> f32 {
    f(i) as f32
}
fn n(i: i32) -> i32 {
    37 * i - 500
}
fn u(i: u32) -> u32 {
    1_000_003 * i
}
fn b(i: u32, k: u32) -> Vec<u8> {
    (0..k).map(|j| ((7 * i + 13 * j) % 256) as u8).collect()
}

// ------------------------------------------------------------------------------ builders
/// `UPDATE_DETAILS_FLOATS` of gen_vectors.py: the j-th float64 per-detection array of
/// `UpdateDetails` holds `f(800 + 20 j + k)` for `k < 3 size` (three detections).
fn update_details() -> UpdateDetails {
    let arr = |j: i32, size: i32| {
        (0..3 * size)
            .map(|k| f(800 + 20 * j + k))
            .collect::<Vec<_>>()
    };
    UpdateDetails {
        header: header(700, "map"),
        jacobians: "invariant+iterated 3".into(),
        prior_pose: [f(701), f(702), f(703)],
        nis_dof: u(704),
        nis: f(705),
        prior_state_rows: vec![0, 1, 2, n(706), n(707)],
        prior_mean: (0..5).map(|k| f(710 + k)).collect(),
        prior_covariance: (0..25).map(|k| f(720 + k)).collect(),
        outcomes: vec![0, 1, 3],
        landmark_ids: vec![n(750), n(751), -1],
        reject_reasons: vec![String::new(), String::new(), "outside_gate".into()],
        measured: (0..6).map(|k| f(752 + k)).collect(),
        state_indices: vec![n(758), n(759), -1],
        fused_rows: vec![3, 0, 0],
        predicted: arr(0, 2),
        innovation: arr(1, 2),
        innovation_covariance: arr(2, 4),
        measurement_noise: arr(3, 4),
        detection_nis: arr(4, 1),
        h_robot: arr(5, 6),
        h_landmark: arr(6, 4),
        gain_robot: arr(7, 6),
        gain_landmark: arr(8, 4),
        landmark_position: arr(9, 2),
        g_robot: arr(10, 6),
        g_measurement: arr(11, 4),
        robot_covariance: arr(12, 9),
        landmark_covariance: arr(13, 4),
        landmark_robot_covariance: arr(14, 6),
    }
}

fn time(i: i32) -> Time {
    Time {
        sec: n(i),
        nanosec: (12345 * i + 6789) as u32,
    }
}
fn duration(i: i32) -> Duration {
    Duration {
        sec: n(i),
        nanosec: (12345 * i + 6789) as u32,
    }
}
fn header(i: i32, frame: &str) -> Header {
    Header::new(time(i), frame)
}
fn color(i: i32) -> ColorRGBA {
    ColorRGBA::new(g(i), g(i + 1), g(i + 2), g(i + 3))
}
fn point(i: i32) -> Point {
    Point::new(f(i), f(i + 1), f(i + 2))
}
fn vector3(i: i32) -> Vector3 {
    Vector3::new(f(i), f(i + 1), f(i + 2))
}
fn quat(i: i32) -> Quaternion {
    Quaternion {
        x: f(i),
        y: f(i + 1),
        z: f(i + 2),
        w: f(i + 3),
    }
}
fn pose(i: i32) -> Pose {
    Pose {
        position: point(i),
        orientation: quat(i + 3),
    }
}
fn cov36(i: i32) -> [f64; 36] {
    std::array::from_fn(|k| f(i + k as i32))
}
fn pose_stamped(i: i32, frame: &str) -> PoseStamped {
    PoseStamped {
        header: header(i, frame),
        pose: pose(i + 1),
    }
}
fn pose_cov(i: i32) -> PoseWithCovariance {
    PoseWithCovariance {
        pose: pose(i),
        covariance: cov36(i + 7),
    }
}
fn twist(i: i32) -> Twist {
    Twist {
        linear: vector3(i),
        angular: vector3(i + 3),
    }
}
fn twist_cov(i: i32) -> TwistWithCovariance {
    TwistWithCovariance {
        twist: twist(i),
        covariance: cov36(i + 6),
    }
}
fn transform(i: i32) -> Transform {
    Transform {
        translation: vector3(i),
        rotation: quat(i + 3),
    }
}
fn transform_stamped(i: i32, frame: &str, child: &str) -> TransformStamped {
    TransformStamped {
        header: header(i, frame),
        child_frame_id: child.into(),
        transform: transform(i + 1),
    }
}
fn image(i: i32, format: &str, k: u32) -> CompressedImage {
    CompressedImage {
        header: header(i, "camera"),
        format: format.into(),
        data: b(i as u32, k),
    }
}
fn uv(i: i32) -> UVCoordinate {
    UVCoordinate {
        u: g(i),
        v: g(i + 1),
    }
}
fn marker(i: i32) -> Marker {
    Marker {
        header: header(i, "map"),
        ns: "landmarks_ü".into(),
        id: n(i + 1),
        type_: Marker::TRIANGLE_LIST,
        action: Marker::DELETEALL,
        pose: pose(i + 2),
        scale: vector3(i + 9),
        color: color(i + 12),
        lifetime: duration(i + 16),
        frame_locked: true,
        points: (0..3).map(|k| point(i + 20 + 3 * k)).collect(),
        colors: (0..3).map(|k| color(i + 30 + 4 * k)).collect(),
        texture_resource: "embedded://tex.png".into(),
        texture: image(i + 45, "png", 6),
        uv_coordinates: (0..3).map(|k| uv(i + 50 + 2 * k)).collect(),
        text: "Repère ① – ok".into(),
        mesh_resource: "package://ekf_slam/mesh.dae".into(),
        mesh_file: MeshFile {
            filename: "mesh.dae".into(),
            data: b((i + 60) as u32, 7),
        },
        mesh_use_embedded_materials: true,
    }
}
fn key_value(i: i32) -> KeyValue {
    KeyValue::new(format!("key {}", n(i)), format!("value {} ü", n(i + 1)))
}
fn diagnostic_status(i: i32, level: u8, k: i32) -> DiagnosticStatus {
    DiagnosticStatus {
        level,
        name: format!("slam_node: part {}", n(i)),
        message: "Σ NIS 3.5 > 2.1".into(),
        hardware_id: String::new(),
        values: (0..k).map(|j| key_value(i + 1 + 2 * j)).collect(),
    }
}
fn single(i: i32) -> SingleRangeBearingObservation {
    SingleRangeBearingObservation {
        range: f(i),
        yaw: f(i + 1),
        pitch: f(i + 2),
        id: n(i),
    }
}

// ------------------------------------------------------------------------------ check
fn vectors_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/vectors")
}

/// A vector file: its `# type:` line, its bytes, and the indices its `# uninitialized:`
/// line lists (bytes rclpy left unwritten, e.g. the padding of a payload to 4 bytes).
struct Vector {
    ros_type: String,
    bytes: Vec<u8>,
    uninitialized: Vec<usize>,
}

/// Reads a vector file.
fn read_vector(case: &str) -> Vector {
    let path = vectors_dir().join(format!("{case}.hex"));
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let ros_type = text
        .lines()
        .find_map(|l| l.strip_prefix("# type: "))
        .unwrap_or_else(|| panic!("{case}: no '# type:' line"))
        .to_string();
    let uninitialized = text
        .lines()
        .find_map(|l| l.strip_prefix("# uninitialized:"))
        .map(|l| l.split_whitespace().map(|k| k.parse().unwrap()).collect())
        .unwrap_or_default();
    let hex: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<String>();
    let hex: Vec<u8> = hex.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let bytes = hex
        .chunks(2)
        .map(|p| u8::from_str_radix(std::str::from_utf8(p).unwrap(), 16).unwrap())
        .collect();
    Vector {
        ros_type,
        bytes,
        uninitialized,
    }
}

fn strings(s: &[&str]) -> Vec<String> {
    s.iter().map(|s| s.to_string()).collect()
}
fn double_value(d: f64) -> ParameterValue {
    ParameterValue {
        r#type: PT::DOUBLE,
        double_value: d,
        ..Default::default()
    }
}
fn parameter(name: &str, value: ParameterValue) -> Parameter {
    Parameter {
        name: name.into(),
        value,
    }
}
fn parameter_event() -> ParameterEvent {
    ParameterEvent {
        stamp: time(1030),
        node: "/ns/slam_node".into(),
        new_parameters: vec![parameter(
            "a",
            ParameterValue {
                r#type: PT::BOOL,
                bool_value: true,
                ..Default::default()
            },
        )],
        changed_parameters: vec![
            parameter("mahalanobis_threshold", double_value(f(1031))),
            parameter(
                "input_reliability",
                ParameterValue {
                    r#type: PT::STRING,
                    string_value: "reliable".into(),
                    ..Default::default()
                },
            ),
        ],
        deleted_parameters: vec![],
    }
}

fn check<T>(case: &str, value: &T)
where
    T: RosMessage + Serialize + DeserializeOwned + PartialEq + Debug,
{
    let v = read_vector(case);
    assert_eq!(T::ros_type_name(), v.ros_type, "{case}: type name");
    let ours = to_cdr(value).expect("serialize");
    // rclpy pads some payloads with unwritten bytes at the end; ros2-client does not (the
    // RTPS submessage is padded anyway). A multiple of 4 is one reason; the other is
    // Fast-CDR's size estimate, which reserves 4 bytes of alignment for each empty sequence
    // of 8-byte elements (rcl_interfaces' ParameterValue has two) and hands back the whole
    // estimate. Only such a tail, never written, may be missing from ours.
    let mut expected = v.bytes.clone();
    let tail = ours.len()..expected.len();
    if tail.clone().all(|k| v.uninitialized.contains(&k)) {
        expected.truncate(ours.len());
    }
    if let Some(k) = (0..ours.len().max(expected.len())).find(|&k| ours.get(k) != expected.get(k)) {
        panic!(
            "{case}: first difference at byte {k} (ours {} bytes, rclpy {} bytes)\n ours: {:02x?}\nrclpy: {:02x?}",
            ours.len(),
            expected.len(),
            &ours[k.saturating_sub(8)..(k + 8).min(ours.len())],
            &expected[k.saturating_sub(8)..(k + 8).min(expected.len())],
        );
    }
    let back: T = from_cdr(&expected).expect("deserialize");
    assert_eq!(&back, value, "{case}: deserialized value");
}

/// One `#[test]` per case, named like its vector file, plus the list of all case names.
macro_rules! cases {
    ($($case:ident => $value:expr;)*) => {
        $(
            #[test]
            #[allow(non_snake_case)]
            fn $case() {
                check(stringify!($case), &$value);
            }
        )*
        const CASES: &[&str] = &[$(stringify!($case)),*];
    };
}

cases! {
    builtin_interfaces__Time => time(3);
    builtin_interfaces__Duration => duration(4);
    std_msgs__Header => header(5, "base_link");
    std_msgs__Header__empty_frame => header(6, "");
    std_msgs__Header__non_ascii => header(7, "carte_é_地図");
    std_msgs__ColorRGBA => color(8);
    geometry_msgs__Point => point(9);
    geometry_msgs__Vector3 => vector3(10);
    geometry_msgs__Quaternion => quat(11);
    geometry_msgs__Quaternion__default => Quaternion::default();
    geometry_msgs__Pose => pose(12);
    geometry_msgs__PoseStamped => pose_stamped(13, "map");
    geometry_msgs__PoseWithCovariance => pose_cov(14);
    geometry_msgs__PoseWithCovarianceStamped =>
        PoseWithCovarianceStamped { header: header(15, "odom"), pose: pose_cov(16) };
    geometry_msgs__Twist => twist(17);
    geometry_msgs__TwistWithCovariance => twist_cov(18);
    geometry_msgs__Transform => transform(19);
    geometry_msgs__TransformStamped => transform_stamped(20, "map", "base_link");
    nav_msgs__Odometry => Odometry {
        header: header(21, "odom"),
        child_frame_id: "base_footprint".into(),
        pose: pose_cov(22),
        twist: twist_cov(23),
    };
    nav_msgs__Path => Path {
        header: header(24, "map"),
        poses: (0..3).map(|k| pose_stamped(25 + 10 * k, "map")).collect(),
    };
    nav_msgs__Path__empty => Path { header: header(26, "map"), poses: vec![] };
    sensor_msgs__CompressedImage => image(27, "png", 11);
    visualization_msgs__UVCoordinate => uv(28);
    visualization_msgs__MeshFile => MeshFile { filename: "mesh.stl".into(), data: b(30, 5) };
    visualization_msgs__Marker => marker(31);
    visualization_msgs__Marker__default => Marker::default();
    visualization_msgs__MarkerArray => MarkerArray { markers: vec![marker(100), Marker::default()] };
    tf2_msgs__TFMessage => TFMessage {
        transforms: vec![
            transform_stamped(200, "map", "odom"),
            transform_stamped(210, "odom", "base_link"),
        ],
    };
    tf2_msgs__TFMessage__empty => TFMessage { transforms: vec![] };
    rosgraph_msgs__Clock => Clock { clock: time(220) };
    mrpt_msgs__SingleRangeBearingObservation => single(221);
    mrpt_msgs__ObservationRangeBearing => ObservationRangeBearing {
        header: header(230, "base_link"),
        sensor_pose_on_robot: pose(231),
        min_sensor_distance: f(238),
        max_sensor_distance: f(239),
        sensor_std_range: f(240),
        sensor_std_yaw: f(241),
        sensor_std_pitch: f(242),
        sensed_data: (0..3).map(|k| single(250 + 4 * k)).collect(),
    };
    ekf_slam_msgs__SlamState__full => SlamState {
        header: header(300, "map"),
        landmark_ids: vec![3, -17],
        mean: (0..7).map(|k| f(310 + k)).collect(),
        covariance_layout: SlamState::COVARIANCE_FULL,
        covariance: (0..49).map(|k| f(320 + k)).collect(),
    };
    ekf_slam_msgs__SlamState__blocks => SlamState {
        header: header(400, "map"),
        landmark_ids: vec![5, 8, 13],
        mean: (0..9).map(|k| f(410 + k)).collect(),
        covariance_layout: SlamState::COVARIANCE_BLOCKS,
        covariance: (0..39).map(|k| f(420 + k)).collect(),
    };
    ekf_slam_msgs__SlamState__default => SlamState::default();
    ekf_slam_msgs__EvaluationState => EvaluationState {
        header: header(500, "map"),
        position_error_m: f(501),
        heading_error_rad: f(502),
        map_rms_m: f(503),
        landmarks_mapped: u(504),
        landmarks_total: u(505),
        pose_nees: f(506),
        wrong_associations: u(507),
    };
    ekf_slam_msgs__Associations => Associations {
        header: header(600, "map"),
        outcomes: vec![0, 1, 2, 3],
        landmark_ids: vec![n(601), n(602), n(603), -1],
        reject_reasons: vec![String::new(), String::new(), String::new(), "innovation_gate".into()],
        confirmed_ids: vec![n(610)],
        removed_ids: vec![n(611), n(612)],
        nis_dof: u(613),
        nis: f(614),
        innovation_log_det: f(615),
    };
    ekf_slam_msgs__Associations__default => Associations::default();
    ekf_slam_msgs__UpdateDetails => update_details();
    ekf_slam_msgs__UpdateDetails__default => UpdateDetails::default();
    ekf_slam_msgs__SetPose_Request => SetPoseRequest {
        pose: PoseWithCovarianceStamped {
            header: header(800, "map"),
            pose: pose_cov(801),
        },
    };
    ekf_slam_msgs__SaveMap_Request => SaveMapRequest {
        filename: "/tmp/maps/yard ①.yaml".into(),
    };
    ekf_slam_msgs__SaveMap_Response => SaveMapResponse {
        success: true,
        message: "saved 12 landmarks".into(),
    };
    ekf_slam_msgs__LoadMap_Request => LoadMapRequest::default();
    ekf_slam_msgs__LoadMap_Response => LoadMapResponse {
        success: false,
        message: "cannot read x.yaml".into(),
    };
    ekf_slam_msgs__SetPose_Response => SetPoseResponse {
        success: false,
        message: "pose in frame `odom`, expected `map`".into(),
    };
    std_srvs__Trigger_Request => TriggerRequest::default();
    std_srvs__Trigger_Response => TriggerResponse {
        success: true,
        message: "Repère ① – reset".into(),
    };
    std_srvs__Trigger_Response__failure => TriggerResponse::default();
    lifecycle_msgs__State => State::new(State::PRIMARY_STATE_ACTIVE, "active");
    lifecycle_msgs__Transition => Transition::new(
        Transition::TRANSITION_ON_CONFIGURE_SUCCESS,
        "transition_success ①",
    );
    lifecycle_msgs__TransitionDescription => TransitionDescription {
        transition: Transition::new(Transition::TRANSITION_CONFIGURE, "configure"),
        start_state: State::new(State::PRIMARY_STATE_UNCONFIGURED, "unconfigured"),
        goal_state: State::new(State::TRANSITION_STATE_CONFIGURING, "configuring"),
    };
    lifecycle_msgs__TransitionEvent => TransitionEvent {
        timestamp: (1u64 << 63) + u64::from(u(900)),
        transition: Transition::new(Transition::TRANSITION_ACTIVE_SHUTDOWN, "shutdown"),
        start_state: State::new(State::PRIMARY_STATE_ACTIVE, "active"),
        goal_state: State::new(State::TRANSITION_STATE_SHUTTINGDOWN, "shuttingdown"),
    };
    lifecycle_msgs__TransitionEvent__default => TransitionEvent::default();
    lifecycle_msgs__GetState_Request => GetStateRequest::default();
    lifecycle_msgs__GetState_Response => GetStateResponse {
        current_state: State::new(State::PRIMARY_STATE_INACTIVE, "inactive"),
    };
    lifecycle_msgs__ChangeState_Request => ChangeStateRequest {
        transition: Transition::new(Transition::TRANSITION_CREATE, "activate"),
    };
    lifecycle_msgs__ChangeState_Response => ChangeStateResponse { success: true };
    lifecycle_msgs__GetAvailableStates_Request => GetAvailableStatesRequest::default();
    lifecycle_msgs__GetAvailableStates_Response => GetAvailableStatesResponse {
        available_states: vec![
            State::new(State::PRIMARY_STATE_UNCONFIGURED, "unconfigured"),
            State::new(State::TRANSITION_STATE_ERRORPROCESSING, "errorprocessing"),
            State::new(State::PRIMARY_STATE_FINALIZED, "finalized"),
        ],
    };
    lifecycle_msgs__GetAvailableTransitions_Request => GetAvailableTransitionsRequest::default();
    lifecycle_msgs__GetAvailableTransitions_Response => GetAvailableTransitionsResponse {
        available_transitions: vec![
            TransitionDescription {
                transition: Transition::new(Transition::TRANSITION_CLEANUP, "cleanup"),
                start_state: State::new(State::PRIMARY_STATE_INACTIVE, "inactive"),
                goal_state: State::new(State::TRANSITION_STATE_CLEANINGUP, "cleaningup"),
            },
            TransitionDescription {
                transition: Transition::new(Transition::TRANSITION_INACTIVE_SHUTDOWN, "shutdown"),
                start_state: State::new(State::PRIMARY_STATE_INACTIVE, "inactive"),
                goal_state: State::new(State::TRANSITION_STATE_SHUTTINGDOWN, "shuttingdown"),
            },
        ],
    };
    lifecycle_msgs__GetAvailableTransitions_Response__empty =>
        GetAvailableTransitionsResponse::default();
    rcl_interfaces__ParameterValue => ParameterValue {
        r#type: PT::DOUBLE,
        bool_value: true,
        integer_value: -(1i64 << 40) + i64::from(n(1000)),
        double_value: f(1001),
        string_value: "σ ①".into(),
        byte_array_value: b(1002, 3),
        bool_array_value: vec![true, false, true],
        integer_array_value: vec![i64::from(n(1003)), 1i64 << 62],
        double_array_value: vec![f(1004), f(1005)],
        string_array_value: strings(&["a", "", "bc"]),
    };
    rcl_interfaces__ParameterValue__default => ParameterValue::default();
    rcl_interfaces__Parameter => parameter("motion_noise_std.v_mps", double_value(f(1010)));
    rcl_interfaces__ParameterDescriptor => ParameterDescriptor {
        name: "mahalanobis_threshold".into(),
        r#type: PT::DOUBLE,
        description: "gate (> 0); can change at run time".into(),
        floating_point_range: vec![FloatingPointRange {
            from_value: f(1020),
            to_value: 1.7e308,
            step: 0.0,
        }],
        ..Default::default()
    };
    rcl_interfaces__ParameterDescriptor__integer => ParameterDescriptor {
        name: "odom_qos_depth".into(),
        r#type: PT::INTEGER,
        description: "depth".into(),
        additional_constraints: "≥ 1".into(),
        read_only: true,
        dynamic_typing: true,
        integer_range: vec![IntegerRange {
            from_value: 1,
            to_value: i64::MAX,
            step: u64::MAX,
        }],
        ..Default::default()
    };
    rcl_interfaces__ParameterEvent => parameter_event();
    rcl_interfaces__SetParametersResult => SetParametersResult {
        successful: false,
        reason: "`input_reliability` is read-only at run time".into(),
    };
    rcl_interfaces__ListParametersResult => ListParametersResult {
        names: strings(&["a", "b.c"]),
        prefixes: strings(&["b"]),
    };
    rcl_interfaces__ListParameters_Request => ListParametersRequest {
        prefixes: strings(&["motion_noise_std"]),
        depth: 0,
    };
    rcl_interfaces__ListParameters_Response => ListParametersResponse {
        result: ListParametersResult {
            names: strings(&["use_sim_time", "b.c", "b.d.e"]),
            prefixes: strings(&["b", "b.d"]),
        },
    };
    rcl_interfaces__GetParameters_Request => GetParametersRequest {
        names: strings(&["mahalanobis_threshold", "no_such"]),
    };
    rcl_interfaces__GetParameters_Response => GetParametersResponse {
        values: vec![
            ParameterValue {
                r#type: PT::INTEGER,
                integer_value: i64::from(n(1040)),
                ..Default::default()
            },
            ParameterValue::default(),
        ],
    };
    rcl_interfaces__GetParameterTypes_Request => GetParameterTypesRequest {
        names: strings(&["x"]),
    };
    rcl_interfaces__GetParameterTypes_Response => GetParameterTypesResponse {
        types: vec![PT::DOUBLE, PT::NOT_SET, PT::STRING_ARRAY],
    };
    rcl_interfaces__DescribeParameters_Request => DescribeParametersRequest {
        names: strings(&["odom_qos_depth", "no_such"]),
    };
    rcl_interfaces__DescribeParameters_Response => DescribeParametersResponse {
        descriptors: vec![ParameterDescriptor {
            name: "no_such".into(),
            ..Default::default()
        }],
    };
    rcl_interfaces__SetParameters_Request => SetParametersRequest {
        parameters: vec![parameter("map_publish_rate_hz", double_value(f(1050)))],
    };
    rcl_interfaces__SetParameters_Response => SetParametersResponse {
        results: vec![
            SetParametersResult {
                successful: true,
                reason: String::new(),
            },
            SetParametersResult {
                successful: false,
                reason: "no".into(),
            },
        ],
    };
    rcl_interfaces__SetParametersAtomically_Request => SetParametersAtomicallyRequest::default();
    rcl_interfaces__SetParametersAtomically_Response => SetParametersAtomicallyResponse {
        result: SetParametersResult {
            successful: true,
            reason: String::new(),
        },
    };
    diagnostic_msgs__KeyValue => key_value(700);
    diagnostic_msgs__DiagnosticStatus => diagnostic_status(710, DiagnosticStatus::WARN, 3);
    diagnostic_msgs__DiagnosticStatus__default => DiagnosticStatus::default();
    diagnostic_msgs__DiagnosticArray => DiagnosticArray {
        header: header(720, ""),
        status: vec![
            diagnostic_status(730, DiagnosticStatus::OK, 2),
            diagnostic_status(740, DiagnosticStatus::ERROR, 0),
            diagnostic_status(750, DiagnosticStatus::STALE, 1),
        ],
    };
    diagnostic_msgs__DiagnosticArray__empty => DiagnosticArray { header: header(760, "base"), status: vec![] };
}

/// Every vector file has a case here (and so nothing rclpy produced goes unchecked).
#[test]
fn every_vector_is_checked() {
    let mut files: Vec<String> = fs::read_dir(vectors_dir())
        .expect("tests/vectors")
        .filter_map(|e| {
            e.ok()?
                .file_name()
                .to_str()?
                .strip_suffix(".hex")
                .map(String::from)
        })
        .collect();
    files.sort();
    let mut cases: Vec<String> = CASES.iter().map(|s| s.to_string()).collect();
    cases.sort();
    assert_eq!(files, cases);
}

/// Hand-computed layout of an alignment-sensitive case, independent of rclpy: CDR aligns
/// each primitive to its size relative to the body start (after the 4-byte header), strings
/// and sequences are a uint32 length then the items, strings count their NUL.
#[test]
fn slam_state_layout_by_hand() {
    let s = SlamState {
        header: Header::new(Time { sec: 1, nanosec: 2 }, ""),
        landmark_ids: vec![],
        mean: vec![],
        covariance_layout: SlamState::COVARIANCE_BLOCKS,
        covariance: vec![0.5],
    };
    let mut expected = vec![0, 1, 0, 0]; // CDR_LE, options 0
    expected.extend([1, 0, 0, 0, 2, 0, 0, 0]); // stamp                     body 0..8
    expected.extend([1, 0, 0, 0, 0]); // frame_id "": length 1, NUL          8..13
    expected.extend([0, 0, 0]); // padding to 4                             13..16
    expected.extend([0, 0, 0, 0]); // landmark_ids: length 0                16..20
    expected.extend([0, 0, 0, 0]); // mean: length 0                        20..24
    expected.push(1); // covariance_layout                                  24
    expected.extend([0, 0, 0]); // padding to 4                             25..28
    expected.extend([1, 0, 0, 0]); // covariance: length 1                  28..32
    expected.extend(0.5f64.to_le_bytes()); // float64, already 8-aligned    32..40
    assert_eq!(to_cdr(&s).unwrap(), expected);
    assert_eq!(from_cdr::<SlamState>(&expected).unwrap(), s);
}

/// ros2-client publishes `/parameter_events` itself (`Node::set_parameter`), with its own
/// copy of the type: it must put the same bytes on the wire as rclpy.
#[test]
fn ros2_client_parameter_event_is_byte_exact() {
    use ros2_client::parameters::raw;
    let ours = parameter_event();
    let raw_of = |p: &Parameter| raw::Parameter {
        name: p.name.clone(),
        value: raw::ParameterValue {
            ptype: p.value.r#type,
            boolean_value: p.value.bool_value,
            int_value: p.value.integer_value,
            double_value: p.value.double_value,
            string_value: p.value.string_value.clone(),
            byte_array: p.value.byte_array_value.clone(),
            bool_array: p.value.bool_array_value.clone(),
            int_array: p.value.integer_array_value.clone(),
            double_array: p.value.double_array_value.clone(),
            string_array: p.value.string_array_value.clone(),
        },
    };
    let stamp = ros2_client::builtin_interfaces::Time::new(ours.stamp.sec, ours.stamp.nanosec);
    let theirs = raw::ParameterEvent {
        stamp,
        node: ours.node.clone(),
        new_parameters: ours.new_parameters.iter().map(raw_of).collect(),
        changed_parameters: ours.changed_parameters.iter().map(raw_of).collect(),
        deleted_parameters: ours.deleted_parameters.iter().map(raw_of).collect(),
    };
    let theirs = to_cdr(&theirs).expect("serialize");
    assert_eq!(theirs, to_cdr(&ours).expect("serialize"));
    let v = read_vector("rcl_interfaces__ParameterEvent");
    assert_eq!(theirs[..], v.bytes[..theirs.len()]);
}
