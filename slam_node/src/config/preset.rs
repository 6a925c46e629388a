//! Named sets of defaults for the keys a `filter:` section leaves out.
//!
//! A section is read as a [`FilterSection`] (every optional key an `Option`), then each
//! missing key takes the default of the section's `preset` for its association mode
//! ([`Preset::defaults`]). Keys given explicitly always win.
//!
//! | key | `course` | default, known IDs | default, unknown IDs |
//! |---|---|---|---|
//! | `jacobians` | `standard` | [`DEFAULT_JACOBIANS`] | [`DEFAULT_JACOBIANS`] |
//! | `update_iterations` | 1 | [`DEFAULT_UPDATE_ITERATIONS`] | [`DEFAULT_UPDATE_ITERATIONS`] |
//! | `mahalanobis_threshold` | 9 | 9 | 6 |
//! | `new_landmark_threshold` | = gate | = gate | 25 (or the gate, if larger) |
//! | `confirm_count` / `confirm_window_scans` | 1 / 1 | 1 / 1 | 3 / 5 |
//! | `loop_closure_min_support` | 1 | 1 | 3 |
//! | `linearity_threshold` | off (∞) | [`default_linearity_threshold`] | [`default_linearity_threshold`] |
//!
//! `course` is the textbook EKF-SLAM (one linearisation at the latest estimate, one gate
//! for associating and creating, every landmark confirmed at first sighting): the
//! configuration the course's experiments are defined with. The default preset holds the
//! settings that measured best (`docs/estimators.md`, `ekf-slam estimators`).

use serde::{Deserialize, Serialize};

use super::{
    default_jcbb_max_nodes, default_linearity_threshold, default_loop_closure_innovation_ratio,
    default_nis_test_probability, default_nis_window, AssociationMode, FilterConfig, FilterMode,
    JacobianPoint, MeasurementKind, MotionModelKind, MotionNoiseStd, ObservationNoiseStd, PoseStd,
    SensorMountConfig,
};

/// Jacobians of the default preset.
pub const DEFAULT_JACOBIANS: JacobianPoint = JacobianPoint::Invariant;
/// Update iterations of the default preset.
pub const DEFAULT_UPDATE_ITERATIONS: u32 = 1;

/// Which defaults a `filter:` section's missing keys take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The best measured settings (see the module docs).
    #[default]
    Default,
    /// The course's plain EKF-SLAM.
    Course,
}

/// The preset-dependent defaults of one association mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetDefaults {
    /// `jacobians`.
    pub jacobians: JacobianPoint,
    /// `update_iterations`.
    pub update_iterations: u32,
    /// `mahalanobis_threshold`.
    pub mahalanobis_threshold: f64,
    /// `new_landmark_threshold` (`None`: the association gate).
    pub new_landmark_threshold: Option<f64>,
    /// `confirm_count`.
    pub confirm_count: u32,
    /// `confirm_window_scans` (`None`: `confirm_count`).
    pub confirm_window_scans: Option<u32>,
    /// `loop_closure_min_support`.
    pub loop_closure_min_support: u32,
    /// `linearity_threshold` (∞: off).
    pub linearity_threshold: f64,
}

/// The course's defaults, in every association mode.
const COURSE: PresetDefaults = PresetDefaults {
    jacobians: JacobianPoint::Standard,
    update_iterations: 1,
    mahalanobis_threshold: 9.0,
    new_landmark_threshold: None,
    confirm_count: 1,
    confirm_window_scans: None,
    loop_closure_min_support: 1,
    linearity_threshold: f64::INFINITY,
};

/// Create gate of the default preset with unknown IDs (χ²₂ tail 3.7·10⁻⁶: a landmark's own
/// detections practically never create a duplicate).
pub const DEFAULT_NEW_LANDMARK_THRESHOLD: f64 = 25.0;

impl Preset {
    /// `true` for the default preset.
    pub fn is_default(&self) -> bool {
        *self == Preset::Default
    }

    /// The defaults of this preset for `association`.
    pub fn defaults(self, association: AssociationMode) -> PresetDefaults {
        match (self, association) {
            (Preset::Course, _) => COURSE,
            (Preset::Default, AssociationMode::Known) => PresetDefaults {
                jacobians: DEFAULT_JACOBIANS,
                update_iterations: DEFAULT_UPDATE_ITERATIONS,
                linearity_threshold: default_linearity_threshold(),
                ..COURSE
            },
            (Preset::Default, AssociationMode::NearestNeighbour | AssociationMode::Jcbb) => {
                PresetDefaults {
                    jacobians: DEFAULT_JACOBIANS,
                    update_iterations: DEFAULT_UPDATE_ITERATIONS,
                    mahalanobis_threshold: 6.0,
                    new_landmark_threshold: Some(DEFAULT_NEW_LANDMARK_THRESHOLD),
                    confirm_count: 3,
                    confirm_window_scans: Some(5),
                    loop_closure_min_support: 3,
                    linearity_threshold: default_linearity_threshold(),
                }
            }
        }
    }
}

/// A `filter:` section as written: the required keys, and every other key only if given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSection {
    preset: Option<Preset>,
    motion_model: MotionModelKind,
    motion_noise_std: MotionNoiseStd,
    observation_noise_std: ObservationNoiseStd,
    initial_pose_std: Option<PoseStd>,
    association: Option<AssociationMode>,
    mahalanobis_threshold: Option<f64>,
    sensor_mount: Option<SensorMountConfig>,
    mode: Option<FilterMode>,
    jacobians: Option<JacobianPoint>,
    update_iterations: Option<u32>,
    measurement: Option<MeasurementKind>,
    bearing_only: Option<crate::bearing_only::BearingOnlyConfig>,
    new_landmark_threshold: Option<f64>,
    innovation_gate_probability: Option<f64>,
    jcbb_max_nodes: Option<u64>,
    confirm_count: Option<u32>,
    confirm_window_scans: Option<u32>,
    loop_closure_min_support: Option<u32>,
    loop_closure_innovation_ratio: Option<f64>,
    #[serde(default, deserialize_with = "given_threshold_or_off")]
    linearity_threshold: Option<f64>,
    nis_window: Option<u32>,
    nis_test_probability: Option<f64>,
    motion_noise_scaling: Option<super::MotionNoiseScaling>,
    range_noise_fraction: Option<f64>,
    kernel: Option<super::Kernel>,
    kernel_threads: Option<u32>,
}

/// A given `linearity_threshold`: a number, or `null` for off (read as `∞`, as `.inf` is).
fn given_threshold_or_off<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(Some(
        Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY),
    ))
}

impl From<FilterSection> for FilterConfig {
    fn from(s: FilterSection) -> Self {
        let preset = s.preset.unwrap_or_default();
        let association = s.association.unwrap_or_default();
        let measurement = s.measurement.unwrap_or_default();
        let mut d = preset.defaults(association);
        if measurement == MeasurementKind::BearingOnly {
            // The bearing-only correction has its own linearisation (crate::bearing_only).
            d.jacobians = JacobianPoint::Standard;
            d.update_iterations = 1;
        }
        let mahalanobis_threshold = s.mahalanobis_threshold.unwrap_or(d.mahalanobis_threshold);
        // A default create gate never falls inside an explicit, wider association gate.
        let new_landmark_threshold = s.new_landmark_threshold.or(d
            .new_landmark_threshold
            .map(|g| g.max(mahalanobis_threshold)));
        // A default confirmation window is never shorter than explicit sightings.
        let confirm_count = s.confirm_count.unwrap_or(d.confirm_count);
        let confirm_window_scans = s
            .confirm_window_scans
            .or(d.confirm_window_scans.map(|w| w.max(confirm_count)));
        FilterConfig {
            preset,
            motion_model: s.motion_model,
            motion_noise_std: s.motion_noise_std,
            observation_noise_std: s.observation_noise_std,
            initial_pose_std: s.initial_pose_std.unwrap_or_default(),
            association,
            mahalanobis_threshold,
            sensor_mount: s.sensor_mount.unwrap_or_default(),
            mode: s.mode.unwrap_or_default(),
            jacobians: s.jacobians.unwrap_or(d.jacobians),
            update_iterations: s.update_iterations.unwrap_or(d.update_iterations),
            measurement,
            bearing_only: s.bearing_only.unwrap_or_default(),
            new_landmark_threshold,
            innovation_gate_probability: s.innovation_gate_probability,
            jcbb_max_nodes: s.jcbb_max_nodes.unwrap_or_else(default_jcbb_max_nodes),
            confirm_count,
            confirm_window_scans,
            loop_closure_min_support: s
                .loop_closure_min_support
                .unwrap_or(d.loop_closure_min_support),
            loop_closure_innovation_ratio: s
                .loop_closure_innovation_ratio
                .unwrap_or_else(default_loop_closure_innovation_ratio),
            linearity_threshold: s.linearity_threshold.unwrap_or(d.linearity_threshold),
            nis_window: s.nis_window.unwrap_or_else(default_nis_window),
            nis_test_probability: s
                .nis_test_probability
                .unwrap_or_else(default_nis_test_probability),
            motion_noise_scaling: s.motion_noise_scaling.unwrap_or_default(),
            range_noise_fraction: s.range_noise_fraction.unwrap_or(0.0),
            kernel: s.kernel.unwrap_or_default(),
            kernel_threads: s.kernel_threads.unwrap_or(0),
        }
    }
}
