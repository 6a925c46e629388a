//! Simulation configuration: the `simulation` section of a scenario file.
//!
//! Every key carries its unit in its name. The structs deny unknown keys so that a typo in
//! a scenario file is an error rather than a silently ignored setting. After
//! deserialization call [`SimConfig::validate`] (or use [`SimConfig::from_yaml_str`], which
//! does both); [`crate::simulator::Simulator::new`] validates again.
//!
//! The key-by-key reference with defaults lives in `config/README.md`.

use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::f64::consts::TAU;
use thiserror::Error;

/// Relative tolerance used when a duration must be an integer multiple of `dt_s`.
pub const MULTIPLE_TOLERANCE: f64 = 1e-6;

/// Errors of configuration, simulation set-up and YAML parsing.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A key has an invalid value. `key` is the dotted path inside the `simulation`
    /// section, e.g. `sensor.noise_std.range_m` or `landmarks[2].id`.
    #[error("invalid simulation config: `{key}`: {reason}")]
    Invalid {
        /// Dotted path of the offending key.
        key: String,
        /// Human-readable reason.
        reason: String,
    },
    /// The YAML text could not be parsed into a [`SimConfig`].
    #[error("cannot parse simulation config: {0}")]
    Parse(String),
}

fn invalid(key: impl Into<String>, reason: impl Into<String>) -> SimError {
    SimError::Invalid {
        key: key.into(),
        reason: reason.into(),
    }
}

/// One true landmark (a point in the world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkConfig {
    /// Landmark ID (unique within the scenario). Reported in detections when
    /// `sensor.ids: supplied`.
    pub id: u32,
    /// World x coordinate, m.
    pub x_m: f64,
    /// World y coordinate, m.
    pub y_m: f64,
}

/// Planar pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    /// x, m.
    pub x_m: f64,
    /// y, m.
    pub y_m: f64,
    /// Heading, rad (counter-clockwise from the world x axis).
    pub theta_rad: f64,
}

impl PoseConfig {
    /// The pose as `[x_m, y_m, theta_rad]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.x_m, self.y_m, self.theta_rad]
    }
}

/// A commanded (true) control: forward speed and turn rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlInput {
    /// Forward speed, m/s.
    pub v_mps: f64,
    /// Turn rate, rad/s (positive = counter-clockwise).
    pub omega_radps: f64,
}

/// One piecewise-constant segment of the control schedule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSegment {
    /// Length of the segment, s. Must be a positive integer multiple of `dt_s`.
    pub duration_s: f64,
    /// Forward speed during the segment, m/s.
    pub v_mps: f64,
    /// Turn rate during the segment, rad/s.
    pub omega_radps: f64,
}

/// What the schedule does after its last segment ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AfterSchedule {
    /// Keep applying the last segment's control until the run ends (default).
    #[default]
    HoldLast,
    /// Start again from the first segment (periodic schedule).
    Repeat,
}

/// The commanded controls: either one constant control for the whole run or a schedule
/// of segments (exactly one of `constant` / `segments`).
///
/// The control of a step is the schedule value at the step's start time, held over `dt_s`
/// (zero-order hold, like the course's `calc_input`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlsConfig {
    /// Constant control for the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constant: Option<ControlInput>,
    /// Piecewise-constant schedule, applied in order from t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segments: Option<Vec<ControlSegment>>,
    /// Behaviour after the last segment (`hold_last` or `repeat`); only meaningful with
    /// `segments`.
    #[serde(default)]
    pub after_schedule: AfterSchedule,
}

/// Standard deviations of the noise added to the measured odometry (the course's Q_Sim).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdometryNoiseStd {
    /// σ of the speed measurement noise, m/s.
    pub v_mps: f64,
    /// σ of the turn-rate measurement noise, rad/s.
    pub omega_radps: f64,
}

/// Standard deviations of the range–bearing measurement noise (the course's Py_Sim).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNoiseStd {
    /// σ of the range noise, m.
    pub range_m: f64,
    /// σ of the bearing noise, rad.
    pub bearing_rad: f64,
}

/// Whether detections carry the landmark ID.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IdMode {
    /// Every landmark detection carries its (possibly faulted) landmark ID (default).
    #[default]
    Supplied,
    /// No detection carries an ID; the filter must associate by itself.
    Withheld,
}

fn default_fov_rad() -> f64 {
    TAU
}

/// Range–bearing sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// Scan period, s. Must be a positive integer multiple of `dt_s`; a scan is taken at
    /// the end of every step whose end time is a multiple of the period.
    pub period_s: f64,
    /// Maximum detection range (of the true range), m.
    pub max_range_m: f64,
    /// Minimum detection range (of the true range), m. Default 0.
    #[serde(default)]
    pub min_range_m: f64,
    /// Full field of view, rad, centred on the robot's heading: a landmark is visible if
    /// |true bearing| ≤ fov/2. Default 2π (360°).
    #[serde(default = "default_fov_rad")]
    pub fov_rad: f64,
    /// Measurement noise standard deviations.
    pub noise_std: SensorNoiseStd,
    /// Whether detections carry landmark IDs (`supplied`, default) or not (`withheld`).
    #[serde(default)]
    pub ids: IdMode,
    /// The sensor's pose on the robot (default: at the robot's origin, looking ahead).
    /// Range, bearing and the field of view are the sensor's own.
    #[serde(default, skip_serializing_if = "SensorMount::is_identity")]
    pub mount: SensorMount,
}

/// A sensor's planar pose in the robot frame (`base_link` → sensor).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorMount {
    /// Forward offset, m.
    pub x_m: f64,
    /// Leftward offset, m.
    pub y_m: f64,
    /// Yaw of the sensor's x axis from the robot's, rad.
    pub yaw_rad: f64,
}

impl SensorMount {
    /// At the robot's origin, looking ahead: measurements are the robot's own.
    pub fn is_identity(&self) -> bool {
        *self == SensorMount::default()
    }

    /// `[x_m, y_m, yaw_rad]`.
    pub fn pose(&self) -> [f64; 3] {
        [self.x_m, self.y_m, self.yaw_rad]
    }
}

fn default_one() -> f64 {
    1.0
}

/// Sensor faults for robustness studies. All default to "off".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultsConfig {
    /// Mean number of clutter (false) detections per scan (Poisson), default 0. Clutter is
    /// uniform in range over [min_range_m, max_range_m] and in bearing over the FOV, and
    /// never carries an ID.
    #[serde(default)]
    pub clutter_mean_per_scan: f64,
    /// Probability that a visible landmark is detected, in [0, 1]; default 1.
    #[serde(default = "default_one")]
    pub detection_probability: f64,
    /// Fraction (per-detection probability) of supplied IDs replaced by the ID of another,
    /// uniformly chosen landmark, in [0, 1]; default 0. Requires `ids: supplied` and at
    /// least two landmarks when non-zero.
    #[serde(default)]
    pub wrong_id_fraction: f64,
    /// Constant bias added to every measured landmark range, m; default 0.
    #[serde(default)]
    pub range_bias_m: f64,
    /// Constant bias added to every measured landmark bearing, rad; default 0.
    #[serde(default)]
    pub bearing_bias_rad: f64,
}

impl Default for FaultsConfig {
    fn default() -> Self {
        Self {
            clutter_mean_per_scan: 0.0,
            detection_probability: 1.0,
            wrong_id_fraction: 0.0,
            range_bias_m: 0.0,
            bearing_bias_rad: 0.0,
        }
    }
}

impl FaultsConfig {
    /// True when every fault is switched off.
    pub fn is_off(&self) -> bool {
        *self == Self::default()
    }
}

/// The `simulation` section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// True landmarks (IDs unique).
    pub landmarks: Vec<LandmarkConfig>,
    /// True initial pose (also the pose the estimator is told).
    pub initial_pose: PoseConfig,
    /// Prediction period (one simulator step), s.
    pub dt_s: f64,
    /// Run length, s (an integer multiple of `dt_s`). Exactly one of `duration_s` / `steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Run length in steps. Exactly one of `duration_s` / `steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Commanded controls.
    pub controls: ControlsConfig,
    /// Odometry measurement noise (Q_Sim).
    pub odometry_noise_std: OdometryNoiseStd,
    /// Range–bearing sensor.
    pub sensor: SensorConfig,
    /// Sensor faults (all off by default).
    #[serde(default)]
    pub faults: FaultsConfig,
    /// How the true pose follows the commanded control (exact arcs by default).
    #[serde(default)]
    pub truth_motion: TruthMotion,
}

/// Integration of the true motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthMotion {
    /// The exact circular arc of a constant `(v, ω)`: what a real unicycle does.
    #[default]
    ExactArc,
    /// The course simulator's Euler step `x += v dt cosθ, y += v dt sinθ, θ += ω dt`,
    /// i.e. the truth moves exactly like the course filter's velocity model predicts.
    Euler,
}

/// Number of whole `dt_s` steps in `duration_s`, if it is a positive integer multiple
/// within [`MULTIPLE_TOLERANCE`].
pub fn steps_in(duration_s: f64, dt_s: f64) -> Option<u64> {
    if !(duration_s.is_finite() && dt_s.is_finite() && duration_s > 0.0 && dt_s > 0.0) {
        return None;
    }
    let ratio = duration_s / dt_s;
    let n = ratio.round();
    if !(1.0..=1e15).contains(&n) || (ratio - n).abs() > MULTIPLE_TOLERANCE * n.max(1.0) {
        return None;
    }
    Some(n as u64)
}

fn finite(key: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(key, format!("must be a finite number, got {v}")))
    }
}

fn positive(key: &str, v: f64) -> Result<(), SimError> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, format!("must be > 0, got {v}")))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), SimError> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, format!("must be ≥ 0, got {v}")))
    }
}

fn probability(key: &str, v: f64) -> Result<(), SimError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(invalid(
            key,
            format!("must be a probability in [0, 1], got {v}"),
        ))
    }
}

fn multiple_of_dt(key: &str, v: f64, dt_s: f64) -> Result<u64, SimError> {
    positive(key, v)?;
    steps_in(v, dt_s).ok_or_else(|| {
        invalid(
            key,
            format!(
                "must be a positive integer multiple of dt_s = {dt_s} (relative tolerance \
                 {MULTIPLE_TOLERANCE}), got {v} = {:.6}·dt",
                v / dt_s
            ),
        )
    })
}

/// Largest accepted `faults.clutter_mean_per_scan`.
pub const MAX_CLUTTER_MEAN: f64 = 1e4;

impl SimConfig {
    /// Parses a YAML document holding the simulation section (the *content* of the
    /// `simulation:` key, not a whole scenario file) and validates it.
    pub fn from_yaml_str(yaml: &str) -> Result<SimConfig, SimError> {
        let cfg: SimConfig =
            serde_yaml_ng::from_str(yaml).map_err(|e| SimError::Parse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every value; the error names the offending key.
    pub fn validate(&self) -> Result<(), SimError> {
        positive("dt_s", self.dt_s)?;
        let dt = self.dt_s;

        let mut ids = HashSet::new();
        for (i, lm) in self.landmarks.iter().enumerate() {
            finite(&format!("landmarks[{i}].x_m"), lm.x_m)?;
            finite(&format!("landmarks[{i}].y_m"), lm.y_m)?;
            if !ids.insert(lm.id) {
                return Err(invalid(
                    format!("landmarks[{i}].id"),
                    format!("duplicate landmark id {}", lm.id),
                ));
            }
        }

        finite("initial_pose.x_m", self.initial_pose.x_m)?;
        finite("initial_pose.y_m", self.initial_pose.y_m)?;
        finite("initial_pose.theta_rad", self.initial_pose.theta_rad)?;

        match (self.duration_s, self.steps) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "duration_s",
                    "give either `duration_s` or `steps`, not both",
                ))
            }
            (None, None) => return Err(invalid("duration_s", "give `duration_s` or `steps`")),
            (Some(d), None) => {
                multiple_of_dt("duration_s", d, dt)?;
            }
            (None, Some(n)) => {
                if n == 0 {
                    return Err(invalid("steps", "must be ≥ 1"));
                }
            }
        }

        let c = &self.controls;
        match (&c.constant, &c.segments) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "controls",
                    "give either `constant` or `segments`, not both",
                ))
            }
            (None, None) => return Err(invalid("controls", "give `constant` or `segments`")),
            (Some(u), None) => {
                finite("controls.constant.v_mps", u.v_mps)?;
                finite("controls.constant.omega_radps", u.omega_radps)?;
            }
            (None, Some(segs)) => {
                if segs.is_empty() {
                    return Err(invalid("controls.segments", "must not be empty"));
                }
                for (i, s) in segs.iter().enumerate() {
                    multiple_of_dt(
                        &format!("controls.segments[{i}].duration_s"),
                        s.duration_s,
                        dt,
                    )?;
                    finite(&format!("controls.segments[{i}].v_mps"), s.v_mps)?;
                    finite(
                        &format!("controls.segments[{i}].omega_radps"),
                        s.omega_radps,
                    )?;
                }
            }
        }

        non_negative("odometry_noise_std.v_mps", self.odometry_noise_std.v_mps)?;
        non_negative(
            "odometry_noise_std.omega_radps",
            self.odometry_noise_std.omega_radps,
        )?;

        let s = &self.sensor;
        multiple_of_dt("sensor.period_s", s.period_s, dt)?;
        positive("sensor.max_range_m", s.max_range_m)?;
        non_negative("sensor.min_range_m", s.min_range_m)?;
        if s.min_range_m > s.max_range_m {
            return Err(invalid(
                "sensor.min_range_m",
                format!(
                    "must not exceed sensor.max_range_m = {}, got {}",
                    s.max_range_m, s.min_range_m
                ),
            ));
        }
        positive("sensor.fov_rad", s.fov_rad)?;
        if s.fov_rad > TAU * (1.0 + 1e-12) {
            return Err(invalid(
                "sensor.fov_rad",
                format!("must be ≤ 2π (360°), got {}", s.fov_rad),
            ));
        }
        non_negative("sensor.noise_std.range_m", s.noise_std.range_m)?;
        non_negative("sensor.noise_std.bearing_rad", s.noise_std.bearing_rad)?;
        finite("sensor.mount.x_m", s.mount.x_m)?;
        finite("sensor.mount.y_m", s.mount.y_m)?;
        finite("sensor.mount.yaw_rad", s.mount.yaw_rad)?;

        let f = &self.faults;
        non_negative("faults.clutter_mean_per_scan", f.clutter_mean_per_scan)?;
        if f.clutter_mean_per_scan > MAX_CLUTTER_MEAN {
            return Err(invalid(
                "faults.clutter_mean_per_scan",
                format!(
                    "must be ≤ {MAX_CLUTTER_MEAN}, got {}",
                    f.clutter_mean_per_scan
                ),
            ));
        }
        probability("faults.detection_probability", f.detection_probability)?;
        probability("faults.wrong_id_fraction", f.wrong_id_fraction)?;
        if f.wrong_id_fraction > 0.0 {
            if s.ids == IdMode::Withheld {
                return Err(invalid(
                    "faults.wrong_id_fraction",
                    "must be 0 when sensor.ids is `withheld` (there are no IDs to corrupt)",
                ));
            }
            if self.landmarks.len() < 2 {
                return Err(invalid(
                    "faults.wrong_id_fraction",
                    "needs at least two landmarks to swap IDs between",
                ));
            }
        }
        finite("faults.range_bias_m", f.range_bias_m)?;
        finite("faults.bearing_bias_rad", f.bearing_bias_rad)?;
        Ok(())
    }

    /// Number of steps of the run (from `steps` or `duration_s / dt_s`). Call on a
    /// validated config; an invalid duration gives 0.
    pub fn total_steps(&self) -> u64 {
        match (self.steps, self.duration_s) {
            (Some(n), _) => n,
            (None, Some(d)) => steps_in(d, self.dt_s).unwrap_or(0),
            (None, None) => 0,
        }
    }

    /// Steps between scans (`sensor.period_s / dt_s`). Call on a validated config; an
    /// invalid period gives 0.
    pub fn steps_per_scan(&self) -> u64 {
        steps_in(self.sensor.period_s, self.dt_s).unwrap_or(0)
    }
}

#[cfg(test)]
pub(crate) mod tests;
