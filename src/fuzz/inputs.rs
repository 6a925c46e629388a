//! Structure-aware inputs: every message type slam_node takes, filled from [`Values`]
//! around a plausible episode (a robot driving slowly among a few landmarks), so that
//! clean messages reach the filter's update and hostile ones reach each check.

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::{LoadMapRequest, SaveMapRequest, SetPoseRequest};
use msgs::geometry_msgs::{
    PoseWithCovariance, PoseWithCovarianceStamped, Transform, TransformStamped, Twist,
    TwistWithCovariance, Vector3,
};
use msgs::lifecycle_msgs::{ChangeStateRequest, Transition};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::Odometry;
use msgs::rcl_interfaces::{
    self as rcl, Parameter, SetParametersAtomicallyRequest, SetParametersRequest,
};
use msgs::rosgraph_msgs::Clock;
use msgs::std_msgs::Header;
use msgs::tf2_msgs::TFMessage;
use rand::RngExt;

use super::values::Values;

/// Every input type slam_node accepts: its subscriptions, its services' requests and its
/// parameter service requests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `odom`: `nav_msgs/Odometry`.
    Odometry,
    /// `landmark_detections`: `mrpt_msgs/ObservationRangeBearing` (range/bearing and
    /// bearing-only).
    Detections,
    /// `/tf`: `tf2_msgs/TFMessage`.
    Tf,
    /// `/tf_static`.
    TfStatic,
    /// `initialpose`: `geometry_msgs/PoseWithCovarianceStamped`.
    InitialPose,
    /// `~/set_pose` request.
    SetPose,
    /// `~/reset` (`std_srvs/Trigger`).
    Reset,
    /// `~/pause`.
    Pause,
    /// `~/resume`.
    Resume,
    /// `~/set_parameters` request.
    SetParameters,
    /// `~/set_parameters_atomically` request.
    SetParametersAtomically,
    /// `~/save_map` request: decoded only (carrying it out writes files).
    SaveMap,
    /// `~/load_map` request: decoded only (carrying it out reads files).
    LoadMap,
    /// `/clock`: decoded only (the node's ordering runs on its monotonic clock).
    Clock,
    /// `~/change_state` (managed node): decoded only.
    ChangeState,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 15] = [
        Kind::Odometry,
        Kind::Detections,
        Kind::Tf,
        Kind::TfStatic,
        Kind::InitialPose,
        Kind::SetPose,
        Kind::Reset,
        Kind::Pause,
        Kind::Resume,
        Kind::SetParameters,
        Kind::SetParametersAtomically,
        Kind::SaveMap,
        Kind::LoadMap,
        Kind::Clock,
        Kind::ChangeState,
    ];

    /// Short name (report keys).
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Odometry => "odometry",
            Kind::Detections => "detections",
            Kind::Tf => "tf",
            Kind::TfStatic => "tf_static",
            Kind::InitialPose => "initialpose",
            Kind::SetPose => "set_pose",
            Kind::Reset => "reset",
            Kind::Pause => "pause",
            Kind::Resume => "resume",
            Kind::SetParameters => "set_parameters",
            Kind::SetParametersAtomically => "set_parameters_atomically",
            Kind::SaveMap => "save_map",
            Kind::LoadMap => "load_map",
            Kind::Clock => "clock",
            Kind::ChangeState => "change_state",
        }
    }

    /// The topic name the node would count an undecodable sample under, for the kinds it
    /// subscribes to.
    pub fn topic(self) -> Option<&'static str> {
        match self {
            Kind::Odometry => Some("odom"),
            Kind::Detections => Some("landmark_detections"),
            Kind::Tf => Some("/tf"),
            Kind::TfStatic => Some("/tf_static"),
            Kind::InitialPose => Some("initialpose"),
            _ => None,
        }
    }

    /// A kind drawn with the weights of a busy robot: mostly odometry and detections.
    pub fn draw(v: &mut Values) -> Kind {
        match v.rng.random_range(0..100) {
            0..40 => Kind::Odometry,
            40..75 => Kind::Detections,
            75..80 => Kind::Tf,
            80..83 => Kind::TfStatic,
            83..85 => Kind::InitialPose,
            85..87 => Kind::SetPose,
            87 => Kind::Reset,
            88..90 => Kind::Pause,
            90..92 => Kind::Resume,
            92..95 => Kind::SetParameters,
            95 => Kind::SetParametersAtomically,
            96 => Kind::SaveMap,
            97 => Kind::LoadMap,
            98 => Kind::Clock,
            _ => Kind::ChangeState,
        }
    }
}

/// One decoded input.
#[derive(Debug, Clone)]
pub enum Input {
    /// `odom`.
    Odometry(Box<Odometry>),
    /// `landmark_detections`.
    Detections(ObservationRangeBearing),
    /// `/tf` (`false`) or `/tf_static` (`true`).
    Tf(TFMessage, bool),
    /// `initialpose`.
    InitialPose(Box<PoseWithCovarianceStamped>),
    /// `~/set_pose`.
    SetPose(Box<SetPoseRequest>),
    /// `~/reset`, `~/pause`, `~/resume`: the kind says which.
    Trigger(Kind),
    /// `~/set_parameters`.
    SetParameters(SetParametersRequest),
    /// `~/set_parameters_atomically`.
    SetParametersAtomically(SetParametersAtomicallyRequest),
    /// Decoded, not carried out: `~/save_map`, `~/load_map`, `/clock`, `~/change_state`.
    DecodeOnly(Kind),
    /// Time passes without input (the node's tick).
    Tick,
}

/// Landmarks of an episode's world, `(id, x_m, y_m)`.
const LANDMARKS: [(i32, f64, f64); 8] = [
    (0, 4.0, 1.0),
    (1, 5.0, -2.0),
    (2, 2.0, 4.0),
    (3, -3.0, 3.0),
    (4, -4.0, -1.0),
    (5, 1.0, -5.0),
    (6, 7.0, 5.0),
    (7, -6.0, -6.0),
];

/// Parameter names a request may try: the run-time ones, fixed ones, unknown ones.
const PARAM_NAMES: [&str; 12] = [
    "mahalanobis_threshold",
    "motion_noise_std.v_mps",
    "motion_noise_std.omega_radps",
    "observation_noise_std.range_m",
    "observation_noise_std.bearing_rad",
    "map_publish_rate_hz",
    "path_publish_rate_hz",
    "max_pending_detections",
    "association",
    "use_sim_time",
    "no_such_parameter",
    "",
];

/// The plausible state an episode's messages are made around: the robot's odometry
/// pose and the newest stamp, moving forward.
#[derive(Debug, Clone)]
pub struct Episode {
    /// Newest odometry stamp (ns).
    pub t_ns: i64,
    /// Odometry pose `[x, y, θ]`.
    pub pose: [f64; 3],
    /// The node's monotonic clock (s).
    pub now_s: f64,
}

impl Episode {
    /// The start of an episode.
    pub fn new() -> Episode {
        Episode {
            t_ns: 1_000_000_000,
            pose: [0.0; 3],
            now_s: 0.0,
        }
    }
}

impl Default for Episode {
    fn default() -> Self {
        Episode::new()
    }
}

/// A random structured input of kind `kind` (drawn when `None`).
pub fn generate(v: &mut Values, ep: &mut Episode, kind: Option<Kind>) -> (Kind, Input) {
    let drawn = kind.is_none();
    let kind = kind.unwrap_or_else(|| Kind::draw(v));
    ep.now_s += v.rng.random_range(0.0..0.06);
    let input = match kind {
        Kind::Odometry => Input::Odometry(Box::new(odometry(v, ep))),
        Kind::Detections => Input::Detections(detections(v, ep)),
        Kind::Tf => Input::Tf(tf(v, ep), false),
        Kind::TfStatic => Input::Tf(tf(v, ep), true),
        Kind::InitialPose => Input::InitialPose(Box::new(pose_with_cov(v, ep))),
        Kind::SetPose => Input::SetPose(Box::new(SetPoseRequest {
            pose: pose_with_cov(v, ep),
        })),
        Kind::Reset | Kind::Pause | Kind::Resume => Input::Trigger(kind),
        Kind::SetParameters => Input::SetParameters(SetParametersRequest {
            parameters: parameters(v),
        }),
        Kind::SetParametersAtomically => {
            Input::SetParametersAtomically(SetParametersAtomicallyRequest {
                parameters: parameters(v),
            })
        }
        Kind::SaveMap | Kind::LoadMap | Kind::Clock | Kind::ChangeState => Input::DecodeOnly(kind),
    };
    // Now and then the node's tick runs between inputs (detections waiting time out).
    if drawn && v.rng.random_bool(0.05) {
        return (kind, Input::Tick);
    }
    (kind, input)
}

fn odometry(v: &mut Values, ep: &mut Episode) -> Odometry {
    let dt_s = v.rng.random_range(0.01..0.1);
    let (speed, turn) = (v.rng.random_range(0.0..0.5), v.rng.random_range(-0.3..0.3));
    let [x, y, th] = ep.pose;
    ep.pose = [
        x + speed * dt_s * th.cos(),
        y + speed * dt_s * th.sin(),
        th + turn * dt_s,
    ];
    ep.t_ns += (dt_s * 1e9) as i64;
    let [x, y, th] = ep.pose;
    Odometry {
        header: Header {
            stamp: v.stamp(ep.t_ns),
            frame_id: v.frame("odom"),
        },
        child_frame_id: v.frame("base_link"),
        pose: PoseWithCovariance {
            pose: v.pose(x, y, th),
            covariance: v.covariance36(0.01),
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 {
                    x: v.or_hostile(speed),
                    y: v.or_hostile(0.0),
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: v.or_hostile(turn),
                },
            },
            covariance: v.covariance36(0.01),
        },
    }
}

/// A detection of `LANDMARKS[k]` from the episode's pose (ids 0..8), or of a made-up one.
fn detection(v: &mut Values, ep: &Episode) -> SingleRangeBearingObservation {
    let k = v.rng.random_range(0..LANDMARKS.len());
    let (id, lx, ly) = LANDMARKS[k];
    let [x, y, th] = ep.pose;
    let (dx, dy) = (lx - x, ly - y);
    let bearing = slam_math::angle::wrap_angle(dy.atan2(dx) - th + v.rng.random_range(-0.02..0.02));
    let range = (dx * dx + dy * dy).sqrt() + v.rng.random_range(-0.05..0.05);
    let id = if v.hostile() {
        [-1, -2, i32::MIN, i32::MAX, id + 100][v.rng.random_range(0..5)]
    } else {
        id
    };
    SingleRangeBearingObservation {
        range: v.or_hostile(range),
        yaw: v.or_hostile(bearing),
        pitch: v.or_hostile(0.0),
        id,
    }
}

fn detections(v: &mut Values, ep: &Episode) -> ObservationRangeBearing {
    let n = v.len(6, 65..3000);
    let mut sensed_data: Vec<_> = (0..n).map(|_| detection(v, ep)).collect();
    if n > 1 && v.hostile() {
        // The same landmark twice in one message.
        sensed_data[1].id = sensed_data[0].id;
    }
    // Detections are stamped at or a little before the newest odometry (a sensor's
    // latency), hostile stamps aside.
    let lag_ns = v.rng.random_range(0..100_000_000i64);
    let frame = if v.rng.random_bool(0.1) {
        "laser".to_owned()
    } else {
        v.frame("base_link")
    };
    ObservationRangeBearing {
        header: Header {
            stamp: v.stamp(ep.t_ns - lag_ns),
            frame_id: frame,
        },
        sensor_pose_on_robot: v.pose(0.0, 0.0, 0.0),
        min_sensor_distance: v.or_hostile(0.0),
        max_sensor_distance: v.or_hostile(20.0),
        sensor_std_range: v.f64_in(0.05, 0.2),
        sensor_std_yaw: v.f64_in(0.01, 0.05),
        sensor_std_pitch: v.or_hostile(0.0),
        sensed_data,
    }
}

fn tf(v: &mut Values, ep: &Episode) -> TFMessage {
    let n = v.len(3, 100..2000);
    let transforms = (0..n)
        .map(|_| {
            let (parent, child) = match v.rng.random_range(0..3) {
                0 => ("base_link", "laser"),
                1 => ("odom", "base_link"),
                _ => ("laser", "base_link"), // a loop with the first
            };
            let pose = v.pose(0.2, 0.0, 0.0);
            TransformStamped {
                header: Header {
                    stamp: v.stamp(ep.t_ns),
                    frame_id: v.frame(parent),
                },
                child_frame_id: v.frame(child),
                transform: Transform {
                    translation: Vector3 {
                        x: pose.position.x,
                        y: pose.position.y,
                        z: pose.position.z,
                    },
                    rotation: pose.orientation,
                },
            }
        })
        .collect();
    TFMessage { transforms }
}

fn pose_with_cov(v: &mut Values, ep: &Episode) -> PoseWithCovarianceStamped {
    let [x, y, th] = ep.pose;
    PoseWithCovarianceStamped {
        header: Header {
            stamp: v.stamp(ep.t_ns),
            frame_id: v.frame("map"),
        },
        pose: PoseWithCovariance {
            pose: v.pose(x, y, th),
            covariance: v.covariance36(0.1),
        },
    }
}

fn parameters(v: &mut Values) -> Vec<Parameter> {
    use rcl::parameter_type as T;
    let n = v.len(3, 10..200);
    (0..n)
        .map(|_| {
            let name = PARAM_NAMES[v.rng.random_range(0..PARAM_NAMES.len())].to_owned();
            let mut value = rcl::ParameterValue::default();
            match v.rng.random_range(0..6) {
                0..3 => (value.r#type, value.double_value) = (T::DOUBLE, v.f64_in(0.01, 20.0)),
                3 => (value.r#type, value.integer_value) = (T::INTEGER, v.rng.random()),
                4 => (value.r#type, value.string_value) = (T::STRING, v.frame("known")),
                _ => value.r#type = v.rng.random(), // any type tag, most unknown
            }
            Parameter { name, value }
        })
        .collect()
}

/// A sample of a decode-only kind (for the byte-level mode).
pub fn save_map(v: &mut Values) -> SaveMapRequest {
    SaveMapRequest {
        filename: v.frame("/tmp/map.yaml"),
    }
}

/// As [`save_map`].
pub fn load_map(v: &mut Values) -> LoadMapRequest {
    LoadMapRequest {
        filename: v.frame("/tmp/map.yaml"),
    }
}

/// As [`save_map`].
pub fn clock(v: &mut Values, ep: &Episode) -> Clock {
    Clock {
        clock: v.stamp(ep.t_ns),
    }
}

/// As [`save_map`].
pub fn change_state(v: &mut Values) -> ChangeStateRequest {
    ChangeStateRequest {
        transition: Transition {
            id: v.rng.random_range(0..10),
            label: v.frame("configure"),
        },
    }
}

/// The stamp an input refers to, for the report of a failure.
pub fn stamp_of(input: &Input) -> Option<Time> {
    match input {
        Input::Odometry(m) => Some(m.header.stamp),
        Input::Detections(m) => Some(m.header.stamp),
        Input::InitialPose(m) => Some(m.header.stamp),
        _ => None,
    }
}
