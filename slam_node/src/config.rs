//! Filter configuration: the `filter:` section of a scenario file and the slam_node
//! parameters share these names.

use serde::{Deserialize, Serialize};

use crate::dense::DenseKernel;
pub use crate::dense::Kernel;
use crate::motion_model::MotionNoise;
use crate::observation_model::SensorMount;

pub mod preset;
pub use preset::Preset;

/// Which parametrisation of the odometry the prediction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionModelKind {
    /// `(v, ω)` over `dt`: `x += v dt cosθ, y += v dt sinθ, θ += ω dt` (course model).
    Velocity,
    /// `(Δs, Δθ)` along the midpoint heading `θ + Δθ/2` (lab model).
    #[default]
    Odometry,
}

/// How detections are matched to mapped landmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AssociationMode {
    /// The detection carries the landmark ID.
    #[default]
    Known,
    /// Nearest neighbour on the squared Mahalanobis distance, gated by
    /// `mahalanobis_threshold`; no match within it creates a landmark.
    NearestNeighbour,
    /// Joint Compatibility Branch and Bound (Neira & Tardós 2001): the largest jointly
    /// compatible set of pairings within `mahalanobis_threshold`
    /// (see [`crate::association::jcbb`]).
    Jcbb,
}

/// Where the EKF evaluates its Jacobians.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum JacobianPoint {
    /// At the latest estimates (the textbook EKF, the course code).
    #[default]
    Standard,
    /// First-Estimates Jacobian EKF (Huang, Mourikis, Roumeliotis 2008): the propagation
    /// Jacobian uses successive *prior* robot positions and the observation Jacobians use
    /// each landmark's first estimate, so the linearised system keeps the three
    /// unobservable directions of SLAM (global x, y, heading) and does not gain spurious
    /// heading information: the standard EKF's main source of overconfidence.
    FirstEstimates,
    /// Right-invariant EKF (Barrau & Bonnabel 2015): the error lives on the group
    /// SE₂₊ₙ(2), the update is retracted with its exponential and `P` transported to the
    /// new estimate, so the linearised system keeps the three unobservable directions at
    /// every estimate (see `filter/invariant.rs`).
    Invariant,
}

impl JacobianPoint {
    /// Every variant, in the order of the docs.
    pub const ALL: [JacobianPoint; 3] = [
        JacobianPoint::Standard,
        JacobianPoint::FirstEstimates,
        JacobianPoint::Invariant,
    ];

    /// The configuration value (`standard`, `first_estimates`, `invariant`).
    pub fn as_str(&self) -> &'static str {
        match self {
            JacobianPoint::Standard => "standard",
            JacobianPoint::FirstEstimates => "first_estimates",
            JacobianPoint::Invariant => "invariant",
        }
    }

    /// Parses a configuration value.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|j| j.as_str() == s)
    }
}

/// An estimator variant: where the Jacobians are evaluated and how often the update
/// relinearises (the `jacobians` and `update_iterations` keys).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Estimator {
    /// `jacobians`.
    pub jacobians: JacobianPoint,
    /// `update_iterations`.
    pub update_iterations: u32,
}

impl Estimator {
    /// Sets both keys of `config`.
    pub fn apply(&self, config: &mut FilterConfig) {
        config.jacobians = self.jacobians;
        config.update_iterations = self.update_iterations;
    }

    /// `jacobians` with `+iterated N` when it iterates (`standard`, `invariant+iterated 3`).
    pub fn label(&self) -> String {
        match self.update_iterations {
            1 => self.jacobians.as_str().to_string(),
            n => format!("{}+iterated {n}", self.jacobians.as_str()),
        }
    }
}

/// Whether re-observations correct the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterMode {
    /// Full EKF-SLAM.
    #[default]
    Slam,
    /// Baseline: first sightings place landmarks, later sightings are ignored.
    OdometryOnly,
}

/// What the Kalman correction uses of a detection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MeasurementKind {
    /// Range and bearing.
    #[default]
    RangeBearing,
    /// The bearing only (ranges ignored), with undelayed initialization: see
    /// [`crate::bearing_only`] and the `bearing_only` section.
    BearingOnly,
}

/// How the motion noise σ of [`MotionNoiseStd`] scales with the period `dt` of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionNoiseScaling {
    /// σ is the noise of the speed and turn rate (m/s, rad/s), whatever the period:
    /// `Var(Δs) = (σ_v·dt)²`, `Var(Δθ) = (σ_ω·dt)²`. Splitting a period in two halves its
    /// variance, so the total depends on how often odometry is sampled.
    #[default]
    PerSecond,
    /// σ is a noise density (m/√s, rad/√s): white noise on speed and turn rate integrated
    /// over the period, `Var(Δs) = σ_v²·dt`, `Var(Δθ) = σ_ω²·dt`. The variance over an
    /// interval is the same however it is split, so it does not depend on the logging
    /// rate (the right model for irregularly stamped real odometry).
    PerSqrtSecond,
}

impl MotionNoiseScaling {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// σ of the motion noise per second (the process noise `Q`, as standard deviations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionNoiseStd {
    /// Forward speed σ (m/s).
    pub v_mps: f64,
    /// Turn rate σ (rad/s).
    pub omega_radps: f64,
}

/// σ of one range/bearing observation (the measurement noise `R`, as standard deviations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationNoiseStd {
    /// Range σ (m).
    pub range_m: f64,
    /// Bearing σ (rad).
    pub bearing_rad: f64,
}

/// Whether `sigma` can be a measurement's σ: finite, positive, and with a variance `σ²`
/// that is a normal float (a subnormal σ squares to 0, a σ of 1e160 to ∞; either turns the
/// innovation covariance singular or infinite).
pub fn usable_std(sigma: f64) -> bool {
    sigma.is_finite() && sigma > 0.0 && (sigma * sigma).is_normal()
}

impl ObservationNoiseStd {
    /// Both σ pass [`usable_std`].
    pub fn is_usable(&self) -> bool {
        usable_std(self.range_m) && usable_std(self.bearing_rad)
    }
}

/// σ of the initial pose; all zero when the start pose is supplied exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseStd {
    /// σ of x (m).
    pub x_m: f64,
    /// σ of y (m).
    pub y_m: f64,
    /// σ of θ (rad).
    pub theta_rad: f64,
}

/// Sensor pose on the robot, as configured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorMountConfig {
    /// Forward offset (m).
    #[serde(default)]
    pub x_m: f64,
    /// Leftward offset (m).
    #[serde(default)]
    pub y_m: f64,
    /// Yaw offset (rad).
    #[serde(default)]
    pub yaw_rad: f64,
}

/// Default `jcbb_max_nodes`: at a few hundred nanoseconds per node this caps one scan's
/// search at a few milliseconds.
pub fn default_jcbb_max_nodes() -> u64 {
    10_000
}

/// Default `loop_closure_innovation_ratio`: 4.
pub fn default_loop_closure_innovation_ratio() -> f64 {
    4.0
}

/// Default `linearity_threshold`: a pairing row whose neglected second-order term has an
/// RMS above 0.3 of the innovation σ (about 9 % of its variance) is not fused.
pub fn default_linearity_threshold() -> f64 {
    0.3
}

/// Default `nis_window`: the last 30 fused scans (3 s of a 10 Hz sensor).
pub fn default_nis_window() -> u32 {
    30
}

/// Default `nis_test_probability`: a consistent filter is flagged on 1 % of its scans.
pub fn default_nis_test_probability() -> f64 {
    0.99
}

/// Everything the estimator needs besides the initial pose.
///
/// A `filter:` section is read through [`preset::FilterSection`]: every key it leaves out
/// takes the default of its `preset` (see [`Preset`]), which may depend on `association`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "preset::FilterSection")]
pub struct FilterConfig {
    /// Which defaults the keys left out took (written only when not the default preset,
    /// so that a written configuration reads back the same).
    #[serde(skip_serializing_if = "Preset::is_default")]
    pub preset: Preset,
    /// Prediction model.
    pub motion_model: MotionModelKind,
    /// Filter motion noise.
    pub motion_noise_std: MotionNoiseStd,
    /// Filter observation noise.
    pub observation_noise_std: ObservationNoiseStd,
    /// Initial pose uncertainty.
    pub initial_pose_std: PoseStd,
    /// Data association.
    pub association: AssociationMode,
    /// Squared Mahalanobis distance gate for nearest-neighbour association (M_DIST_TH).
    pub mahalanobis_threshold: f64,
    /// Sensor pose on the robot.
    pub sensor_mount: SensorMountConfig,
    /// SLAM or the odometry-only baseline.
    pub mode: FilterMode,
    /// Linearisation points of the Jacobians.
    pub jacobians: JacobianPoint,
    /// Gauss–Newton iterations of the range/bearing correction (iterated EKF); 1 is the
    /// plain EKF. Relinearising `h` about the iterate removes most of the linearisation
    /// error of long-range, high-bearing-noise observations.
    pub update_iterations: u32,
    /// Range/bearing or bearing-only correction.
    pub measurement: MeasurementKind,
    /// Bearing-only parameters (used with `measurement: bearing_only`).
    pub bearing_only: crate::bearing_only::BearingOnlyConfig,
    /// "Create new" gate on `min d²` (Bailey's GATE_AUGMENT), ≥ `mahalanobis_threshold`:
    /// an unassociated detection closer than this to some landmark creates nothing.
    /// Default: `mahalanobis_threshold`. See [`crate::association::gating`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub new_landmark_threshold: Option<f64>,
    /// Innovation gate `χ²₂(p)` on every fused pairing, in every association mode; in
    /// (0, 1). Default: off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub innovation_gate_probability: Option<f64>,
    /// JCBB search-effort bound: interpretation-tree nodes per scan (≥ 1).
    pub jcbb_max_nodes: u64,
    /// Sightings that confirm a new landmark (≥ 1; 1 = confirmed at first sighting).
    pub confirm_count: u32,
    /// Scans (the creating one included) within which a tentative landmark must reach
    /// `confirm_count` sightings, or be removed; ≥ `confirm_count`. Default: `confirm_count`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirm_window_scans: Option<u32>,
    /// Unknown IDs: a scan's loop-closure pairings (see `loop_closure_innovation_ratio`)
    /// are fused only if at least this many are associated together (≥ 1; 1 = off). With
    /// JCBB they are then jointly compatible: geometric verification of the closure.
    pub loop_closure_min_support: u32,
    /// A pairing is a loop-closure pairing when `√(det S / det R) ≥` this (≥ 1): its
    /// innovation ellipse is this many times the sensor-noise ellipse in area, so fusing it
    /// moves the estimate far (a landmark whose relative uncertainty has grown).
    pub loop_closure_innovation_ratio: f64,
    /// Range/bearing linearity test (see `filter::linearity`): a row of a pairing is fused
    /// only if the RMS of its neglected second-order term, relative to its predicted
    /// innovation σ, is at most this; a pairing with neither row linear is rejected
    /// (`nonlinear_geometry`). For an isotropic relative-position uncertainty σ and a
    /// noiseless sensor the bearing's value is `σ / range`. `> 0`; `.inf` or `null`: off.
    /// Range/bearing update only (not the bearing-only update).
    pub linearity_threshold: f64,
    /// Windowed NIS test: the number of most recent fused scans whose NIS values (and
    /// degrees of freedom) are summed and tested against χ²(Σ dof); ≥ 1.
    pub nis_window: u32,
    /// Windowed NIS test: probability of its two-sided acceptance interval, in (0, 1). A sum
    /// above the upper quantile flags the filter `overconfident`, below the lower one
    /// `pessimistic`.
    pub nis_test_probability: f64,
    /// How `motion_noise_std` scales with a step's period. Default `per_second`.
    #[serde(default, skip_serializing_if = "MotionNoiseScaling::is_default")]
    pub motion_noise_scaling: MotionNoiseScaling,
    /// `k` of the range noise `σ_r(r)² = σ_r² + (k·r)²` (range σ per metre of range, ≥ 0;
    /// see [`crate::association::gating::RangeBearingNoise`]). Default 0: constant `σ_r`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub range_noise_fraction: f64,
    /// Linear-algebra kernel of the scan update (see [`crate::dense`]): `fast` (faer,
    /// threaded) or `reference` (the original single-threaded nalgebra path). Both give
    /// the same estimate to rounding. Default `reference`.
    #[serde(default, skip_serializing_if = "Kernel::is_default")]
    pub kernel: Kernel,
    /// Workers of the `fast` kernel (≤ [`MAX_KERNEL_THREADS`]); 0 = every available core,
    /// 1 = the calling thread only. Default 0.
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub kernel_threads: u32,
}

/// Upper bound of `kernel_threads`: far above any core count this filter's matrices
/// could use, low enough to catch a typo.
pub const MAX_KERNEL_THREADS: u32 = 256;

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

impl Kernel {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl FilterConfig {
    /// The required keys, every optional one at the default preset's value for known
    /// IDs: the configuration a `filter:` section with only these three keys
    /// deserializes to.
    pub fn new(
        motion_model: MotionModelKind,
        motion_noise_std: MotionNoiseStd,
        observation_noise_std: ObservationNoiseStd,
    ) -> Self {
        Self::with_preset(
            Preset::default(),
            AssociationMode::Known,
            motion_model,
            motion_noise_std,
            observation_noise_std,
        )
    }

    /// The required keys and `association`, every other key at the default of `preset`
    /// for that association mode.
    pub fn with_preset(
        preset: Preset,
        association: AssociationMode,
        motion_model: MotionModelKind,
        motion_noise_std: MotionNoiseStd,
        observation_noise_std: ObservationNoiseStd,
    ) -> Self {
        let d = preset.defaults(association);
        Self {
            preset,
            motion_model,
            motion_noise_std,
            observation_noise_std,
            initial_pose_std: PoseStd::default(),
            association,
            mahalanobis_threshold: d.mahalanobis_threshold,
            sensor_mount: SensorMountConfig::default(),
            mode: FilterMode::default(),
            jacobians: d.jacobians,
            update_iterations: d.update_iterations,
            measurement: MeasurementKind::default(),
            bearing_only: crate::bearing_only::BearingOnlyConfig::default(),
            new_landmark_threshold: d.new_landmark_threshold,
            innovation_gate_probability: None,
            jcbb_max_nodes: default_jcbb_max_nodes(),
            confirm_count: d.confirm_count,
            confirm_window_scans: d.confirm_window_scans,
            loop_closure_min_support: d.loop_closure_min_support,
            loop_closure_innovation_ratio: default_loop_closure_innovation_ratio(),
            linearity_threshold: default_linearity_threshold(),
            nis_window: default_nis_window(),
            nis_test_probability: default_nis_test_probability(),
            motion_noise_scaling: MotionNoiseScaling::default(),
            range_noise_fraction: 0.0,
            kernel: Kernel::default(),
            kernel_threads: 0,
        }
    }

    /// The linear-algebra kernel and its parallelism (`kernel`, `kernel_threads`).
    pub fn dense_kernel(&self) -> DenseKernel {
        DenseKernel {
            kernel: self.kernel,
            threads: self.kernel_threads,
        }
    }

    /// Checks every value, naming the offending key.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            ("motion_noise_std.v_mps", self.motion_noise_std.v_mps),
            (
                "motion_noise_std.omega_radps",
                self.motion_noise_std.omega_radps,
            ),
            (
                "observation_noise_std.range_m",
                self.observation_noise_std.range_m,
            ),
            (
                "observation_noise_std.bearing_rad",
                self.observation_noise_std.bearing_rad,
            ),
            ("range_noise_fraction", self.range_noise_fraction),
            ("initial_pose_std.x_m", self.initial_pose_std.x_m),
            ("initial_pose_std.y_m", self.initial_pose_std.y_m),
            (
                "initial_pose_std.theta_rad",
                self.initial_pose_std.theta_rad,
            ),
        ];
        for (key, v) in checks {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("filter.{key} must be a finite σ ≥ 0, got {v}"));
            }
        }
        for (key, v) in [
            (
                "observation_noise_std.range_m",
                self.observation_noise_std.range_m,
            ),
            (
                "observation_noise_std.bearing_rad",
                self.observation_noise_std.bearing_rad,
            ),
        ] {
            if v <= 0.0 {
                return Err(format!(
                    "filter.{key} must be > 0: a noiseless sensor makes S singular"
                ));
            }
        }
        if !(1..=50).contains(&self.update_iterations) {
            return Err(format!(
                "filter.update_iterations must be in 1..=50, got {}",
                self.update_iterations
            ));
        }
        if !(self.mahalanobis_threshold.is_finite() && self.mahalanobis_threshold > 0.0) {
            return Err(format!(
                "filter.mahalanobis_threshold must be > 0, got {}",
                self.mahalanobis_threshold
            ));
        }
        let m = &self.sensor_mount;
        if !(m.x_m.is_finite() && m.y_m.is_finite() && m.yaw_rad.is_finite()) {
            return Err("filter.sensor_mount has a non-finite value".into());
        }
        if self.linearity_threshold.is_nan() || self.linearity_threshold <= 0.0 {
            return Err(format!(
                "filter.linearity_threshold must be > 0 (.inf or null: off), got {}",
                self.linearity_threshold
            ));
        }
        if self.kernel_threads > MAX_KERNEL_THREADS {
            return Err(format!(
                "filter.kernel_threads must be in 0..={MAX_KERNEL_THREADS} (0: every core), got {}",
                self.kernel_threads
            ));
        }
        if self.nis_window == 0 {
            return Err("filter.nis_window must be ≥ 1 fused scans, got 0".into());
        }
        if !(self.nis_test_probability > 0.0 && self.nis_test_probability < 1.0) {
            return Err(format!(
                "filter.nis_test_probability must be a probability in (0, 1), got {}",
                self.nis_test_probability
            ));
        }
        self.bearing_only.validate().map_err(|e| e.to_string())?;
        if self.measurement == MeasurementKind::BearingOnly
            && self.association != AssociationMode::Known
        {
            return Err(format!(
                "filter.association must be `known` with measurement `bearing_only`, got {:?}",
                self.association
            ));
        }
        if self.measurement == MeasurementKind::BearingOnly {
            // The bearing-only update has its own correction (crate::bearing_only).
            if self.update_iterations != 1 {
                return Err(format!(
                    "filter.update_iterations must be 1 with measurement `bearing_only` \
                     (the iterated update is range/bearing only), got {}",
                    self.update_iterations
                ));
            }
            if self.jacobians != JacobianPoint::Standard {
                return Err(
                    "filter.jacobians must be `standard` with measurement `bearing_only` \
                     (first-estimates and invariant Jacobians are range/bearing only)"
                        .into(),
                );
            }
        }
        self.validate_association()
    }

    /// The association and map-management keys.
    fn validate_association(&self) -> Result<(), String> {
        let c = self;
        if c.loop_closure_min_support == 0 {
            return Err(
                "filter.loop_closure_min_support must be ≥ 1 (1 = a single pairing may close a \
                 loop), got 0"
                    .into(),
            );
        }
        if !(c.loop_closure_innovation_ratio.is_finite() && c.loop_closure_innovation_ratio >= 1.0)
        {
            return Err(format!(
                "filter.loop_closure_innovation_ratio must be finite and ≥ 1 (√(det S / det R) \
                 is never below 1), got {}",
                c.loop_closure_innovation_ratio
            ));
        }
        if c.loop_closure_min_support > 1 && c.association == AssociationMode::Known {
            return Err(format!(
                "filter.loop_closure_min_support = {} needs unknown-ID association \
                 (nearest_neighbour or jcbb); with known IDs it would be ignored",
                c.loop_closure_min_support
            ));
        }
        if let Some(p) = c.innovation_gate_probability {
            if !(p > 0.0 && p < 1.0) {
                return Err(format!(
                    "filter.innovation_gate_probability must be a probability in (0, 1), got {p}"
                ));
            }
        }
        if let Some(g) = c.new_landmark_threshold {
            if !(g.is_finite() && g >= c.mahalanobis_threshold) {
                return Err(format!(
                    "filter.new_landmark_threshold must be finite and ≥ mahalanobis_threshold = \
                     {} (the \"create new\" gate lies outside the association gate), got {g}",
                    c.mahalanobis_threshold
                ));
            }
        }
        if c.jcbb_max_nodes == 0 {
            return Err("filter.jcbb_max_nodes must be ≥ 1, got 0".into());
        }
        if c.confirm_count == 0 {
            return Err(
                "filter.confirm_count must be ≥ 1 (1 = a landmark is confirmed at its first \
                 sighting), got 0"
                    .into(),
            );
        }
        if let Some(w) = c.confirm_window_scans {
            if w < c.confirm_count {
                return Err(format!(
                    "filter.confirm_window_scans must be ≥ confirm_count = {} (a landmark cannot \
                     be seen more often than there are scans), got {w}",
                    c.confirm_count
                ));
            }
        }
        Ok(())
    }

    /// Motion noise as the model module wants it.
    pub fn motion_noise(&self) -> MotionNoise {
        MotionNoise {
            v_mps: self.motion_noise_std.v_mps,
            omega_radps: self.motion_noise_std.omega_radps,
        }
    }

    /// Motion noise for a step of `dt_s` seconds, in the per-second convention of
    /// [`crate::motion_model::propagate`]: with `per_sqrt_second` scaling the densities
    /// are divided by `√dt`, so that `propagate`'s `Var(Δs) = (σ·dt)²` becomes `σ²·dt`
    /// (and a zero-length step gets no noise).
    pub fn motion_noise_over(&self, dt_s: f64) -> MotionNoise {
        let n = self.motion_noise();
        match self.motion_noise_scaling {
            MotionNoiseScaling::PerSecond => n,
            MotionNoiseScaling::PerSqrtSecond => {
                let f = if dt_s > 0.0 { dt_s.sqrt().recip() } else { 0.0 };
                MotionNoise {
                    v_mps: n.v_mps * f,
                    omega_radps: n.omega_radps * f,
                }
            }
        }
    }

    /// Sensor mount as the model module wants it.
    pub fn mount(&self) -> SensorMount {
        SensorMount {
            x_m: self.sensor_mount.x_m,
            y_m: self.sensor_mount.y_m,
            yaw_rad: self.sensor_mount.yaw_rad,
        }
    }
}

#[cfg(test)]
mod tests;
