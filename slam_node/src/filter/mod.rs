//! The joint-state EKF: state `[x, y, θ, L1x, L1y, …]` and covariance `P`.
//!
//! Every method of [`EkfSlam`] is in this module tree, one job per file:
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the state, construction, read access |
//! | `predict.rs` | prediction (standard or first-estimates Jacobians) |
//! | `update.rs` | the range/bearing scan update and first-sighting initialization |
//! | `associate.rs` | the call into [`crate::association`] and what its decisions become |
//! | `correction.rs` | the batched Joseph-form correction every update ends in |
//! | `iterated.rs` | the iterated EKF's relinearisation |
//! | `inspect.rs` | what an update computed, recorded on request |
//! | `invariant.rs` | the invariant EKF's retraction and covariance transport |
//! | `linearity.rs` | the linearity test of a range/bearing pairing |
//! | `nis_window.rs` | the windowed NIS consistency test |
//! | `map.rs` | removing landmarks; tentative landmarks ([`crate::map_management`]) |
//! | `undelayed/` | the bearing-only scan update (undelayed initialization) |
//! | `types.rs` | outcomes, report, errors, landmark view |
//!
//! The detection and sensor types and the reject reasons are shared with association and
//! re-exported here.
//!
//! Cost model (n = state dimension, m = measurement rows in a scan):
//! - prediction touches only the robot rows/columns of `P`: O(n);
//! - a scan update is one batched correction with the compact, sparse `H`
//!   (robot columns plus two per observed landmark): O(n·m) for `P Hᵀ` and the gain,
//!   one O(n²·m) symmetric low-rank update of `P`, never O(n³); the Cholesky of `S` is
//!   O(m³) and the gain O(n·m²) ([`correction_flops`] counts them), run by the kernel of
//!   [`crate::dense`] the configuration selects;
//! - a new landmark appends two rows/columns: O(n), amortised growth of the buffer.

mod associate;
mod correction;
pub mod inspect;
mod invariant;
mod iterated;
mod linearity;
mod map;
mod nis_window;
mod predict;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;
mod types;
mod undelayed;
mod update;

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

pub use crate::measurement::{Observation, RejectReason, SensorSetup};
pub use correction::correction_flops;
pub use nis_window::{NisTest, NisVerdict};
pub use types::{FilterError, LandmarkView, ObservationOutcome, ScanReport, UpdateStats};

use crate::association::Associator;
use crate::config::FilterConfig;
use crate::covariance::JointCovariance;
use crate::map_management::MapManager;
use crate::state::Slot;
use slam_math::angle::wrap_angle;

/// Joint-state EKF-SLAM.
#[derive(Debug, Clone)]
pub struct EkfSlam {
    pub(crate) config: FilterConfig,
    pub(crate) mean: Vec<f64>,
    pub(crate) cov: JointCovariance,
    /// Features in state order. Bearing-only hypotheses and inverse-depth features are
    /// slots too, but only points are in `by_id` and listed as landmarks.
    pub(crate) slots: Vec<Slot>,
    pub(crate) by_id: HashMap<u32, usize>,
    next_id: u32,
    /// Bearing-only bookkeeping between scans.
    pub(crate) bearing_only: undelayed::BearingOnlyState,
    /// Gates, spatial index and counters of data association.
    pub(crate) association: Associator,
    /// Tentative landmarks.
    pub(crate) map_manager: MapManager,
    /// First-estimates Jacobians: the robot position of the latest prior `x̂_{k|k−1}`.
    prior_position: Vector2<f64>,
    /// First-estimates Jacobians: each point landmark's position when it was placed.
    first_estimates: HashMap<u32, Vector2<f64>>,
    /// Update inspection, when turned on ([`inspect`]).
    pub(crate) inspector: Option<Box<inspect::Inspector>>,
    /// The windowed NIS test.
    pub(crate) nis_window: nis_window::NisWindow,
    /// Counters of the linearity test.
    pub(crate) update_stats: UpdateStats,
    /// Localization only: the landmarks are consider states (see
    /// [`EkfSlam::set_map_fixed`]).
    pub(crate) map_fixed: bool,
}

/// Capacity reserved up front, in landmarks: avoids the first few reallocations.
const INITIAL_LANDMARK_CAPACITY: usize = 16;

impl EkfSlam {
    /// A filter at `initial_pose` with an empty map.
    pub fn new(config: &FilterConfig, initial_pose: [f64; 3]) -> Result<Self, FilterError> {
        config.validate().map_err(FilterError::InvalidConfig)?;
        if !initial_pose.iter().all(|v| v.is_finite()) {
            return Err(FilterError::InvalidConfig(format!(
                "initial pose must be finite, got {initial_pose:?}"
            )));
        }
        let s = &config.initial_pose_std;
        let p0 = DMatrix::from_diagonal(&DVector::from_vec(vec![
            s.x_m.powi(2),
            s.y_m.powi(2),
            s.theta_rad.powi(2),
        ]));
        let mut mean = Vec::with_capacity(3 + 2 * INITIAL_LANDMARK_CAPACITY);
        mean.extend_from_slice(&[
            initial_pose[0],
            initial_pose[1],
            wrap_angle(initial_pose[2]),
        ]);
        Ok(Self {
            config: config.clone(),
            mean,
            cov: JointCovariance::new(&p0, 3 + 2 * INITIAL_LANDMARK_CAPACITY),
            slots: Vec::new(),
            by_id: HashMap::new(),
            next_id: 0,
            bearing_only: Default::default(),
            association: Associator::new(config),
            map_manager: MapManager::new(config),
            prior_position: Vector2::new(initial_pose[0], initial_pose[1]),
            first_estimates: HashMap::new(),
            inspector: None,
            nis_window: nis_window::NisWindow::new(
                config.nis_window as usize,
                config.nis_test_probability,
            ),
            update_stats: UpdateStats::default(),
            map_fixed: false,
        })
    }

    /// Holds the map fixed (localization only) or lets SLAM go on.
    ///
    /// Fixed, the landmarks become *consider* states (Schmidt–Kalman): every update uses
    /// their covariance and their correlation with the robot, but its gain is zero on their
    /// rows, so their means never move and no landmark is created or removed; detections
    /// of nothing in the map are rejected as `not_in_fixed_map`. The covariance update is
    /// the Joseph form for that gain, so it stays consistent (the correction module has the
    /// algebra). Meant for a map loaded from a file, to localize in it.
    pub fn set_map_fixed(&mut self, fixed: bool) {
        self.map_fixed = fixed;
    }

    /// Whether the map is held fixed ([`EkfSlam::set_map_fixed`]).
    pub fn map_fixed(&self) -> bool {
        self.map_fixed
    }

    /// Cumulative counters of the linearity test of the update.
    pub fn update_stats(&self) -> &UpdateStats {
        &self.update_stats
    }

    /// Records a fused scan's NIS in the window and returns the windowed test.
    pub(crate) fn record_nis(&mut self, nis: Option<f64>, dof: usize) -> Option<NisTest> {
        if let Some(v) = nis {
            self.nis_window.push(v, dof);
        }
        self.nis_window.test()
    }

    /// Takes `config` from the next step on, keeping the estimate: meant for the keys that
    /// may change while the filter runs (the motion and observation noise, the association
    /// gates); association takes only its gates, map management keeps the settings it was
    /// built with.
    pub fn retune(&mut self, config: &FilterConfig) -> Result<(), FilterError> {
        config.validate().map_err(FilterError::InvalidConfig)?;
        self.config = config.clone();
        self.association.retune(config);
        Ok(())
    }

    /// The configuration in force.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// The sensor set-up from the configuration.
    pub fn default_sensor(&self) -> SensorSetup {
        SensorSetup {
            mount: self.config.mount(),
            noise: self.config.observation_noise_std,
        }
    }

    /// Puts the robot at `pose` with covariance `cov` (x, y, θ), keeping the map: the
    /// robot–map cross-covariances become zero, since a pose given from outside (an
    /// operator's estimate, a relocalization) carries no information about the map. The
    /// joint covariance stays PSD: it becomes block-diagonal with `cov` and the map's own
    /// (PSD) block. Refuses a non-finite pose or a `cov` that is not symmetric PSD, leaving
    /// the state unchanged.
    pub fn set_pose(&mut self, pose: [f64; 3], cov: &Matrix3<f64>) -> Result<(), FilterError> {
        if !pose.iter().chain(cov.iter()).all(|v| v.is_finite()) {
            return Err(FilterError::InvalidInput(format!(
                "pose {pose:?} or its covariance is not finite"
            )));
        }
        let scale = cov.abs().max().max(f64::MIN_POSITIVE);
        if (cov - cov.transpose()).abs().max() > 1e-9 * scale {
            return Err(FilterError::InvalidInput(
                "the pose covariance is not symmetric".into(),
            ));
        }
        let eigen = cov.symmetric_eigen();
        let min_eigen = eigen.eigenvalues.min();
        if min_eigen < -1e-12 * scale {
            return Err(FilterError::InvalidInput(format!(
                "the pose covariance is not positive semi-definite (eigenvalue {min_eigen:e})"
            )));
        }
        // The tolerance above is relative to the largest entry, so a matrix with one huge
        // entry may pass with a small negative eigenvalue (even a negative variance): what
        // is stored is its nearest PSD matrix, the eigenvalues clipped at zero, whose
        // variances are sums of non-negative terms.
        let clipped = eigen.eigenvalues.map(|l| l.max(0.0));
        let psd =
            eigen.eigenvectors * Matrix3::from_diagonal(&clipped) * eigen.eigenvectors.transpose();
        // Halved before the sum: near the largest float, `psd + psdᵀ` itself overflows.
        let cov = &(psd * 0.5 + psd.transpose() * 0.5);
        if !cov.iter().all(|v| v.is_finite()) {
            return Err(FilterError::InvalidInput(
                "the pose covariance overflows".into(),
            ));
        }
        self.mean[0] = pose[0];
        self.mean[1] = pose[1];
        self.mean[2] = wrap_angle(pose[2]);
        self.cov.reset_robot(cov);
        self.prior_position = Vector2::new(pose[0], pose[1]);
        Ok(())
    }

    /// Robot pose `[x, y, θ]`.
    pub fn pose(&self) -> [f64; 3] {
        [self.mean[0], self.mean[1], self.mean[2]]
    }

    pub(crate) fn pose_vec(&self) -> Vector3<f64> {
        Vector3::new(self.mean[0], self.mean[1], self.mean[2])
    }

    /// Covariance of the robot pose.
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.cov.get(i, j))
    }

    /// The joint mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The joint covariance as a full symmetric copy: O(n²), for messages and tests.
    pub fn covariance_matrix(&self) -> DMatrix<f64> {
        self.cov.to_matrix()
    }

    /// Element `(i, j)` of the joint covariance.
    pub fn covariance_at(&self, i: usize, j: usize) -> f64 {
        self.cov.get(i, j)
    }

    /// The covariance storage (capacity, element access without copies).
    pub fn covariance_storage(&self) -> &JointCovariance {
        &self.cov
    }

    /// Number of mapped landmarks (bearing-only hypotheses and inverse-depth features
    /// not counted: see [`EkfSlam::hypotheses`]).
    pub fn landmark_count(&self) -> usize {
        self.slots.iter().filter(|s| s.kind.is_point()).count()
    }

    /// Map IDs in state order.
    pub fn landmark_ids(&self) -> impl Iterator<Item = u32> + '_ {
        self.slots
            .iter()
            .filter(|s| s.kind.is_point())
            .map(|s| s.id)
    }

    /// All mapped landmarks, in state order.
    pub fn landmarks(&self) -> impl Iterator<Item = LandmarkView> + '_ {
        self.slots
            .iter()
            .filter(|s| s.kind.is_point())
            .map(|s| self.view_of(s))
    }

    /// State indices of the robot and the point landmarks, in state order:
    /// `[0, 1, 2, o₁, o₁+1, …]`. Bearing-only hypotheses and inverse-depth features are
    /// left out; selecting these rows and columns of `(x, P)` is their exact marginal.
    pub fn point_state_indices(&self) -> Vec<usize> {
        let mut idx = vec![0, 1, 2];
        for s in self.slots.iter().filter(|s| s.kind.is_point()) {
            idx.push(s.offset);
            idx.push(s.offset + 1);
        }
        idx
    }

    /// One landmark by map ID.
    pub fn landmark(&self, id: u32) -> Option<LandmarkView> {
        self.by_id.get(&id).map(|&k| self.view_of(&self.slots[k]))
    }

    fn view_of(&self, s: &Slot) -> LandmarkView {
        let o = s.offset;
        LandmarkView {
            id: s.id,
            x_m: self.mean[o],
            y_m: self.mean[o + 1],
            covariance: Matrix2::new(
                self.cov.get(o, o),
                self.cov.get(o, o + 1),
                self.cov.get(o + 1, o),
                self.cov.get(o + 1, o + 1),
            ),
            observations: s.observations,
        }
    }
}
