//! Pure conversions from simulator output to ROS 2 messages (no DDS, no async).
//!
//! Every stamp is simulated time from integer nanoseconds: step `k` is stamped
//! `t_k = k · dt_ns` ([`StepClock`], as ROS times through [`StepStamps`]), so a consumer
//! that differences the stamps gets back exactly the configured `dt_s`.

use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistWithCovariance, Vector3,
};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::Odometry as OdometryMsg;
use msgs::std_msgs::{ColorRGBA, Header};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::{Marker, MarkerArray};
use nalgebra::Matrix3;
use slam_math::motion::odometry_step;

use crate::config::{OdometryNoiseStd, SensorConfig, SensorNoiseStd};
use crate::simulator::{Odometry, Scan};
pub use crate::step_clock::StepClock;
use crate::world::{integrate_exact, TrueLandmark};

/// Nanoseconds per second.
const NANOS: i64 = 1_000_000_000;

/// [`StepClock`] stamps as ROS times.
pub trait StepStamps {
    /// `t_k` as a ROS time.
    fn stamp(&self, k: u64) -> Time;
    /// The step whose stamp is exactly `t`, if any.
    fn step_of(&self, t: Time) -> Option<u64>;
}

impl StepStamps for StepClock {
    fn stamp(&self, k: u64) -> Time {
        Time::from_nanos(self.stamp_ns(k))
    }

    fn step_of(&self, t: Time) -> Option<u64> {
        self.step_of_ns(t.to_nanos())
    }
}

/// The frame names the simulator publishes in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frames {
    /// World frame of the truth (`map`).
    pub map: String,
    /// Odometry frame (`odom`).
    pub odom: String,
    /// Robot frame (`base_link`), also the frame of the detections of a sensor at the
    /// robot's origin.
    pub base_link: String,
    /// Frame of a mounted sensor (`camera_link`): `base_link` → it goes on `/tf_static` (the
    /// detections carry the mount as `sensor_pose_on_robot`).
    pub sensor: String,
}

impl Default for Frames {
    fn default() -> Self {
        Frames {
            map: "map".into(),
            odom: "odom".into(),
            base_link: "base_link".into(),
            sensor: "camera_link".into(),
        }
    }
}

/// Dead reckoning from the noisy odometry, with a first-order covariance.
///
/// The pose integrates the *measured* `(v, ω)` exactly over each step (the same arc model as
/// the truth, so with zero noise it equals the truth). The 3×3 covariance of `(x, y, θ)` is
/// propagated as `P ← F P Fᵀ + G Q Gᵀ` by the odometry model of
/// [`slam_math::motion::odometry_step`], with the increments `Δs = v·dt`, `Δθ = ω·dt` and
/// their noise `σ_Δs = σ_v·dt`, `σ_Δθ = σ_ω·dt` (the per-step noise of the measured speed
/// and turn rate).
#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoning {
    pose: [f64; 3],
    covariance: Matrix3<f64>,
    noise: OdometryNoiseStd,
}

impl DeadReckoning {
    /// Starts at `pose` with zero covariance (the start pose is known exactly).
    pub fn new(pose: [f64; 3], noise: OdometryNoiseStd) -> DeadReckoning {
        DeadReckoning {
            pose,
            covariance: Matrix3::zeros(),
            noise,
        }
    }

    /// The current pose `[x_m, y_m, theta_rad]` in the odometry frame.
    pub fn pose(&self) -> [f64; 3] {
        self.pose
    }

    /// The current 3×3 covariance of `(x, y, θ)`.
    pub fn covariance(&self) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| self.covariance[(i, j)]))
    }

    /// Integrates one step of measured odometry.
    pub fn advance(&mut self, odo: &Odometry) {
        let dt = odo.dt_s;
        let step = odometry_step(
            &nalgebra::Vector3::from(self.pose),
            odo.v_mps * dt,
            odo.omega_radps * dt,
            self.noise.v_mps * dt,
            self.noise.omega_radps * dt,
        );
        self.covariance = step.propagate_covariance(&self.covariance);
        self.pose = integrate_exact(self.pose, odo.v_mps, odo.omega_radps, dt);
    }
}

/// Variance on the diagonal entries of the dimensions a planar robot does not have (z, roll,
/// pitch; vy, vz, wx, wy of the twist): they are *known* to be zero, so small, but not 0,
/// which would make the matrix singular for consumers such as robot_localization (the same
/// convention as `slam_node`'s `slam/pose`, and robot_localization's `two_d_mode`).
pub const PLANAR_VARIANCE: f64 = 1e-6;

/// Puts a planar 3×3 `(x, y, θ)` covariance into a ROS 6×6 `(x, y, z, rotX, rotY, rotZ)`
/// row-major covariance, with [`PLANAR_VARIANCE`] on the z, roll and pitch diagonal.
pub fn planar_to_6x6(p: [[f64; 3]; 3]) -> [f64; 36] {
    let idx = [0usize, 1, 5];
    let mut out = [0.0; 36];
    for d in [2usize, 3, 4] {
        out[d * 6 + d] = PLANAR_VARIANCE;
    }
    for (i, &r) in idx.iter().enumerate() {
        for (j, &c) in idx.iter().enumerate() {
            out[r * 6 + c] = p[i][j];
        }
    }
    out
}

/// `nav_msgs/Odometry` for one step: pose = dead reckoning in `odom`, twist = the measured
/// `(v, ω)` in `base_link` (`linear.x`, `angular.z`), covariances from the configured
/// odometry noise (twist: `σ_v²` at vx, `σ_ω²` at wz, [`PLANAR_VARIANCE`] on the other
/// diagonal entries).
pub fn odometry_msg(
    stamp: Time,
    frames: &Frames,
    dr: &DeadReckoning,
    v_mps: f64,
    omega_radps: f64,
) -> OdometryMsg {
    let [x, y, th] = dr.pose();
    let mut twist_cov = [0.0; 36];
    for d in 1..5 {
        twist_cov[d * 6 + d] = PLANAR_VARIANCE;
    }
    twist_cov[0] = dr.noise.v_mps * dr.noise.v_mps;
    twist_cov[35] = dr.noise.omega_radps * dr.noise.omega_radps;
    OdometryMsg {
        header: Header::new(stamp, frames.odom.clone()),
        child_frame_id: frames.base_link.clone(),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(x, y, th),
            covariance: planar_to_6x6(dr.covariance()),
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3::new(v_mps, 0.0, 0.0),
                angular: Vector3::new(0.0, 0.0, omega_radps),
            },
            covariance: twist_cov,
        },
    }
}

/// `mrpt_msgs/ObservationRangeBearing` for one scan in `base_link`, with the mount as
/// `sensor_pose_on_robot` (identity for a sensor at the robot origin; a mounted one's pose
/// is on `/tf_static` as well, [`sensor_tf_static_msg`]).
/// Range, `yaw` = bearing, pitch 0, `id` or −1 when withheld; sensor limits and noise from
/// the configuration.
pub fn detections_msg(
    stamp: Time,
    frames: &Frames,
    scan: &Scan,
    sensor: &SensorConfig,
) -> ObservationRangeBearing {
    let mut m = range_bearing_msg(
        stamp,
        frames,
        scan,
        [sensor.min_range_m, sensor.max_range_m],
        sensor.noise_std,
    );
    // A mounted sensor's pose travels in the message (mrpt's convention), so a consumer
    // needs no transform that might not have arrived yet; /tf_static has it too.
    if !sensor.mount.is_identity() {
        let mt = &sensor.mount;
        m.sensor_pose_on_robot = Pose::from_xy_yaw(mt.x_m, mt.y_m, mt.yaw_rad);
    }
    m
}

/// `/tf_static` message with `base_link` → sensor for a mounted sensor (`None` for a sensor
/// at the robot origin, whose detections are in `base_link`). Static transforms carry
/// stamp 0 in this node: they hold at every time.
pub fn sensor_tf_static_msg(frames: &Frames, sensor: &SensorConfig) -> Option<TFMessage> {
    let m = &sensor.mount;
    (!m.is_identity()).then(|| TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(Time::ZERO, frames.base_link.clone()),
            child_frame_id: frames.sensor.clone(),
            transform: Transform {
                translation: Vector3::new(m.x_m, m.y_m, 0.0),
                rotation: Quaternion::from_yaw(m.yaw_rad),
            },
        }],
    })
}

/// The same message with the sensor's range limits `[min, max]` and noise σ given directly
/// (a recorded run's camera has no simulator configuration).
pub fn range_bearing_msg(
    stamp: Time,
    frames: &Frames,
    scan: &Scan,
    range_limits_m: [f64; 2],
    noise_std: SensorNoiseStd,
) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(stamp, frames.base_link.clone()),
        sensor_pose_on_robot: Pose::default(),
        min_sensor_distance: range_limits_m[0],
        max_sensor_distance: range_limits_m[1],
        sensor_std_range: noise_std.range_m,
        sensor_std_yaw: noise_std.bearing_rad,
        sensor_std_pitch: 0.0,
        sensed_data: scan
            .detections
            .iter()
            .map(|d| SingleRangeBearingObservation {
                range: d.range_m,
                yaw: d.bearing_rad,
                pitch: 0.0,
                id: d
                    .id
                    .map_or(SingleRangeBearingObservation::INVALID_LANDMARK_ID, |id| {
                        i32::try_from(id).unwrap_or(i32::MAX)
                    }),
            })
            .collect(),
    }
}

/// `geometry_msgs/PoseStamped` of the true pose in `map`.
pub fn truth_pose_msg(stamp: Time, frames: &Frames, pose: [f64; 3]) -> PoseStamped {
    PoseStamped {
        header: Header::new(stamp, frames.map.clone()),
        pose: Pose::from_xy_yaw(pose[0], pose[1], pose[2]),
    }
}

/// `/tf` message with `odom → base_link` from the dead reckoning.
pub fn odom_tf_msg(stamp: Time, frames: &Frames, dr: &DeadReckoning) -> TFMessage {
    let [x, y, th] = dr.pose();
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(stamp, frames.odom.clone()),
            child_frame_id: frames.base_link.clone(),
            transform: Transform {
                translation: Vector3::new(x, y, 0.0),
                rotation: Quaternion::from_yaw(th),
            },
        }],
    }
}

/// Marker namespace of the true landmarks.
pub const TRUTH_NS: &str = "ground_truth";

/// The true landmarks for RViz: one `SPHERE_LIST` (all landmarks, id 0) and one
/// `TEXT_VIEW_FACING` label per landmark (ids 1…), in `map`. Published once, latched.
pub fn truth_landmarks_msg(
    stamp: Time,
    frames: &Frames,
    landmarks: &[TrueLandmark],
) -> MarkerArray {
    let header = Header::new(stamp, frames.map.clone());
    let green = ColorRGBA::new(0.1, 0.8, 0.2, 1.0);
    let mut markers = Vec::with_capacity(1 + landmarks.len());
    markers.push(Marker {
        header: header.clone(),
        ns: TRUTH_NS.into(),
        id: 0,
        type_: Marker::SPHERE_LIST,
        action: Marker::ADD,
        pose: Pose::default(),
        scale: Vector3::new(0.25, 0.25, 0.25),
        color: green,
        points: landmarks
            .iter()
            .map(|l| Point::new(l.x_m, l.y_m, 0.0))
            .collect(),
        ..Marker::default()
    });
    for (i, l) in landmarks.iter().enumerate() {
        markers.push(Marker {
            header: header.clone(),
            ns: format!("{TRUTH_NS}/labels"),
            id: i32::try_from(i).unwrap_or(i32::MAX),
            type_: Marker::TEXT_VIEW_FACING,
            action: Marker::ADD,
            pose: Pose::from_xy_yaw(l.x_m, l.y_m + 0.4, 0.0),
            scale: Vector3::new(0.0, 0.0, 0.3),
            color: green,
            text: format!("L{}", l.id),
            ..Marker::default()
        });
    }
    MarkerArray { markers }
}

/// Splits nanoseconds into `(sec, nanosec)` for display.
pub fn format_stamp(t: Time) -> String {
    let ns = t.to_nanos();
    format!("{}.{:09}", ns.div_euclid(NANOS), ns.rem_euclid(NANOS))
}

#[cfg(test)]
mod tests;
