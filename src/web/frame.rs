//! What the page draws, as one JSON object per update ([`Frame`]), and the plain model that
//! builds it from the nodes' messages ([`ViewModel`]). No DDS and no I/O here: the bridge
//! feeds messages in, the server sends [`Frame`]s out, and the tests below drive it with
//! hand-made messages.
//!
//! Truth and belief are kept in separate parts of the frame ([`Truth`], [`Belief`]) so that
//! the page cannot mix them up: truth exists only when the simulator's `ground_truth/*`
//! topics do.

use msgs::ekf_slam_msgs::{EvaluationState, SlamState, UpdateDetails};
use msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry;
use msgs::visualization_msgs::{Marker, MarkerArray};
use serde::Serialize;

/// χ²₂(0.95): the squared Mahalanobis radius of a planar 95 % contour.
pub const CHI2_2_95: f64 = 5.991_464_547_107_979;

/// Points kept per trajectory; older points are thinned to every other one beyond this, so
/// a long run stays a bounded frame.
pub const MAX_PATH_POINTS: usize = 4000;

/// Samples kept in the NEES and NIS sparklines.
pub const MAX_SERIES: usize = 2000;

/// A 95 % contour of a 2×2 covariance: semi-axes and the major axis' angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ellipse {
    /// Semi-major axis, m.
    pub a: f64,
    /// Semi-minor axis, m.
    pub b: f64,
    /// Angle of the major axis from +x, rad.
    pub angle: f64,
}

impl Ellipse {
    /// The contour `xᵀ P⁻¹ x = χ²₂(0.95)` of the symmetric `[[pxx, pxy], [pxy, pyy]]`;
    /// `None` when it is not finite. A slightly negative eigenvalue (rounding) becomes a
    /// zero axis rather than a NaN.
    pub fn of_covariance(pxx: f64, pxy: f64, pyy: f64) -> Option<Ellipse> {
        if !(pxx.is_finite() && pxy.is_finite() && pyy.is_finite()) {
            return None;
        }
        let mean = 0.5 * (pxx + pyy);
        let half_diff = 0.5 * (pxx - pyy);
        let r = half_diff.hypot(pxy);
        let (l1, l2) = (mean + r, mean - r);
        Some(Ellipse {
            a: (CHI2_2_95 * l1.max(0.0)).sqrt(),
            b: (CHI2_2_95 * l2.max(0.0)).sqrt(),
            angle: 0.5 * (2.0 * pxy).atan2(pxx - pyy),
        })
    }
}

/// A landmark as the simulator places it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrueLandmark {
    /// Landmark ID (the label `L<id>` of `ground_truth/landmarks`); `None` without label.
    pub id: Option<i32>,
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
}

/// Evaluator truth: only present when `ground_truth/*` is published.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Truth {
    /// Last true pose `[x, y, θ]`.
    pub pose: Option<[f64; 3]>,
    /// Its stamp, s.
    pub stamp_s: Option<f64>,
    /// True trajectory.
    pub path: Vec<[f64; 2]>,
    /// True landmarks.
    pub landmarks: Vec<TrueLandmark>,
}

/// A mapped landmark of the belief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeliefLandmark {
    /// Map ID.
    pub id: i32,
    /// Estimated position, m.
    pub x: f64,
    /// Estimated position, m.
    pub y: f64,
    /// 95 % contour of its 2×2 marginal.
    pub ellipse: Option<Ellipse>,
}

/// The estimator's belief.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Belief {
    /// Estimated pose `[x, y, θ]` (`slam/pose`).
    pub pose: Option<[f64; 3]>,
    /// Its stamp, s.
    pub stamp_s: Option<f64>,
    /// 95 % contour of the position.
    pub ellipse: Option<Ellipse>,
    /// Standard deviation of the heading, rad.
    pub heading_sigma_rad: Option<f64>,
    /// Trajectory of the estimates as they were published (later corrections do not move
    /// the old points).
    pub path: Vec<[f64; 2]>,
    /// Mapped landmarks (`slam/state`).
    pub landmarks: Vec<BeliefLandmark>,
    /// Stamp of that state, s.
    pub state_stamp_s: Option<f64>,
    /// Dead-reckoned trajectory (`odom`), for comparison.
    pub odometry_path: Vec<[f64; 2]>,
}

/// One detection of the last scan, placed in the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ray {
    /// Detection ID (−1 when withheld).
    pub id: i32,
    /// Measured range, m.
    pub range: f64,
    /// Measured bearing in the sensor frame, rad.
    pub bearing: f64,
    /// Sensor position in the map, m.
    pub from: [f64; 2],
    /// Measured end point in the map, m.
    pub to: [f64; 2],
}

/// The sensor: its range and the last scan.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Sensor {
    /// Maximum sensing distance from the detections messages, m (0 = not stated).
    pub max_range_m: f64,
    /// Stamp of the last scan, s.
    pub stamp_s: Option<f64>,
    /// `true` when the rays start at the true pose (truth exists), `false` when at the
    /// estimate.
    pub from_truth: bool,
    /// The scan's detections.
    pub rays: Vec<Ray>,
}

/// The evaluator's last row (`evaluation`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Stamp of the evaluated estimate, s.
    pub stamp_s: f64,
    /// Distance between true and estimated position, m.
    pub position_error_m: f64,
    /// Wrapped heading error, degrees.
    pub heading_error_deg: f64,
    /// RMS error of the mapped landmarks after matching, m.
    pub map_rms_m: f64,
    /// Landmarks initialized.
    pub landmarks_mapped: u32,
    /// Landmarks in the world.
    pub landmarks_total: u32,
    /// Pose NEES.
    pub pose_nees: f64,
    /// Wrong associations so far.
    pub wrong_associations: u32,
}

/// One detection of the last update (`slam/update`); matrices row-major.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionInspection {
    /// `updated`, `initialized`, `ignored` or `rejected`.
    pub outcome: &'static str,
    /// Map ID (−1 when rejected).
    pub id: i32,
    /// Why it was rejected (empty otherwise).
    pub reject_reason: String,
    /// Measured `[r, β]`.
    pub measured: [f64; 2],
    /// Predicted `h(x)`.
    pub predicted: [f64; 2],
    /// Innovation `z − h(x)`, bearing wrapped.
    pub innovation: [f64; 2],
    /// `S` (2×2).
    pub s: [f64; 4],
    /// `R` (2×2).
    pub r: [f64; 4],
    /// NIS of this detection.
    pub nis: f64,
    /// `∂h/∂(x, y, θ)` (2×3).
    pub h_robot: [f64; 6],
    /// `∂h/∂(Lx, Ly)` (2×2).
    pub h_landmark: [f64; 4],
    /// Gain rows of the robot (3×2).
    pub gain_robot: [f64; 6],
    /// Gain rows of the landmark (2×2).
    pub gain_landmark: [f64; 4],
    /// A new landmark's position.
    pub landmark_position: [f64; 2],
    /// A new landmark's created `P_LL` (2×2).
    pub landmark_covariance: [f64; 4],
}

/// The last scan update.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// Stamp of the detections message, s.
    pub stamp_s: f64,
    /// The filter's linearisation.
    pub jacobians: String,
    /// Batch NIS and its degrees of freedom.
    pub nis: f64,
    /// Degrees of freedom of the batch (0: nothing fused).
    pub nis_dof: u32,
    /// Per detection.
    pub detections: Vec<DetectionInspection>,
}

/// The simulator's step gate as the view knows it.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Controls {
    /// A simulator's `~/step` service is reachable: the page shows the controls.
    pub available: bool,
    /// Paused (`None`: not known yet).
    pub paused: Option<bool>,
    /// The page's play (steps driven by the view) runs at this speed, simulated s per s.
    pub playing: Option<f64>,
    /// The last answer of the simulator, or why a call failed.
    pub status: String,
}

/// Which run of the demo the frames belong to: a new seed starts a new run, and the page
/// starts afresh when the ID changes. Absent when the view is attached to nodes it did not
/// start (`ekf-slam view`), whose seed it cannot change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunInfo {
    /// Increases with every restart.
    pub id: u64,
    /// The simulator's seed, as text: a JavaScript number cannot hold every 64-bit one.
    #[serde(serialize_with = "as_text")]
    pub seed: u64,
}

fn as_text<S: serde::Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// Everything the page shows at one moment.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Frame {
    /// Increases with every frame sent.
    pub seq: u64,
    /// Model time: the latest stamp of the estimate or the truth, s.
    pub time_s: Option<f64>,
    /// Step index of that time (`time_s / dt`), when the step length is known.
    pub step: Option<u64>,
    /// Steps of the run, when known (the demo knows).
    pub total_steps: Option<u64>,
    /// Evaluator truth (`None` without `ground_truth/*`).
    pub truth: Option<Truth>,
    /// The estimate.
    pub belief: Belief,
    /// Sensor range and the last scan.
    pub sensor: Sensor,
    /// The evaluator's last row.
    pub evaluation: Option<Evaluation>,
    /// `[t, NEES]` history.
    pub nees: Vec<[f64; 2]>,
    /// `[t, NIS, dof]` history of the scan updates.
    pub nis: Vec<[f64; 3]>,
    /// The last scan update.
    pub update: Option<Inspection>,
    /// The simulator's gate.
    pub controls: Controls,
    /// Pages connected.
    pub viewers: usize,
    /// Where the view is attached (domain, mode).
    pub source: String,
    /// The demo's run (`None` when attached to a live robot).
    pub run: Option<RunInfo>,
}

/// Accumulates the nodes' messages into the next [`Frame`].
#[derive(Debug, Clone, Default)]
pub struct ViewModel {
    frame: Frame,
    /// Step length, s, when known; else estimated from the pose stamps.
    dt_s: Option<f64>,
    dt_known: bool,
    last_pose_stamp: Option<f64>,
    last_detections: Option<ObservationRangeBearing>,
    changed: bool,
}

fn secs(h: &msgs::std_msgs::Header) -> f64 {
    h.stamp.as_secs_f64()
}

fn push_bounded<T>(v: &mut Vec<T>, item: T, max: usize) {
    v.push(item);
    if v.len() > max {
        // Keep the newest point exactly and every other older one.
        let last = v.len() - 1;
        let mut i = 0;
        v.retain(|_| {
            let keep = i % 2 == 0 || i == last;
            i += 1;
            keep
        });
    }
}

fn arr<const N: usize>(v: &[f64], k: usize) -> [f64; N] {
    let mut out = [f64::NAN; N];
    if let Some(s) = v.get(N * k..N * (k + 1)) {
        out.copy_from_slice(s);
    }
    out
}

impl ViewModel {
    /// A model; `dt_s` and `total_steps` when the caller knows the run (the demo).
    pub fn new(dt_s: Option<f64>, total_steps: Option<u64>, source: String) -> ViewModel {
        ViewModel {
            frame: Frame {
                total_steps,
                source,
                ..Frame::default()
            },
            dt_s: dt_s.filter(|d| *d > 0.0),
            dt_known: dt_s.is_some_and(|d| d > 0.0),
            changed: true,
            ..ViewModel::default()
        }
    }

    /// The sensing radius, m, when the caller knows it before the first scan states it.
    pub fn set_sensor_range(&mut self, max_range_m: f64) {
        if max_range_m.is_finite() && max_range_m > 0.0 {
            self.frame.sensor.max_range_m = max_range_m;
            self.changed = true;
        }
    }

    /// The demo's run these messages belong to.
    pub fn set_run(&mut self, run: RunInfo) {
        self.frame.run = Some(run);
        self.changed = true;
    }

    /// The step length, s: given, or the smallest gap between pose stamps seen so far.
    pub fn dt_s(&self) -> Option<f64> {
        self.dt_s
    }

    /// Something changed since the last [`ViewModel::take_frame`].
    pub fn changed(&self) -> bool {
        self.changed
    }

    fn advance_time(&mut self, t: f64) {
        if self.frame.time_s.is_none_or(|old| t > old) {
            self.frame.time_s = Some(t);
        }
        if let (Some(dt), Some(now)) = (self.dt_s, self.frame.time_s) {
            self.frame.step = Some((now / dt).round().max(0.0) as u64);
        }
        self.changed = true;
    }

    /// `slam/pose`.
    pub fn on_pose(&mut self, m: &PoseWithCovarianceStamped) {
        let t = secs(&m.header);
        let p = &m.pose.pose;
        let pose = [p.position.x, p.position.y, p.orientation.yaw()];
        let c = &m.pose.covariance;
        let b = &mut self.frame.belief;
        b.pose = Some(pose);
        b.stamp_s = Some(t);
        b.ellipse = Ellipse::of_covariance(c[0], c[1], c[7]);
        b.heading_sigma_rad = Some(c[35].max(0.0).sqrt());
        push_bounded(&mut b.path, [pose[0], pose[1]], MAX_PATH_POINTS);
        if !self.dt_known {
            if let Some(prev) = self.last_pose_stamp {
                let d = t - prev;
                if d > 1e-9 && self.dt_s.is_none_or(|old| d < old) {
                    self.dt_s = Some(d);
                }
            }
        }
        self.last_pose_stamp = Some(t);
        self.advance_time(t);
    }

    /// `slam/state`: the mapped landmarks with their marginals.
    pub fn on_state(&mut self, m: &SlamState) {
        if m.validate().is_err() {
            return;
        }
        let b = &mut self.frame.belief;
        b.landmarks = m
            .landmark_ids
            .iter()
            .enumerate()
            .filter_map(|(l, &id)| {
                let [x, y] = m.landmark_position(l)?;
                let ellipse = m
                    .landmark_covariance(l)
                    .and_then(|p| Ellipse::of_covariance(p[0][0], p[0][1], p[1][1]));
                Some(BeliefLandmark { id, x, y, ellipse })
            })
            .collect();
        b.state_stamp_s = Some(secs(&m.header));
        self.changed = true;
    }

    /// `odom`: the dead-reckoned trajectory.
    pub fn on_odometry(&mut self, m: &Odometry) {
        let p = &m.pose.pose.position;
        push_bounded(
            &mut self.frame.belief.odometry_path,
            [p.x, p.y],
            MAX_PATH_POINTS,
        );
        self.changed = true;
    }

    /// `ground_truth/pose`.
    pub fn on_truth_pose(&mut self, m: &PoseStamped) {
        let t = secs(&m.header);
        let p = &m.pose;
        let truth = self.frame.truth.get_or_insert_with(Truth::default);
        truth.pose = Some([p.position.x, p.position.y, p.orientation.yaw()]);
        truth.stamp_s = Some(t);
        push_bounded(
            &mut truth.path,
            [p.position.x, p.position.y],
            MAX_PATH_POINTS,
        );
        self.advance_time(t);
    }

    /// `ground_truth/landmarks`: the sphere list, with the IDs from the `L<id>` labels
    /// (markers in the same order as the points).
    pub fn on_truth_landmarks(&mut self, m: &MarkerArray) {
        let Some(points) = m.markers.iter().find(|k| k.type_ == Marker::SPHERE_LIST) else {
            return;
        };
        let labels: Vec<Option<i32>> = m
            .markers
            .iter()
            .filter(|k| k.type_ == Marker::TEXT_VIEW_FACING)
            .map(|k| k.text.strip_prefix('L').and_then(|s| s.parse().ok()))
            .collect();
        let truth = self.frame.truth.get_or_insert_with(Truth::default);
        truth.landmarks = points
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| TrueLandmark {
                id: labels.get(i).copied().flatten(),
                x: p.x,
                y: p.y,
            })
            .collect();
        self.changed = true;
    }

    /// `landmark_detections`: kept, and placed when the frame is built (the true pose of
    /// the scan's stamp arrives after it).
    pub fn on_detections(&mut self, m: &ObservationRangeBearing) {
        if m.max_sensor_distance.is_finite() && m.max_sensor_distance > 0.0 {
            self.frame.sensor.max_range_m = m.max_sensor_distance;
        }
        self.last_detections = Some(m.clone());
        self.changed = true;
    }

    /// `evaluation`.
    pub fn on_evaluation(&mut self, m: &EvaluationState) {
        let t = secs(&m.header);
        self.frame.evaluation = Some(Evaluation {
            stamp_s: t,
            position_error_m: m.position_error_m,
            heading_error_deg: m.heading_error_rad.to_degrees(),
            map_rms_m: m.map_rms_m,
            landmarks_mapped: m.landmarks_mapped,
            landmarks_total: m.landmarks_total,
            pose_nees: m.pose_nees,
            wrong_associations: m.wrong_associations,
        });
        if m.pose_nees.is_finite() {
            push_bounded(&mut self.frame.nees, [t, m.pose_nees], MAX_SERIES);
        }
        self.changed = true;
    }

    /// `slam/update`.
    pub fn on_update(&mut self, m: &UpdateDetails) {
        let t = secs(&m.header);
        let detections = (0..m.outcomes.len())
            .map(|i| DetectionInspection {
                outcome: match m.outcomes[i] {
                    UpdateDetails::UPDATED => "updated",
                    UpdateDetails::INITIALIZED => "initialized",
                    UpdateDetails::IGNORED => "ignored",
                    _ => "rejected",
                },
                id: m.landmark_ids.get(i).copied().unwrap_or(-1),
                reject_reason: m.reject_reasons.get(i).cloned().unwrap_or_default(),
                measured: arr(&m.measured, i),
                predicted: arr(&m.predicted, i),
                innovation: arr(&m.innovation, i),
                s: arr(&m.innovation_covariance, i),
                r: arr(&m.measurement_noise, i),
                nis: m.detection_nis.get(i).copied().unwrap_or(f64::NAN),
                h_robot: arr(&m.h_robot, i),
                h_landmark: arr(&m.h_landmark, i),
                gain_robot: arr(&m.gain_robot, i),
                gain_landmark: arr(&m.gain_landmark, i),
                landmark_position: arr(&m.landmark_position, i),
                landmark_covariance: arr(&m.landmark_covariance, i),
            })
            .collect();
        if m.nis_dof > 0 {
            push_bounded(
                &mut self.frame.nis,
                [t, m.nis, f64::from(m.nis_dof)],
                MAX_SERIES,
            );
        }
        self.frame.update = Some(Inspection {
            stamp_s: t,
            jacobians: m.jacobians.clone(),
            nis: m.nis,
            nis_dof: m.nis_dof,
            detections,
        });
        self.changed = true;
    }

    /// The simulator's gate changed.
    pub fn set_controls(&mut self, c: Controls) {
        if self.frame.controls != c {
            self.frame.controls = c;
            self.changed = true;
        }
    }

    /// The current controls.
    pub fn controls(&self) -> &Controls {
        &self.frame.controls
    }

    /// Number of pages connected.
    pub fn set_viewers(&mut self, n: usize) {
        if self.frame.viewers != n {
            self.frame.viewers = n;
            self.changed = true;
        }
    }

    /// The last scan's rays: from the true pose of its stamp when the truth has reached it,
    /// else from the estimate of that stamp; none while neither has.
    fn rays(&self) -> Sensor {
        let mut sensor = Sensor {
            max_range_m: self.frame.sensor.max_range_m,
            ..Sensor::default()
        };
        let Some(m) = &self.last_detections else {
            return sensor;
        };
        let t = secs(&m.header);
        sensor.stamp_s = Some(t);
        let at = |stamp: Option<f64>| stamp.is_some_and(|s| (s - t).abs() < 1e-6);
        let truth = self.frame.truth.as_ref();
        let (pose, from_truth) = match (truth.and_then(|tr| tr.pose), truth) {
            (Some(p), Some(tr)) if at(tr.stamp_s) => (p, true),
            _ if at(self.frame.belief.stamp_s) && truth.is_none() => match self.frame.belief.pose {
                Some(p) => (p, false),
                None => return sensor,
            },
            _ => return sensor,
        };
        let mount = &m.sensor_pose_on_robot;
        let (c, s) = (pose[2].cos(), pose[2].sin());
        let sx = pose[0] + c * mount.position.x - s * mount.position.y;
        let sy = pose[1] + s * mount.position.x + c * mount.position.y;
        let heading = pose[2] + mount.orientation.yaw();
        sensor.from_truth = from_truth;
        sensor.rays = m
            .sensed_data
            .iter()
            .map(|d| Ray {
                id: d.id,
                range: d.range,
                bearing: d.yaw,
                from: [sx, sy],
                to: [
                    sx + d.range * (heading + d.yaw).cos(),
                    sy + d.range * (heading + d.yaw).sin(),
                ],
            })
            .collect();
        sensor
    }

    /// The frame to send now; clears [`ViewModel::changed`].
    pub fn take_frame(&mut self) -> Frame {
        self.changed = false;
        self.frame.seq += 1;
        self.frame.sensor = self.rays();
        self.frame.clone()
    }
}

#[cfg(test)]
mod tests;
