//! Pure conversions from simulator output to ROS 2 messages (no DDS, no async).
//!
//! Every stamp is simulated time from integer nanoseconds: step `k` (the state at the end of
//! the k-th prediction period, `k = 0` being the start) is stamped `t_k = k · dt_ns` with
//! `dt_ns = round(dt_s · 1e9)` ([`StepClock`]). A consumer that takes
//! `dt = (t_k − t_{k−1}) / 1e9` gets back exactly the configured `dt_s` (checked when the
//! clock is built), so the estimator reproduces `Δs = v·dt`, `Δθ = ω·dt` bit for bit.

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
use nalgebra::{Matrix2, Matrix3, Matrix3x2};

use crate::config::{OdometryNoiseStd, SensorConfig};
use crate::simulator::{Odometry, Scan};
use crate::world::{integrate_exact, TrueLandmark};

/// Nanoseconds per second.
const NANOS: i64 = 1_000_000_000;

/// Maps step numbers to stamps and back: `t_k = k · dt_ns`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepClock {
    dt_ns: i64,
}

impl StepClock {
    /// The clock of a run with prediction period `dt_s`.
    ///
    /// Fails unless `dt_ns = round(dt_s·1e9)` is at least 1 ns and `dt_ns / 1e9` gives back
    /// exactly `dt_s`: otherwise a subscriber differencing the stamps would predict with a
    /// different `dt` than the simulator measured with.
    pub fn new(dt_s: f64) -> Result<StepClock, String> {
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s < 1e6) {
            return Err(format!("dt_s must be in (0, 1e6) s, got {dt_s}"));
        }
        let dt_ns = (dt_s * 1e9).round() as i64;
        if dt_ns < 1 {
            return Err(format!("dt_s = {dt_s} s is shorter than 1 ns"));
        }
        let back = dt_ns as f64 / 1e9;
        if back != dt_s {
            return Err(format!(
                "dt_s = {dt_s:?} s is not a whole number of nanoseconds: stamps would give \
                 dt = {back:?} s"
            ));
        }
        Ok(StepClock { dt_ns })
    }

    /// The step length in nanoseconds.
    pub fn dt_ns(&self) -> i64 {
        self.dt_ns
    }

    /// `t_k` in nanoseconds.
    pub fn stamp_ns(&self, k: u64) -> i64 {
        (k as i64).saturating_mul(self.dt_ns)
    }

    /// `t_k` as a ROS time.
    pub fn stamp(&self, k: u64) -> Time {
        Time::from_nanos(self.stamp_ns(k))
    }

    /// The step whose stamp is exactly `t`, if any.
    pub fn step_of(&self, t: Time) -> Option<u64> {
        let ns = t.to_nanos();
        (ns >= 0 && ns % self.dt_ns == 0).then(|| (ns / self.dt_ns) as u64)
    }
}

/// The frame names the simulator publishes in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frames {
    /// World frame of the truth (`map`).
    pub map: String,
    /// Odometry frame (`odom`).
    pub odom: String,
    /// Robot frame (`base_link`), also the frame of the detections.
    pub base_link: String,
}

impl Default for Frames {
    fn default() -> Self {
        Frames {
            map: "map".into(),
            odom: "odom".into(),
            base_link: "base_link".into(),
        }
    }
}

/// Dead reckoning from the noisy odometry, with a first-order covariance.
///
/// The pose integrates the *measured* `(v, ω)` exactly over each step (the same arc model as
/// the truth, so with zero noise it equals the truth). The 3×3 covariance of `(x, y, θ)` is
/// propagated as `P ← F P Fᵀ + G Q Gᵀ` with `Q = diag(σ_v², σ_ω²)` (the per-step noise of
/// the measured speed and turn rate) and the Jacobians of the midpoint model
/// `x += Δs cos(θ + Δθ/2)`, `y += Δs sin(θ + Δθ/2)`, `θ += Δθ`.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoning {
    pose: [f64; 3],
    covariance: [[f64; 3]; 3],
    noise: OdometryNoiseStd,
}

impl DeadReckoning {
    /// Starts at `pose` with zero covariance (the start pose is known exactly).
    pub fn new(pose: [f64; 3], noise: OdometryNoiseStd) -> DeadReckoning {
        DeadReckoning {
            pose,
            covariance: [[0.0; 3]; 3],
            noise,
        }
    }

    /// The current pose `[x_m, y_m, theta_rad]` in the odometry frame.
    pub fn pose(&self) -> [f64; 3] {
        self.pose
    }

    /// The current 3×3 covariance of `(x, y, θ)`.
    pub fn covariance(&self) -> [[f64; 3]; 3] {
        self.covariance
    }

    /// Integrates one step of measured odometry.
    pub fn advance(&mut self, odo: &Odometry) {
        let dt = odo.dt_s;
        let ds = odo.v_mps * dt;
        let mid = self.pose[2] + 0.5 * odo.omega_radps * dt;
        let (s, c) = mid.sin_cos();
        let f = Matrix3::new(1.0, 0.0, -ds * s, 0.0, 1.0, ds * c, 0.0, 0.0, 1.0);
        let g = Matrix3x2::new(
            c * dt,
            -0.5 * ds * s * dt,
            s * dt,
            0.5 * ds * c * dt,
            0.0,
            dt,
        );
        let q = Matrix2::new(
            self.noise.v_mps * self.noise.v_mps,
            0.0,
            0.0,
            self.noise.omega_radps * self.noise.omega_radps,
        );
        let p = Matrix3::from_fn(|i, j| self.covariance[i][j]);
        let next = f * p * f.transpose() + g * q * g.transpose();
        // Exactly symmetric.
        let sym = 0.5 * (next + next.transpose());
        let out: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| sym[(i, j)]));
        self.covariance = out;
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

/// `mrpt_msgs/ObservationRangeBearing` for one scan, in `base_link` with the sensor at the
/// robot origin (identity `sensor_pose_on_robot`): range, `yaw` = bearing, pitch 0, `id` or
/// −1 when withheld; sensor limits and noise from the configuration.
pub fn detections_msg(
    stamp: Time,
    frames: &Frames,
    scan: &Scan,
    sensor: &SensorConfig,
) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(stamp, frames.base_link.clone()),
        sensor_pose_on_robot: Pose::default(),
        min_sensor_distance: sensor.min_range_m,
        max_sensor_distance: sensor.max_range_m,
        sensor_std_range: sensor.noise_std.range_m,
        sensor_std_yaw: sensor.noise_std.bearing_rad,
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
mod tests {
    use super::*;
    use crate::config::tests::basic;
    use crate::simulator::Simulator;

    #[test]
    fn stamps_give_back_dt_exactly() {
        for dt in [0.1, 0.25, 0.05, 0.01, 0.2, 0.3, 0.02, 1.0, 0.001] {
            let c = StepClock::new(dt).unwrap();
            for k in [1u64, 2, 7, 128, 800, 10_000] {
                let t0 = c.stamp(k - 1).to_nanos();
                let t1 = c.stamp(k).to_nanos();
                assert_eq!((t1 - t0) as f64 / 1e9, dt, "dt {dt} at step {k}");
                assert_eq!(c.step_of(c.stamp(k)), Some(k));
            }
        }
        assert_eq!(StepClock::new(0.1).unwrap().dt_ns(), 100_000_000);
        assert_eq!(StepClock::new(0.25).unwrap().dt_ns(), 250_000_000);
        assert!(StepClock::new(1e-10).is_err());
        assert!(StepClock::new(0.0).is_err());
        assert!(StepClock::new(f64::NAN).is_err());
        // 1/3 s is no whole number of nanoseconds
        assert!(StepClock::new(1.0 / 3.0).is_err());
        let c = StepClock::new(0.25).unwrap();
        assert_eq!(
            c.stamp(5),
            Time {
                sec: 1,
                nanosec: 250_000_000
            }
        );
        assert_eq!(c.step_of(Time { sec: 1, nanosec: 1 }), None);
        assert_eq!(format_stamp(c.stamp(5)), "1.250000000");
    }

    #[test]
    fn twist_times_dt_is_the_simulator_increment() {
        let cfg = basic();
        let clock = StepClock::new(cfg.dt_s).unwrap();
        let sim = Simulator::new(&cfg, 3).unwrap();
        let frames = Frames::default();
        let mut dr = DeadReckoning::new(sim.initial_pose(), cfg.odometry_noise_std);
        for (i, s) in sim.enumerate() {
            let k = i as u64 + 1;
            dr.advance(&s.odometry);
            let m = odometry_msg(
                clock.stamp(k),
                &frames,
                &dr,
                s.odometry.v_mps,
                s.odometry.omega_radps,
            );
            let dt = (m.header.stamp.to_nanos() - clock.stamp(k - 1).to_nanos()) as f64 / 1e9;
            assert_eq!(m.twist.twist.linear.x * dt, s.odometry.ds_m);
            assert_eq!(m.twist.twist.angular.z * dt, s.odometry.dtheta_rad);
            assert_eq!(m.header.frame_id, "odom");
            assert_eq!(m.child_frame_id, "base_link");
            assert_eq!(m.twist.covariance[0], 0.1 * 0.1);
            assert_eq!(m.twist.covariance[7], PLANAR_VARIANCE);
        }
    }

    #[test]
    fn dead_reckoning_without_noise_is_the_truth() {
        let mut cfg = basic();
        cfg.odometry_noise_std = OdometryNoiseStd {
            v_mps: 0.0,
            omega_radps: 0.0,
        };
        let mut sim = Simulator::new(&cfg, 1).unwrap();
        let mut dr = DeadReckoning::new(sim.initial_pose(), cfg.odometry_noise_std);
        while let Some(s) = sim.step() {
            dr.advance(&s.odometry);
            assert_eq!(dr.pose(), s.truth.pose);
        }
        assert_eq!(dr.covariance(), [[0.0; 3]; 3]);
    }

    #[test]
    fn dead_reckoning_covariance_grows_and_is_symmetric() {
        let cfg = basic();
        let mut sim = Simulator::new(&cfg, 2).unwrap();
        let mut dr = DeadReckoning::new(sim.initial_pose(), cfg.odometry_noise_std);
        let mut last = 0.0;
        while let Some(s) = sim.step() {
            dr.advance(&s.odometry);
            let p = dr.covariance();
            for (i, row) in p.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    assert_eq!(*v, p[j][i]);
                }
            }
            assert!(p[0][0] + p[1][1] >= last);
            last = p[0][0] + p[1][1];
        }
        // θ variance after N steps: N·(σω·dt)²
        let want = 100.0 * (cfg.odometry_noise_std.omega_radps * 0.1).powi(2);
        assert!((dr.covariance()[2][2] - want).abs() < 1e-15);
        let c6 = planar_to_6x6(dr.covariance());
        assert_eq!(c6[0], dr.covariance()[0][0]);
        assert_eq!(c6[5], dr.covariance()[0][2]);
        assert_eq!(c6[35], dr.covariance()[2][2]);
        assert_eq!(c6[6 * 5 + 1], dr.covariance()[2][1]);
        assert_eq!(c6[14], PLANAR_VARIANCE);
        assert_eq!(c6[13], 0.0);
    }

    #[test]
    fn detections_carry_the_scan() {
        let mut cfg = basic();
        cfg.faults.clutter_mean_per_scan = 2.0;
        let sim = Simulator::new(&cfg, 5).unwrap();
        let frames = Frames::default();
        let clock = StepClock::new(cfg.dt_s).unwrap();
        let mut withheld = 0;
        for (i, s) in sim.enumerate() {
            let Some(scan) = &s.scan else { continue };
            let m = detections_msg(clock.stamp(i as u64 + 1), &frames, scan, &cfg.sensor);
            assert_eq!(m.header.frame_id, "base_link");
            assert_eq!(m.sensor_pose_on_robot, Pose::default());
            assert_eq!(m.max_sensor_distance, cfg.sensor.max_range_m);
            assert_eq!(m.sensor_std_range, cfg.sensor.noise_std.range_m);
            assert_eq!(m.sensor_std_yaw, cfg.sensor.noise_std.bearing_rad);
            assert_eq!(m.sensed_data.len(), scan.detections.len());
            for (o, d) in m.sensed_data.iter().zip(&scan.detections) {
                assert_eq!(o.range, d.range_m);
                assert_eq!(o.yaw, d.bearing_rad);
                assert_eq!(o.pitch, 0.0);
                match d.id {
                    Some(id) => assert_eq!(o.id, id as i32),
                    None => {
                        assert_eq!(o.id, -1);
                        withheld += 1;
                    }
                }
            }
        }
        assert!(withheld > 0, "clutter has no id");
    }

    #[test]
    fn truth_messages() {
        let frames = Frames::default();
        let lms = [
            TrueLandmark {
                id: 1,
                x_m: 1.0,
                y_m: 2.0,
            },
            TrueLandmark {
                id: 7,
                x_m: -3.0,
                y_m: 0.5,
            },
        ];
        let m = truth_landmarks_msg(Time::ZERO, &frames, &lms);
        assert_eq!(m.markers.len(), 3);
        assert_eq!(m.markers[0].type_, Marker::SPHERE_LIST);
        assert_eq!(m.markers[0].points.len(), 2);
        assert_eq!(m.markers[2].text, "L7");
        assert!(m.markers.iter().all(|k| k.header.frame_id == "map"));
        let p = truth_pose_msg(Time::ZERO, &frames, [1.0, 2.0, 0.5]);
        assert_eq!(p.header.frame_id, "map");
        assert!((p.pose.orientation.yaw() - 0.5).abs() < 1e-12);
        let dr = DeadReckoning::new(
            [1.0, 2.0, 0.5],
            OdometryNoiseStd {
                v_mps: 0.1,
                omega_radps: 0.1,
            },
        );
        let tf = odom_tf_msg(Time::ZERO, &frames, &dr);
        assert_eq!(tf.transforms[0].header.frame_id, "odom");
        assert_eq!(tf.transforms[0].child_frame_id, "base_link");
        assert_eq!(tf.transforms[0].transform.translation.x, 1.0);
    }
}
