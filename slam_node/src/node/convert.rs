//! Pure conversions between ROS messages and the filter's types (no DDS, no clock).
//!
//! * In: [`detections_from_msg`] (`mrpt_msgs/ObservationRangeBearing` → checked
//!   [`Observation`]s + [`SensorSetup`]), [`odometry_from_msg`] (`nav_msgs/Odometry` →
//!   [`OdometrySample`]). Anything unusable becomes a [`DropReason`].
//! * Out: [`pose_msg`] (`PoseWithCovarianceStamped`), [`PathBuffer`] (`nav_msgs/Path`),
//!   [`landmark_markers`] (`MarkerArray`), [`slam_state`] (`ekf_slam_msgs/SlamState`),
//!   [`map_to_odom`] / [`tf_message`] (`/tf`).
//!
//! ## Pose covariance (6×6, row-major, x y z rotX rotY rotZ)
//!
//! The filter's 3×3 `[x, y, θ]` covariance goes to rows/columns 0, 1, 5. The robot is
//! planar, so z, roll and pitch are *known* (zero), not unknown: like robot_localization in
//! `two_d_mode` — which fuses z = roll = pitch = 0 as measurements with variance 1e-6 — we
//! publish [`PLANAR_VARIANCE`] = 1e-6 on those diagonal entries and zero cross terms. A large
//! value would claim the height is unknown (and make downstream fusion ignore our 2-D
//! estimate's certainty about it); an exact zero makes the matrix singular, which
//! robot_localization and other consumers reject or patch.

use std::collections::{HashMap, VecDeque};

use msgs::builtin_interfaces::{Duration, Time};
use msgs::ekf_slam_msgs::{Associations, SlamState};
use msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion, Transform,
    TransformStamped, Vector3,
};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::{Odometry, Path};
use msgs::std_msgs::{ColorRGBA, Header};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::{Marker, MarkerArray};
use nalgebra::Matrix3;

use super::diagnostics::DropReason;
use super::input_queue::{DetectionBatch, OdometrySample};
use crate::angle::wrap_angle;
use crate::bearing_only::HypothesisView;
use crate::config::ObservationNoiseStd;
use crate::filter::{
    EkfSlam, LandmarkView, Observation, ObservationOutcome, ScanReport, SensorSetup,
};
use crate::map_management::MapEvents;
use crate::observation_model::SensorMount;

/// Variance published for z, roll and pitch (see the module documentation).
pub const PLANAR_VARIANCE: f64 = 1e-6;

/// χ²₂ quantile at 95 %: the landmark ellipses enclose 95 % of the marginal.
pub const CHI2_2DOF_95: f64 = 5.991464547107979;

/// A ROS time as integer nanoseconds.
pub fn stamp_ns(t: &Time) -> i64 {
    t.to_nanos()
}

fn finite_pose(p: &Pose) -> bool {
    let q = &p.orientation;
    [p.position.x, p.position.y, p.position.z, q.x, q.y, q.z, q.w]
        .iter()
        .all(|v| v.is_finite())
        && (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) > 1e-12
}

/// What [`detections_from_msg`] checks a message against.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionCheck {
    /// The only accepted `header.frame_id` (the robot's base frame; the sensor's offset is
    /// `sensor_pose_on_robot`).
    pub base_frame: String,
    /// Messages with more detections are dropped whole.
    pub max_detections: usize,
    /// Used instead of the message's `sensor_std_range` / `sensor_std_yaw` when set.
    pub noise_override: Option<ObservationNoiseStd>,
    /// Used when the message's σ is unusable (≤ 0 or not finite) and there is no override.
    pub fallback_noise: ObservationNoiseStd,
}

/// A detections message that passed the message-level checks.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvertedDetections {
    /// What goes to the queue.
    pub batch: DetectionBatch,
    /// Detections left out, by index in `sensed_data`, with the reason.
    pub dropped: Vec<(usize, DropReason)>,
    /// The message's σ was unusable and `fallback_noise` was used.
    pub noise_fallback: bool,
}

fn detection_problem(d: &SingleRangeBearingObservation) -> Option<DropReason> {
    if !(d.range.is_finite() && d.yaw.is_finite() && d.pitch.is_finite()) {
        Some(DropReason::NonFiniteDetection)
    } else if d.range < 0.0 {
        Some(DropReason::NegativeRange)
    } else if d.yaw.abs() > std::f64::consts::PI {
        Some(DropReason::BearingOutOfRange)
    } else if d.id < SingleRangeBearingObservation::INVALID_LANDMARK_ID {
        Some(DropReason::InvalidId)
    } else {
        None
    }
}

/// Checks and converts a detections message.
///
/// Whole-message drops (`Err`): more than `max_detections` detections, a `header.frame_id`
/// other than `base_frame`, a non-finite or zero-quaternion `sensor_pose_on_robot`.
/// Per-detection drops (listed in [`ConvertedDetections::dropped`], the rest is kept):
/// NaN/∞ range, yaw or pitch, negative range, yaw outside [−π, π], `id < −1`, and every
/// copy of an `id` that occurs more than once in the message.
///
/// `sensor_pose_on_robot` gives the [`SensorMount`]: x, y and the yaw of its quaternion
/// (z, roll and pitch are ignored: the model is planar). `yaw` → `bearing_rad`, `range` →
/// `range_m` (pitch is ignored, the range is used as measured), `id` −1 → `None`.
pub fn detections_from_msg(
    msg: &ObservationRangeBearing,
    check: &DetectionCheck,
) -> Result<ConvertedDetections, DropReason> {
    if msg.sensed_data.len() > check.max_detections {
        return Err(DropReason::TooManyDetections);
    }
    if msg.header.frame_id != check.base_frame {
        return Err(DropReason::DetectionUnexpectedFrame);
    }
    let sp = &msg.sensor_pose_on_robot;
    if !finite_pose(sp) {
        return Err(DropReason::BadSensorPose);
    }
    let mount = SensorMount {
        x_m: sp.position.x,
        y_m: sp.position.y,
        yaw_rad: sp.orientation.yaw(),
    };
    let usable = |v: f64| v.is_finite() && v > 0.0;
    let (noise, noise_fallback) = match check.noise_override {
        Some(n) => (n, false),
        None if usable(msg.sensor_std_range) && usable(msg.sensor_std_yaw) => (
            ObservationNoiseStd {
                range_m: msg.sensor_std_range,
                bearing_rad: msg.sensor_std_yaw,
            },
            false,
        ),
        None => (check.fallback_noise, true),
    };

    let mut problems: Vec<Option<DropReason>> =
        msg.sensed_data.iter().map(detection_problem).collect();
    let mut id_count: HashMap<i32, usize> = HashMap::new();
    for (d, p) in msg.sensed_data.iter().zip(&problems) {
        if p.is_none() && d.id >= 0 {
            *id_count.entry(d.id).or_default() += 1;
        }
    }
    for (d, p) in msg.sensed_data.iter().zip(problems.iter_mut()) {
        if p.is_none() && d.id >= 0 && id_count[&d.id] > 1 {
            *p = Some(DropReason::DuplicateId);
        }
    }
    let mut dropped = Vec::new();
    let mut observations = Vec::with_capacity(msg.sensed_data.len());
    for (i, (d, p)) in msg.sensed_data.iter().zip(problems).enumerate() {
        match p {
            Some(reason) => dropped.push((i, reason)),
            None => observations.push(Observation {
                range_m: d.range,
                bearing_rad: d.yaw,
                id: u32::try_from(d.id).ok(),
            }),
        }
    }
    Ok(ConvertedDetections {
        batch: DetectionBatch {
            stamp_ns: stamp_ns(&msg.header.stamp),
            observations,
            sensor: SensorSetup { mount, noise },
        },
        dropped,
        noise_fallback,
    })
}

/// Checks and converts an odometry message: `header.frame_id` must be `odom_frame`,
/// `child_frame_id` `base_frame`; the pose (position, quaternion), `twist.linear.x` and
/// `twist.angular.z` must be finite and the quaternion non-zero.
pub fn odometry_from_msg(
    msg: &Odometry,
    odom_frame: &str,
    base_frame: &str,
) -> Result<OdometrySample, DropReason> {
    if msg.header.frame_id != odom_frame || msg.child_frame_id != base_frame {
        return Err(DropReason::OdometryUnexpectedFrame);
    }
    let pose = &msg.pose.pose;
    let twist = &msg.twist.twist;
    if !(finite_pose(pose) && twist.linear.x.is_finite() && twist.angular.z.is_finite()) {
        return Err(DropReason::OdometryNonFinite);
    }
    Ok(OdometrySample {
        stamp_ns: stamp_ns(&msg.header.stamp),
        pose: [pose.position.x, pose.position.y, pose.orientation.yaw()],
        v_mps: twist.linear.x,
        omega_radps: twist.angular.z,
    })
}

/// The 6×6 row-major pose covariance (x y z rotX rotY rotZ) of a planar `[x, y, θ]`
/// covariance: rows/columns 0, 1, 5, and [`PLANAR_VARIANCE`] for z, roll, pitch.
pub fn pose_covariance_6x6(p: &Matrix3<f64>) -> [f64; 36] {
    const AT: [usize; 3] = [0, 1, 5];
    let mut out = [0.0; 36];
    for i in 0..3 {
        for j in 0..3 {
            out[AT[i] * 6 + AT[j]] = p[(i, j)];
        }
    }
    for k in [2, 3, 4] {
        out[k * 6 + k] = PLANAR_VARIANCE;
    }
    out
}

/// The robot pose estimate as `geometry_msgs/PoseWithCovarianceStamped` in `frame`.
pub fn pose_msg(filter: &EkfSlam, stamp: Time, frame: &str) -> PoseWithCovarianceStamped {
    let [x, y, theta] = filter.pose();
    PoseWithCovarianceStamped {
        header: Header::new(stamp, frame),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(x, y, theta),
            covariance: pose_covariance_6x6(&filter.pose_covariance()),
        },
    }
}

/// The last `max_len` estimated poses, for `nav_msgs/Path`.
#[derive(Debug, Clone)]
pub struct PathBuffer {
    max_len: usize,
    poses: VecDeque<PoseStamped>,
}

impl PathBuffer {
    /// An empty path keeping at most `max_len` (≥ 1) poses.
    pub fn new(max_len: usize) -> PathBuffer {
        PathBuffer {
            max_len: max_len.max(1),
            poses: VecDeque::new(),
        }
    }

    /// Appends a pose (dropping the oldest beyond `max_len`); a pose with the same stamp as
    /// the last one replaces it.
    pub fn push(&mut self, stamp: Time, frame: &str, pose: [f64; 3]) {
        let p = PoseStamped {
            header: Header::new(stamp, frame),
            pose: Pose::from_xy_yaw(pose[0], pose[1], pose[2]),
        };
        if self.poses.back().is_some_and(|b| b.header.stamp == stamp) {
            self.poses.pop_back();
        }
        self.poses.push_back(p);
        while self.poses.len() > self.max_len {
            self.poses.pop_front();
        }
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// No pose yet?
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// The message, stamped with the newest pose's stamp.
    pub fn to_msg(&self, frame: &str) -> Path {
        let stamp = self.poses.back().map_or(Time::ZERO, |p| p.header.stamp);
        Path {
            header: Header::new(stamp, frame),
            poses: self.poses.iter().cloned().collect(),
        }
    }
}

/// Size limits of the landmark markers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerStyle {
    /// ID labels for at most this many landmarks (the first ones in state order).
    pub max_labels: usize,
    /// Segments per 95 % ellipse (≥ 8) ...
    pub ellipse_segments: usize,
    /// ... reduced (down to 8) so that all ellipses together have at most this many points.
    pub ellipse_point_budget: usize,
}

/// Marker namespace of the means (one `SPHERE_LIST`, id 0).
pub const NS_MEANS: &str = "landmark_means";
/// Marker namespace of the ellipses (one `LINE_LIST`, id 0).
pub const NS_ELLIPSES: &str = "landmark_ellipses";
/// Marker namespace of the ID labels (`TEXT_VIEW_FACING`, id = state index).
pub const NS_LABELS: &str = "landmark_labels";

/// Marker namespace of the bearing-only hypotheses' means (one `SPHERE_LIST`, id 0, each
/// point's alpha grows with its hypothesis weight).
pub const NS_HYPOTHESES: &str = "landmark_hypotheses";
/// Marker namespace of the hypotheses' 95 % ellipses (one `LINE_LIST`, id 0).
pub const NS_HYPOTHESIS_ELLIPSES: &str = "landmark_hypothesis_ellipses";

/// Segments per ellipse for `n` landmarks under `style`.
pub fn ellipse_segments_for(style: &MarkerStyle, n: usize) -> usize {
    let wanted = style.ellipse_segments.max(8);
    if n == 0 {
        return wanted;
    }
    (style.ellipse_point_budget / (2 * n)).clamp(8, wanted)
}

/// Points on the 95 % ellipse of a landmark (closed: `segments + 1` points, first = last).
pub fn ellipse_points(l: &LandmarkView, segments: usize) -> Vec<Point> {
    let (a, b, c) = (
        l.covariance[(0, 0)],
        0.5 * (l.covariance[(0, 1)] + l.covariance[(1, 0)]),
        l.covariance[(1, 1)],
    );
    // Eigen-decomposition of [[a, b], [b, c]]: λ = m ± r, major axis at φ.
    let m = 0.5 * (a + c);
    let r = (0.25 * (a - c).powi(2) + b * b).sqrt();
    let phi = 0.5 * (2.0 * b).atan2(a - c);
    let k = CHI2_2DOF_95.sqrt();
    let sane = |v: f64| if v.is_finite() { v.max(0.0) } else { 0.0 };
    let (s1, s2) = (k * sane(m + r).sqrt(), k * sane(m - r).sqrt());
    let (sp, cp) = if phi.is_finite() {
        phi.sin_cos()
    } else {
        (0.0, 1.0)
    };
    (0..=segments)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / segments as f64;
            let (u, v) = (s1 * t.cos(), s2 * t.sin());
            Point::new(l.x_m + cp * u - sp * v, l.y_m + sp * u + cp * v, 0.0)
        })
        .collect()
}

fn marker(header: &Header, ns: &str, id: i32, type_: i32) -> Marker {
    Marker {
        header: header.clone(),
        ns: ns.to_owned(),
        id,
        type_,
        action: Marker::ADD,
        pose: Pose::default(),
        lifetime: Duration::ZERO,
        ..Marker::default()
    }
}

/// The landmark map for RViz: a `DELETEALL` first when the map has fewer landmarks than at
/// the previous publication (`previous_count`) or is empty, then one `SPHERE_LIST` of the
/// means, one `LINE_LIST` of all 95 % ellipses and a `TEXT_VIEW_FACING` ID label per
/// landmark for the first `max_labels` of them. With 1000 landmarks and the default style
/// that is 3 + 100 markers and ≈ 20 000 points (< 0.6 MB).
pub fn landmark_markers(
    landmarks: &[LandmarkView],
    stamp: Time,
    frame: &str,
    style: &MarkerStyle,
    previous_count: usize,
) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let mut markers = Vec::new();
    if landmarks.len() < previous_count || landmarks.is_empty() {
        let mut clear = marker(&header, "", 0, Marker::SPHERE_LIST);
        clear.action = Marker::DELETEALL;
        markers.push(clear);
    }
    if landmarks.is_empty() {
        return MarkerArray { markers };
    }
    let mut means = marker(&header, NS_MEANS, 0, Marker::SPHERE_LIST);
    means.scale = Vector3::new(0.2, 0.2, 0.2);
    means.color = ColorRGBA::new(0.1, 0.4, 1.0, 1.0);
    means.points = landmarks
        .iter()
        .map(|l| Point::new(l.x_m, l.y_m, 0.0))
        .collect();
    markers.push(means);

    let segments = ellipse_segments_for(style, landmarks.len());
    let mut ellipses = marker(&header, NS_ELLIPSES, 0, Marker::LINE_LIST);
    ellipses.scale = Vector3::new(0.03, 0.0, 0.0);
    ellipses.color = ColorRGBA::new(0.1, 0.4, 1.0, 0.8);
    ellipses.points = Vec::with_capacity(2 * segments * landmarks.len());
    for l in landmarks {
        let pts = ellipse_points(l, segments);
        for w in pts.windows(2) {
            ellipses.points.push(w[0]);
            ellipses.points.push(w[1]);
        }
    }
    markers.push(ellipses);

    for (i, l) in landmarks.iter().take(style.max_labels).enumerate() {
        let mut label = marker(&header, NS_LABELS, i as i32, Marker::TEXT_VIEW_FACING);
        label.pose = Pose::from_xy_yaw(l.x_m, l.y_m + 0.35, 0.0);
        label.scale = Vector3::new(0.0, 0.0, 0.3);
        label.color = ColorRGBA::new(1.0, 1.0, 1.0, 1.0);
        label.text = l.id.to_string();
        markers.push(label);
    }
    MarkerArray { markers }
}

/// Live bearing-only hypotheses (the cone of the undelayed initialization, and its
/// pruning) in their own namespaces, to append after [`landmark_markers`]. With none left,
/// `DELETE`s of the two markers when some were shown before (`had_before`), else nothing.
pub fn hypothesis_markers(
    hypotheses: &[HypothesisView],
    stamp: Time,
    frame: &str,
    style: &MarkerStyle,
    had_before: bool,
) -> Vec<Marker> {
    let header = Header::new(stamp, frame);
    if hypotheses.is_empty() {
        if !had_before {
            return Vec::new();
        }
        return [NS_HYPOTHESES, NS_HYPOTHESIS_ELLIPSES]
            .into_iter()
            .map(|ns| {
                let mut m = marker(&header, ns, 0, Marker::SPHERE_LIST);
                m.action = Marker::DELETE;
                m
            })
            .collect();
    }
    let mut means = marker(&header, NS_HYPOTHESES, 0, Marker::SPHERE_LIST);
    means.scale = Vector3::new(0.15, 0.15, 0.15);
    means.color = ColorRGBA::new(1.0, 0.6, 0.1, 1.0);
    means.points = hypotheses
        .iter()
        .map(|h| Point::new(h.x_m, h.y_m, 0.0))
        .collect();
    means.colors = hypotheses
        .iter()
        .map(|h| {
            let w = if h.weight.is_finite() {
                h.weight.clamp(0.0, 1.0)
            } else {
                0.0
            };
            ColorRGBA::new(1.0, 0.6, 0.1, (0.25 + 0.75 * w) as f32)
        })
        .collect();
    let segments = ellipse_segments_for(style, hypotheses.len());
    let mut ellipses = marker(&header, NS_HYPOTHESIS_ELLIPSES, 0, Marker::LINE_LIST);
    ellipses.scale = Vector3::new(0.02, 0.0, 0.0);
    ellipses.color = ColorRGBA::new(1.0, 0.6, 0.1, 0.7);
    for h in hypotheses {
        let view = LandmarkView {
            id: h.landmark_id,
            x_m: h.x_m,
            y_m: h.y_m,
            covariance: h.covariance,
            observations: h.observations,
        };
        for w in ellipse_points(&view, segments).windows(2) {
            ellipses.points.push(w[0]);
            ellipses.points.push(w[1]);
        }
    }
    vec![means, ellipses]
}

/// `slam/associations` of one applied scan: each detection's outcome and landmark, in
/// detection order, and the map-management events of the update.
pub fn associations_msg(
    report: &ScanReport,
    events: &MapEvents,
    stamp: Time,
    frame: &str,
) -> Associations {
    let n = report.outcomes.len();
    let mut a = Associations {
        header: Header::new(stamp, frame),
        outcomes: Vec::with_capacity(n),
        landmark_ids: Vec::with_capacity(n),
        reject_reasons: Vec::with_capacity(n),
        confirmed_ids: events.confirmed.iter().map(|&id| id as i32).collect(),
        removed_ids: events.removed.iter().map(|&id| id as i32).collect(),
    };
    for o in &report.outcomes {
        let (outcome, id, reason) = match *o {
            ObservationOutcome::Updated { landmark_id } => {
                (Associations::UPDATED, landmark_id as i32, "")
            }
            ObservationOutcome::Initialized { landmark_id } => {
                (Associations::INITIALIZED, landmark_id as i32, "")
            }
            ObservationOutcome::Ignored { landmark_id } => {
                (Associations::IGNORED, landmark_id as i32, "")
            }
            ObservationOutcome::Rejected { reason } => {
                (Associations::REJECTED, -1, reason.as_str())
            }
        };
        a.outcomes.push(outcome);
        a.landmark_ids.push(id);
        a.reject_reasons.push(reason.to_owned());
    }
    a
}

/// The joint state as `ekf_slam_msgs/SlamState`: the full covariance while the map has at
/// most `full_max_landmarks` landmarks, else the block layout.
pub fn slam_state(
    filter: &EkfSlam,
    stamp: Time,
    frame: &str,
    full_max_landmarks: usize,
) -> SlamState {
    let header = Header::new(stamp, frame);
    let ids: Vec<i32> = filter
        .landmark_ids()
        .map(|id| i32::try_from(id).unwrap_or(i32::MAX))
        .collect();
    // Robot and point landmarks only: live bearing-only hypotheses have no map ID yet and
    // are shown as markers; dropping their rows and columns is their exact marginal.
    let idx = filter.point_state_indices();
    let all = filter.mean();
    let mean: Vec<f64> = idx.iter().map(|&i| all[i]).collect();
    let p = |i: usize, j: usize| filter.covariance_at(idx[i], idx[j]);
    let built = if ids.len() <= full_max_landmarks {
        SlamState::full_from_fn(header, ids, mean, p)
    } else {
        SlamState::blocks_from_fn(header, ids, mean, p)
    };
    built.expect("ids, mean and covariance come from the same index list")
}

/// REP-105 `map → odom` from the estimated `map → base` pose and the odometry's
/// `odom → base` pose at the same time: `T_map_odom = T_map_base · T_odom_base⁻¹`.
pub fn map_to_odom(map_base: [f64; 3], odom_base: [f64; 3]) -> [f64; 3] {
    let theta = wrap_angle(map_base[2] - odom_base[2]);
    let (s, c) = theta.sin_cos();
    [
        map_base[0] - (c * odom_base[0] - s * odom_base[1]),
        map_base[1] - (s * odom_base[0] + c * odom_base[1]),
        theta,
    ]
}

/// A `/tf` message with the one transform `parent → child` = `pose`.
pub fn tf_message(stamp: Time, parent: &str, child: &str, pose: [f64; 3]) -> TFMessage {
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(stamp, parent),
            child_frame_id: child.to_owned(),
            transform: Transform {
                translation: Vector3::new(pose[0], pose[1], 0.0),
                rotation: Quaternion::from_yaw(pose[2]),
            },
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion_model::MotionInput;
    use msgs::geometry_msgs::Point as P;
    use nalgebra::Matrix2;

    #[test]
    fn associations_carry_outcome_landmark_and_reason_per_detection() {
        use crate::filter::RejectReason;
        let report = ScanReport {
            outcomes: vec![
                ObservationOutcome::Updated { landmark_id: 4 },
                ObservationOutcome::Rejected {
                    reason: RejectReason::UnsupportedLoopClosure,
                },
                ObservationOutcome::Initialized { landmark_id: 9 },
                ObservationOutcome::Ignored { landmark_id: 2 },
            ],
            nis: None,
            nis_dof: 0,
        };
        let events = MapEvents {
            tentative: vec![9],
            confirmed: vec![3],
            removed: vec![5, 6],
        };
        let a = associations_msg(&report, &events, Time::from_nanos(1_500_000_000), "map");
        a.validate().unwrap();
        assert_eq!(a.header.stamp, Time::from_nanos(1_500_000_000));
        assert_eq!(
            a.outcomes,
            vec![
                Associations::UPDATED,
                Associations::REJECTED,
                Associations::INITIALIZED,
                Associations::IGNORED
            ]
        );
        assert_eq!(a.landmark_ids, vec![4, -1, 9, 2]);
        assert_eq!(
            a.reject_reasons,
            vec!["", "unsupported_loop_closure", "", ""]
        );
        assert_eq!((a.confirmed_ids, a.removed_ids), (vec![3], vec![5, 6]));
    }

    fn check() -> DetectionCheck {
        DetectionCheck {
            base_frame: "base_link".into(),
            max_detections: 5,
            noise_override: None,
            fallback_noise: ObservationNoiseStd {
                range_m: 0.5,
                bearing_rad: 0.05,
            },
        }
    }

    fn det(range: f64, yaw: f64, id: i32) -> SingleRangeBearingObservation {
        SingleRangeBearingObservation {
            range,
            yaw,
            pitch: 0.0,
            id,
        }
    }

    fn msg(data: Vec<SingleRangeBearingObservation>) -> ObservationRangeBearing {
        ObservationRangeBearing {
            header: Header::new(
                Time {
                    sec: 3,
                    nanosec: 250_000_000,
                },
                "base_link",
            ),
            sensor_pose_on_robot: Pose {
                position: P::new(0.2, -0.1, 0.5),
                orientation: Quaternion::from_yaw(0.3),
            },
            sensor_std_range: 0.1,
            sensor_std_yaw: 0.02,
            sensed_data: data,
            ..Default::default()
        }
    }

    #[test]
    fn detections_convert_with_mount_noise_and_ids() {
        let c = detections_from_msg(&msg(vec![det(2.0, 0.5, 4), det(3.0, -1.0, -1)]), &check())
            .unwrap();
        assert!(c.dropped.is_empty() && !c.noise_fallback);
        let b = &c.batch;
        assert_eq!(b.stamp_ns, 3_250_000_000);
        assert_eq!(
            b.observations,
            vec![
                Observation {
                    range_m: 2.0,
                    bearing_rad: 0.5,
                    id: Some(4)
                },
                Observation {
                    range_m: 3.0,
                    bearing_rad: -1.0,
                    id: None
                }
            ]
        );
        assert_eq!((b.sensor.mount.x_m, b.sensor.mount.y_m), (0.2, -0.1));
        assert!((b.sensor.mount.yaw_rad - 0.3).abs() < 1e-15);
        assert_eq!(b.sensor.noise.range_m, 0.1);
        assert_eq!(b.sensor.noise.bearing_rad, 0.02);

        // The parameter override wins; an unusable message σ falls back.
        let mut ck = check();
        ck.noise_override = Some(ObservationNoiseStd {
            range_m: 1.0,
            bearing_rad: 0.1,
        });
        let c = detections_from_msg(&msg(vec![]), &ck).unwrap();
        assert_eq!(c.batch.sensor.noise.range_m, 1.0);
        let mut m = msg(vec![]);
        m.sensor_std_yaw = f64::NAN;
        let c = detections_from_msg(&m, &check()).unwrap();
        assert!(c.noise_fallback);
        assert_eq!(c.batch.sensor.noise, check().fallback_noise);
        // An identity sensor pose is exactly the zero mount.
        let mut m = msg(vec![]);
        m.sensor_pose_on_robot = Pose::default();
        let mount = detections_from_msg(&m, &check())
            .unwrap()
            .batch
            .sensor
            .mount;
        assert_eq!((mount.x_m, mount.y_m, mount.yaw_rad), (0.0, 0.0, 0.0));
    }

    #[test]
    fn bad_detections_are_dropped_with_reasons() {
        let pi = std::f64::consts::PI;
        let data = vec![
            det(f64::NAN, 0.0, 1),
            det(1.0, f64::INFINITY, 2),
            det(-0.1, 0.0, 3),
            det(1.0, pi + 1e-9, 4),
            det(1.0, -pi, 5),
        ];
        let c = detections_from_msg(&msg(data), &check()).unwrap();
        assert_eq!(
            c.dropped,
            vec![
                (0, DropReason::NonFiniteDetection),
                (1, DropReason::NonFiniteDetection),
                (2, DropReason::NegativeRange),
                (3, DropReason::BearingOutOfRange)
            ]
        );
        assert_eq!(c.batch.observations.len(), 1);
        assert_eq!(c.batch.observations[0].id, Some(5));

        let c = detections_from_msg(
            &msg(vec![
                det(1.0, 0.0, 7),
                det(2.0, 0.0, -2),
                det(3.0, 0.0, 7),
                det(4.0, 0.0, -1),
                det(5.0, 0.0, -1),
            ]),
            &check(),
        )
        .unwrap();
        assert_eq!(
            c.dropped,
            vec![
                (0, DropReason::DuplicateId),
                (1, DropReason::InvalidId),
                (2, DropReason::DuplicateId)
            ]
        );
        // Several unknown-ID detections are fine.
        assert_eq!(c.batch.observations.len(), 2);

        let mut m = msg(vec![det(1.0, 0.0, 1); 6]);
        assert_eq!(
            detections_from_msg(&m, &check()),
            Err(DropReason::TooManyDetections)
        );
        m.sensed_data.truncate(1);
        m.header.frame_id = "laser".into();
        assert_eq!(
            detections_from_msg(&m, &check()),
            Err(DropReason::DetectionUnexpectedFrame)
        );
        m.header.frame_id = "base_link".into();
        m.sensor_pose_on_robot.orientation = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(
            detections_from_msg(&m, &check()),
            Err(DropReason::BadSensorPose)
        );
        m.sensor_pose_on_robot = Pose::default();
        m.sensor_pose_on_robot.position.x = f64::NAN;
        assert_eq!(
            detections_from_msg(&m, &check()),
            Err(DropReason::BadSensorPose)
        );
    }

    #[test]
    fn odometry_checks() {
        let mut o = Odometry {
            header: Header::new(Time { sec: 1, nanosec: 5 }, "odom"),
            child_frame_id: "base_link".into(),
            ..Default::default()
        };
        o.pose.pose = Pose::from_xy_yaw(1.0, 2.0, -0.5);
        o.twist.twist.linear.x = 0.7;
        o.twist.twist.angular.z = -0.1;
        let s = odometry_from_msg(&o, "odom", "base_link").unwrap();
        assert_eq!(s.stamp_ns, 1_000_000_005);
        assert_eq!(
            (s.pose[0], s.pose[1], s.v_mps, s.omega_radps),
            (1.0, 2.0, 0.7, -0.1)
        );
        assert!((s.pose[2] + 0.5).abs() < 1e-15);
        assert_eq!(
            odometry_from_msg(&o, "odom", "base_footprint"),
            Err(DropReason::OdometryUnexpectedFrame)
        );
        o.twist.twist.angular.z = f64::NAN;
        assert_eq!(
            odometry_from_msg(&o, "odom", "base_link"),
            Err(DropReason::OdometryNonFinite)
        );
    }

    fn filter() -> EkfSlam {
        let cfg = crate::node::params::default_filter_config();
        let mut f = EkfSlam::new(&cfg, [1.0, 2.0, 0.5]).unwrap();
        f.predict(&MotionInput::Odometry {
            ds_m: 0.5,
            dtheta_rad: 0.1,
            dt_s: 1.0,
        })
        .unwrap();
        f.update(&[
            Observation {
                range_m: 2.0,
                bearing_rad: 0.3,
                id: Some(10),
            },
            Observation {
                range_m: 3.0,
                bearing_rad: -0.6,
                id: Some(3),
            },
        ])
        .unwrap();
        f
    }

    #[test]
    fn pose_covariance_layout() {
        let f = filter();
        let m = pose_msg(&f, Time { sec: 2, nanosec: 0 }, "map");
        assert_eq!(m.header.frame_id, "map");
        let c = m.pose.covariance;
        let p = f.pose_covariance();
        assert_eq!(c[0], p[(0, 0)]);
        assert_eq!(c[1], p[(0, 1)]);
        assert_eq!(c[5], p[(0, 2)]);
        assert_eq!(c[6 + 5], p[(1, 2)]);
        assert_eq!(c[5 * 6], p[(2, 0)]);
        assert_eq!(c[35], p[(2, 2)]);
        assert_eq!([c[14], c[21], c[28]], [PLANAR_VARIANCE; 3]);
        for i in 0..6 {
            for j in 0..6 {
                assert_eq!(c[i * 6 + j], c[j * 6 + i]);
                if i != j && (i == 2 || i == 3 || i == 4) {
                    assert_eq!(c[i * 6 + j], 0.0);
                }
            }
        }
        let [x, y, th] = f.pose();
        assert_eq!((m.pose.pose.position.x, m.pose.pose.position.y), (x, y));
        assert!((m.pose.pose.orientation.yaw() - th).abs() < 1e-12);
    }

    #[test]
    fn slam_state_layouts() {
        let f = filter();
        let s = slam_state(&f, Time::ZERO, "map", 50);
        assert_eq!(s.covariance_layout, SlamState::COVARIANCE_FULL);
        assert_eq!(s.landmark_ids, vec![10, 3]);
        assert_eq!(s.mean, f.mean());
        assert_eq!(s.covariance_entry(3, 6), Some(f.covariance_at(3, 6)));
        let b = slam_state(&f, Time::ZERO, "map", 1);
        assert_eq!(b.covariance_layout, SlamState::COVARIANCE_BLOCKS);
        assert_eq!(b.covariance.len(), 9 + 10 * 2);
        assert_eq!(
            b.robot_landmark_covariance(1),
            s.robot_landmark_covariance(1)
        );
        assert_eq!(b.landmark_covariance(0), s.landmark_covariance(0));
    }

    #[test]
    fn markers_are_compact_and_clear_on_shrink() {
        let f = filter();
        let lms: Vec<_> = f.landmarks().collect();
        let style = MarkerStyle {
            max_labels: 1,
            ellipse_segments: 24,
            ellipse_point_budget: 20_000,
        };
        let a = landmark_markers(&lms, Time::ZERO, "map", &style, 0);
        assert_eq!(a.markers.len(), 3);
        assert_eq!(a.markers[0].type_, Marker::SPHERE_LIST);
        assert_eq!(a.markers[0].ns, NS_MEANS);
        assert_eq!(a.markers[0].points.len(), 2);
        assert_eq!(a.markers[1].type_, Marker::LINE_LIST);
        assert_eq!(a.markers[1].points.len(), 2 * 24 * 2);
        assert_eq!(a.markers[2].type_, Marker::TEXT_VIEW_FACING);
        assert_eq!(a.markers[2].text, "10");
        assert!(a.markers.iter().all(|m| m.header.frame_id == "map"));
        let shrunk = landmark_markers(&lms[..1], Time::ZERO, "map", &style, 2);
        assert_eq!(shrunk.markers[0].action, Marker::DELETEALL);
        let empty = landmark_markers(&[], Time::ZERO, "map", &style, 0);
        assert_eq!(empty.markers.len(), 1);
        assert_eq!(empty.markers[0].action, Marker::DELETEALL);
        // 1000 landmarks stay within the point budget.
        assert_eq!(ellipse_segments_for(&style, 1000), 10);
        assert_eq!(ellipse_segments_for(&style, 100_000), 8);
    }

    #[test]
    fn slam_state_of_a_bearing_only_filter_leaves_hypotheses_out() {
        let mut cfg = crate::workload::bench_config(crate::config::AssociationMode::Known);
        cfg.measurement = crate::config::MeasurementKind::BearingOnly;
        let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
        let obs = |id| Observation {
            range_m: 0.0,
            bearing_rad: 0.3,
            id: Some(id),
        };
        f.update(&[obs(1)]).unwrap();
        assert!(
            f.hypothesis_count() > 1,
            "the first sighting opens hypotheses"
        );
        assert_eq!(f.landmark_count(), 0);
        let s = slam_state(&f, Time::ZERO, "map", 50);
        assert_eq!(s.mean.len(), 3);
        assert!(s.landmark_ids.is_empty());
        assert_eq!(s.covariance.len(), 9);
    }

    #[test]
    fn hypotheses_have_their_own_namespace_and_vanish_when_pruned() {
        use crate::bearing_only::PendingKind;
        let h = |w: f64, x: f64| HypothesisView {
            landmark_id: 3,
            weight: w,
            x_m: x,
            y_m: 1.0,
            covariance: nalgebra::Matrix2::new(0.2, 0.0, 0.0, 0.05),
            observations: 1,
            kind: PendingKind::Range {
                index: 0,
                initial_range_m: x,
                initial_sigma_m: 0.3 * x,
            },
        };
        let style = MarkerStyle {
            max_labels: 1,
            ellipse_segments: 24,
            ellipse_point_budget: 20_000,
        };
        let live = hypothesis_markers(
            &[h(0.7, 2.0), h(0.3, 6.0)],
            Time::ZERO,
            "map",
            &style,
            false,
        );
        assert_eq!(live.len(), 2);
        assert_eq!(live[0].ns, NS_HYPOTHESES);
        assert_eq!(live[0].points.len(), 2);
        assert_eq!(live[0].colors.len(), 2);
        assert!(
            live[0].colors[0].a > live[0].colors[1].a,
            "heavier is more opaque"
        );
        assert_eq!(live[1].ns, NS_HYPOTHESIS_ELLIPSES);
        assert_eq!(live[1].points.len(), 2 * 24 * 2);
        let gone = hypothesis_markers(&[], Time::ZERO, "map", &style, true);
        assert_eq!(gone.len(), 2);
        assert!(gone.iter().all(|m| m.action == Marker::DELETE));
        assert!(hypothesis_markers(&[], Time::ZERO, "map", &style, false).is_empty());
    }

    #[test]
    fn ellipse_is_the_95_percent_contour() {
        let l = LandmarkView {
            id: 1,
            x_m: 1.0,
            y_m: -1.0,
            covariance: Matrix2::new(0.5, 0.2, 0.2, 0.3),
            observations: 1,
        };
        let inv = l.covariance.try_inverse().unwrap();
        let pts = ellipse_points(&l, 24);
        assert_eq!(pts.len(), 25);
        for p in &pts {
            let d = nalgebra::Vector2::new(p.x - 1.0, p.y + 1.0);
            let m = (d.transpose() * inv * d)[(0, 0)];
            assert!((m - CHI2_2DOF_95).abs() < 1e-9, "{m}");
        }
        // A degenerate covariance gives points, not NaN.
        let mut z = l;
        z.covariance = Matrix2::zeros();
        assert!(ellipse_points(&z, 8)
            .iter()
            .all(|p| p.x == 1.0 && p.y == -1.0));
    }

    #[test]
    fn map_to_odom_composes_with_odometry() {
        let map_base = [2.0, 1.0, 0.8];
        let odom_base = [0.5, -0.3, -0.4];
        let t = map_to_odom(map_base, odom_base);
        // T_map_odom · T_odom_base must give T_map_base.
        let (s, c) = t[2].sin_cos();
        let x = t[0] + c * odom_base[0] - s * odom_base[1];
        let y = t[1] + s * odom_base[0] + c * odom_base[1];
        let th = wrap_angle(t[2] + odom_base[2]);
        assert!((x - 2.0).abs() < 1e-12 && (y - 1.0).abs() < 1e-12 && (th - 0.8).abs() < 1e-12);
        let tf = tf_message(Time::ZERO, "map", "odom", t);
        assert_eq!(tf.transforms[0].header.frame_id, "map");
        assert_eq!(tf.transforms[0].child_frame_id, "odom");
    }

    #[test]
    fn path_is_bounded() {
        let mut p = PathBuffer::new(3);
        for k in 0..5 {
            p.push(Time { sec: k, nanosec: 0 }, "map", [k as f64, 0.0, 0.0]);
        }
        p.push(Time { sec: 4, nanosec: 0 }, "map", [9.0, 0.0, 0.0]);
        let m = p.to_msg("map");
        assert_eq!(m.poses.len(), 3);
        assert_eq!(m.poses[0].pose.position.x, 2.0);
        assert_eq!(m.poses[2].pose.position.x, 9.0);
        assert_eq!(m.header.stamp, Time { sec: 4, nanosec: 0 });
    }
}
