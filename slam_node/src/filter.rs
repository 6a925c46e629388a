//! The joint-state EKF: state `[x, y, θ, L1x, L1y, …]` and covariance `P`.
//!
//! Cost model (n = state dimension, m = measurement rows in a scan):
//! - prediction touches only the robot rows/columns of `P`: O(n);
//! - a scan update is one batched correction with the compact, sparse `H`
//!   (robot columns plus two per observed landmark): O(n·m) for `P Hᵀ` and the gain,
//!   one O(n²·m) symmetric low-rank update of `P`, never O(n³);
//! - a new landmark appends two rows/columns: O(n), amortised growth of the buffer.

use std::collections::HashMap;

use nalgebra::{Cholesky, DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

use crate::angle::wrap_angle;
use crate::association::{ScanAssociationState, UnknownDecision};
use crate::bearing_only::FeatureKind;
use crate::config::{
    AssociationMode, FilterConfig, FilterMode, JacobianPoint, MeasurementKind, ObservationNoiseStd,
};
use crate::covariance::JointCovariance;
use crate::initialization::inverse_observation;
use crate::motion_model::{propagate, MotionInput};
use crate::observation_model::{predict, SensorMount};

/// One range/bearing detection in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Measured range (m), ≥ 0.
    pub range_m: f64,
    /// Measured bearing in the sensor frame (rad), in [−π, π].
    pub bearing_rad: f64,
    /// Landmark ID when the sensor supplies one.
    pub id: Option<u32>,
}

/// How the sensor that produced a scan is mounted and how noisy it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSetup {
    /// Sensor pose on the robot.
    pub mount: SensorMount,
    /// σ of range and bearing.
    pub noise: ObservationNoiseStd,
}

/// Why an observation was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RejectReason {
    /// NaN or ∞ in range or bearing.
    NonFinite,
    /// Range below zero.
    NegativeRange,
    /// Bearing outside [−π, π].
    BearingOutOfRange,
    /// Known-ID association and the detection has no ID.
    MissingId,
    /// The same ID twice in one scan: neither can be trusted over the other.
    DuplicateId,
    /// Within the gate of a landmark another detection already claimed.
    Ambiguous,
    /// The predicted landmark sits on the sensor; the observation is undefined.
    DegenerateGeometry,
    /// The pairing failed the innovation gate `d² ≤ χ²₂(innovation_gate_probability)`.
    InnovationGate,
    /// No landmark within the association gate, but one within the new-landmark gate:
    /// too ambiguous to create a landmark (Bailey's GATE_REJECT < d² < GATE_AUGMENT).
    BetweenGates,
    /// JCBB: individually compatible with some landmark, but not part of the largest
    /// jointly compatible hypothesis.
    NotJointlyCompatible,
    /// A loop-closure pairing (large innovation covariance) with fewer than
    /// `loop_closure_min_support` such pairings in its scan.
    UnsupportedLoopClosure,
}

impl RejectReason {
    /// Short snake_case name, for counters and log lines.
    pub fn as_str(&self) -> &'static str {
        match self {
            RejectReason::NonFinite => "non_finite",
            RejectReason::NegativeRange => "negative_range",
            RejectReason::BearingOutOfRange => "bearing_out_of_range",
            RejectReason::MissingId => "missing_id",
            RejectReason::DuplicateId => "duplicate_id",
            RejectReason::Ambiguous => "ambiguous",
            RejectReason::DegenerateGeometry => "degenerate_geometry",
            RejectReason::InnovationGate => "innovation_gate",
            RejectReason::BetweenGates => "between_gates",
            RejectReason::NotJointlyCompatible => "not_jointly_compatible",
            RejectReason::UnsupportedLoopClosure => "unsupported_loop_closure",
        }
    }
}

/// What happened to one observation of a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObservationOutcome {
    /// Fused into the state as a re-observation of this landmark.
    Updated {
        /// Map ID.
        landmark_id: u32,
    },
    /// First sighting: this landmark was added.
    Initialized {
        /// Map ID.
        landmark_id: u32,
    },
    /// Re-observation ignored (odometry-only baseline).
    Ignored {
        /// Map ID.
        landmark_id: u32,
    },
    /// Not used.
    Rejected {
        /// Why.
        reason: RejectReason,
    },
}

impl ObservationOutcome {
    /// The map landmark this observation was attributed to, if any.
    pub fn landmark_id(&self) -> Option<u32> {
        match *self {
            ObservationOutcome::Updated { landmark_id }
            | ObservationOutcome::Initialized { landmark_id }
            | ObservationOutcome::Ignored { landmark_id } => Some(landmark_id),
            ObservationOutcome::Rejected { .. } => None,
        }
    }
}

/// Result of one scan update.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanReport {
    /// One outcome per input observation, in input order.
    pub outcomes: Vec<ObservationOutcome>,
    /// Normalised innovation squared of the batch, when anything was fused.
    pub nis: Option<f64>,
    /// Degrees of freedom of `nis` (measurement rows fused).
    pub nis_dof: usize,
}

/// Errors of the filter API. The state is unchanged whenever one is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The configuration is unusable.
    #[error("invalid filter configuration: {0}")]
    InvalidConfig(String),
    /// An input value is unusable.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The update would have produced a non-finite or non-positive-definite quantity.
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// A read-only view of one mapped landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkView {
    /// Map ID (the detection ID in known-ID mode, a running number otherwise).
    pub id: u32,
    /// Estimated x (m).
    pub x_m: f64,
    /// Estimated y (m).
    pub y_m: f64,
    /// Marginal 2×2 covariance of the position.
    pub covariance: Matrix2<f64>,
    /// How many observations were fused into (or placed) this landmark.
    pub observations: u32,
}

/// A feature of the map: where its coordinates live in the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slot {
    pub id: u32,
    pub offset: usize,
    pub observations: u32,
    /// Point landmark, or a bearing-only feature (hypothesis, inverse depth): its dimension.
    pub kind: FeatureKind,
}

/// Rows of the measurement model for one observed landmark.
#[derive(Debug, Clone)]
pub(crate) struct RowBlock {
    /// Slot index of the landmark.
    pub slot: usize,
    /// k × 3 Jacobian with respect to the robot pose.
    pub h_robot: DMatrix<f64>,
    /// k × d Jacobian with respect to the feature (d = 2 for a point, 4 for inverse depth).
    pub h_landmark: DMatrix<f64>,
    /// Innovation `z − h(x)`, angles wrapped.
    pub innovation: DVector<f64>,
    /// Measurement noise.
    pub r: DMatrix<f64>,
}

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
    pub(crate) bearing_only: crate::bearing_only::BearingOnlyState,
    /// Gates, spatial index and counters of data association.
    pub(crate) association: ScanAssociationState,
    /// Tentative landmarks.
    pub(crate) map_manager: crate::map_management::MapManager,
    /// First-estimates Jacobians: the robot position of the latest prior `x̂_{k|k−1}`.
    prior_position: Vector2<f64>,
    /// First-estimates Jacobians: each point landmark's position when it was placed.
    first_estimates: HashMap<u32, Vector2<f64>>,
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
            association: ScanAssociationState::new(config),
            map_manager: crate::map_management::MapManager::new(config),
            prior_position: Vector2::new(initial_pose[0], initial_pose[1]),
            first_estimates: HashMap::new(),
        })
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

    /// Robot pose `[x, y, θ]`.
    pub fn pose(&self) -> [f64; 3] {
        [self.mean[0], self.mean[1], self.mean[2]]
    }

    fn pose_vec(&self) -> Vector3<f64> {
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

    /// Removes a landmark and its rows/columns of `P` (O(n²) moves, no refactorisation).
    /// Returns whether it existed. Marginalising a Gaussian is exactly dropping its rows
    /// and columns, so the remaining belief is unchanged.
    /// A landmark still being initialized (bearing-only) loses all its hypotheses.
    pub fn remove_landmark(&mut self, id: u32) -> bool {
        let Some(k) = self.by_id.remove(&id) else {
            return self.remove_pending(id);
        };
        self.remove_slot(k);
        self.association.index.remove_id(id);
        self.map_manager.forget(id);
        true
    }

    /// Removes slot `k` and its rows/columns; re-indexes the later points.
    pub(crate) fn remove_slot(&mut self, k: usize) -> Slot {
        let slot = self.slots.remove(k);
        if slot.kind.is_point() {
            self.first_estimates.remove(&slot.id);
        }
        let dim = slot.kind.dim();
        self.cov.remove(slot.offset, dim);
        self.mean.drain(slot.offset..slot.offset + dim);
        for s in &mut self.slots[k..] {
            s.offset -= dim;
        }
        for (i, s) in self.slots.iter().enumerate().skip(k) {
            if s.kind.is_point() {
                self.by_id.insert(s.id, i);
            }
        }
        slot
    }

    /// Prediction: `x_r ← f(x_r, u)`, `P_rr ← F P_rr Fᵀ + G Q Gᵀ`, `P_rm ← F P_rm`.
    /// Landmark rows are untouched and the cross block is deferred (see
    /// [`JointCovariance`]), so a prediction costs O(1).
    pub fn predict(&mut self, input: &MotionInput) -> Result<(), FilterError> {
        input.validate().map_err(FilterError::InvalidInput)?;
        let mut step = propagate(&self.pose_vec(), input, &self.config.motion_noise());
        if self.config.jacobians == JacobianPoint::FirstEstimates {
            // Φ = [[1, 0, −(ŷ_{k+1|k} − ŷ_{k|k−1})], [0, 1, x̂_{k+1|k} − x̂_{k|k−1}], [0, 0, 1]]:
            // the standard F has the posterior x̂_{k|k} where FEJ keeps the prior x̂_{k|k−1}.
            step.f[(0, 2)] = -(step.pose[1] - self.prior_position.y);
            step.f[(1, 2)] = step.pose[0] - self.prior_position.x;
        }
        self.prior_position = Vector2::new(step.pose[0], step.pose[1]);
        self.cov.apply_robot_motion(&step.f, &step.q_pose);
        self.mean[0] = step.pose[0];
        self.mean[1] = step.pose[1];
        self.mean[2] = step.pose[2];
        Ok(())
    }

    /// Scan update with the configured sensor.
    pub fn update(&mut self, observations: &[Observation]) -> Result<ScanReport, FilterError> {
        let sensor = self.default_sensor();
        self.update_with(observations, &sensor)
    }

    /// Scan update: validate, associate, fuse all re-observations in one batched correction,
    /// then place the new landmarks from the corrected pose. A first sighting is never
    /// fused as a correction as well.
    pub fn update_with(
        &mut self,
        observations: &[Observation],
        sensor: &SensorSetup,
    ) -> Result<ScanReport, FilterError> {
        if self.config.measurement == MeasurementKind::BearingOnly {
            return self.update_bearing_only(observations, sensor);
        }
        let noise = &sensor.noise;
        if !(noise.range_m.is_finite()
            && noise.range_m > 0.0
            && noise.bearing_rad.is_finite()
            && noise.bearing_rad > 0.0)
        {
            return Err(FilterError::InvalidInput(format!(
                "sensor noise must be finite and > 0, got {noise:?}"
            )));
        }
        let mut outcomes: Vec<Option<ObservationOutcome>> = observations
            .iter()
            .map(|o| validate_observation(o).map(|reason| ObservationOutcome::Rejected { reason }))
            .collect();
        let decisions = self.associate(observations, &mut outcomes, sensor);

        let r = Matrix2::new(noise.range_m.powi(2), 0.0, 0.0, noise.bearing_rad.powi(2));
        let pose = self.pose_vec();
        let mut blocks = Vec::new();
        let mut fused = Vec::new();
        for (i, d) in decisions.iter().enumerate() {
            let Some(AssocResult::Existing(slot)) = d else {
                continue;
            };
            let id = self.slots[*slot].id;
            if self.config.mode == FilterMode::OdometryOnly {
                outcomes[i] = Some(ObservationOutcome::Ignored { landmark_id: id });
                continue;
            }
            let o = &observations[i];
            let off = self.slots[*slot].offset;
            let l = Vector2::new(self.mean[off], self.mean[off + 1]);
            let Some(pred) = predict(&pose, &l, &sensor.mount) else {
                outcomes[i] = Some(ObservationOutcome::Rejected {
                    reason: RejectReason::DegenerateGeometry,
                });
                continue;
            };
            // ν = z − h(x), bearing wrapped
            let nu = DVector::from_vec(vec![
                o.range_m - pred.range_m,
                wrap_angle(o.bearing_rad - pred.bearing_rad),
            ]);
            // FEJ: H at the robot prior (the current mean) and the landmark's first estimate.
            let jac = match self.first_estimates.get(&id) {
                Some(first) if self.config.jacobians == JacobianPoint::FirstEstimates => {
                    predict(&pose, first, &sensor.mount).unwrap_or(pred)
                }
                _ => pred,
            };
            blocks.push(RowBlock {
                slot: *slot,
                h_robot: DMatrix::from_iterator(2, 3, jac.h_robot.iter().copied()),
                h_landmark: DMatrix::from_iterator(2, 2, jac.h_landmark.iter().copied()),
                innovation: nu,
                r: DMatrix::from_iterator(2, 2, r.iter().copied()),
            });
            fused.push((i, id));
        }
        if self.config.update_iterations > 1 && !blocks.is_empty() {
            let z: Vec<&Observation> = fused.iter().map(|&(i, _)| &observations[i]).collect();
            self.iterate_linearisation(&mut blocks, &z, &sensor.mount)?;
        }
        let nis = if blocks.is_empty() {
            None
        } else {
            let nis = self.joint_update(&blocks)?;
            for &(i, id) in &fused {
                outcomes[i] = Some(ObservationOutcome::Updated { landmark_id: id });
                let k = self.by_id[&id];
                self.slots[k].observations += 1;
            }
            Some(nis)
        };
        let nis_dof = if nis.is_some() { 2 * fused.len() } else { 0 };

        for (i, d) in decisions.iter().enumerate() {
            if let Some(AssocResult::New(id)) = d {
                let o = &observations[i];
                self.add_landmark(*id, o.range_m, o.bearing_rad, sensor);
                outcomes[i] = Some(ObservationOutcome::Initialized { landmark_id: *id });
            }
        }
        let outcomes: Vec<ObservationOutcome> = outcomes
            .into_iter()
            .map(|o| o.expect("every observation has an outcome"))
            .collect();
        self.manage_map(&outcomes);
        Ok(ScanReport {
            outcomes,
            nis,
            nis_dof,
        })
    }

    /// Decides for each still-valid observation: an existing slot, or a new landmark ID.
    fn associate(
        &mut self,
        observations: &[Observation],
        outcomes: &mut [Option<ObservationOutcome>],
        sensor: &SensorSetup,
    ) -> Vec<Option<AssocResult>> {
        let mut result = vec![None; observations.len()];
        match self.config.association {
            AssociationMode::Known => {
                let mut count: HashMap<u32, usize> = HashMap::new();
                for (i, o) in observations.iter().enumerate() {
                    if outcomes[i].is_some() {
                        continue;
                    }
                    match o.id {
                        None => {
                            outcomes[i] = Some(ObservationOutcome::Rejected {
                                reason: RejectReason::MissingId,
                            })
                        }
                        Some(id) => *count.entry(id).or_default() += 1,
                    }
                }
                for (i, o) in observations.iter().enumerate() {
                    if outcomes[i].is_some() {
                        continue;
                    }
                    let id = o.id.expect("checked above");
                    if count[&id] > 1 {
                        outcomes[i] = Some(ObservationOutcome::Rejected {
                            reason: RejectReason::DuplicateId,
                        });
                        continue;
                    }
                    result[i] = Some(match self.by_id.get(&id) {
                        Some(&slot) => AssocResult::Existing(slot),
                        None => AssocResult::New(id),
                    });
                }
                self.gate_known(observations, outcomes, &mut result, sensor);
            }
            // Spatial index, then nearest neighbour or JCBB, then the gates
            // (crate::association::scan).
            AssociationMode::NearestNeighbour | AssociationMode::Jcbb => {
                let decisions = self.associate_unknown(observations, outcomes, sensor);
                for (i, d) in decisions.into_iter().enumerate() {
                    match d {
                        Some(UnknownDecision::Existing(slot)) => {
                            result[i] = Some(AssocResult::Existing(slot))
                        }
                        Some(UnknownDecision::New) => {
                            result[i] = Some(AssocResult::New(self.fresh_id()))
                        }
                        Some(UnknownDecision::Rejected(reason)) => {
                            outcomes[i] = Some(ObservationOutcome::Rejected { reason })
                        }
                        None => {}
                    }
                }
            }
        }
        result
    }

    fn fresh_id(&mut self) -> u32 {
        while self.by_id.contains_key(&self.next_id) {
            self.next_id += 1;
        }
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    /// Places a landmark from its first sighting:
    /// `L = g(x_r, z)`, `P_LL = G_r P_rr G_rᵀ + G_z R G_zᵀ`, `P_Lx = G_r P_r·`.
    fn add_landmark(&mut self, id: u32, range_m: f64, bearing_rad: f64, sensor: &SensorSetup) {
        let inv = inverse_observation(&self.pose_vec(), range_m, bearing_rad, &sensor.mount);
        let r = Matrix2::new(
            sensor.noise.range_m.powi(2),
            0.0,
            0.0,
            sensor.noise.bearing_rad.powi(2),
        );
        let robot_cols = self.cov.gather_columns(&[0, 1, 2]); // n × 3 = P_·r = P_r·ᵀ
        let g_r = DMatrix::from_iterator(2, 3, inv.g_robot.iter().copied());
        let cross = &g_r * robot_cols.transpose(); // 2 × n
        let prr = self.pose_covariance();
        let block = inv.g_robot * prr * inv.g_robot.transpose()
            + inv.g_measurement * r * inv.g_measurement.transpose();
        let offset = self.cov.dim();
        self.cov
            .push(&cross, &DMatrix::from_iterator(2, 2, block.iter().copied()));
        self.mean.push(inv.landmark.x);
        self.mean.push(inv.landmark.y);
        self.first_estimates.insert(id, inv.landmark);
        self.by_id.insert(id, self.slots.len());
        self.slots.push(Slot {
            id,
            offset,
            observations: 1,
            kind: FeatureKind::Point,
        });
    }

    /// Iterated EKF: Gauss–Newton on the compact state `c` (robot + observed landmarks)
    /// before the one full correction. With the prior `x̂` and iterate `x_i`:
    /// ```text
    /// r_i = z − h(x_i) − H_i (x̂ − x_i)          (bearing part wrapped)
    /// x_{i+1} = x̂ + P_c H_iᵀ (H_i P_c H_iᵀ + R)⁻¹ r_i
    /// ```
    /// Only `P[c, c]` enters, so an iteration costs O(|c|³) whatever the map size. On
    /// return the blocks hold `H` at the last iterate and `r` as innovation, so
    /// `joint_update` applies `x̂ + K r` and the Joseph form with that `H`.
    fn iterate_linearisation(
        &self,
        blocks: &mut [RowBlock],
        z: &[&Observation],
        mount: &SensorMount,
    ) -> Result<(), FilterError> {
        let mut cols = vec![0usize, 1, 2];
        for b in blocks.iter() {
            let off = self.slots[b.slot].offset;
            cols.push(off);
            cols.push(off + 1);
        }
        let p_c = self.cov.gather_block(&cols);
        let prior = DVector::from_iterator(cols.len(), cols.iter().map(|&c| self.mean[c]));
        let m = 2 * blocks.len();
        let mut r_mat = DMatrix::zeros(m, m);
        for (k, b) in blocks.iter().enumerate() {
            r_mat.view_mut((2 * k, 2 * k), (2, 2)).copy_from(&b.r);
        }
        // H and r = z − h(x) − H (x̂ − x) linearised at the iterate x.
        let linearise = |x: &DVector<f64>| -> Option<(DMatrix<f64>, DVector<f64>)> {
            let mut h = DMatrix::zeros(m, cols.len());
            let mut r = DVector::zeros(m);
            let pose = Vector3::new(x[0], x[1], x[2]);
            let mut dx = &prior - x;
            dx[2] = wrap_angle(dx[2]);
            for (k, o) in z.iter().enumerate() {
                let l = Vector2::new(x[3 + 2 * k], x[4 + 2 * k]);
                let pred = predict(&pose, &l, mount)?;
                h.view_mut((2 * k, 0), (2, 3)).copy_from(&pred.h_robot);
                h.view_mut((2 * k, 3 + 2 * k), (2, 2))
                    .copy_from(&pred.h_landmark);
                let lin = h.rows(2 * k, 2) * &dx;
                r[2 * k] = o.range_m - pred.range_m - lin[0];
                r[2 * k + 1] = wrap_angle(o.bearing_rad - pred.bearing_rad) - lin[1];
            }
            Some((h, r))
        };
        let mut x = prior.clone();
        for _ in 1..self.config.update_iterations {
            let Some((h, r)) = linearise(&x) else { break };
            let s = &h * &p_c * h.transpose() + &r_mat;
            let Some(chol) = Cholesky::new((&s + s.transpose()) * 0.5) else {
                break;
            };
            let mut next = &prior + &p_c * h.transpose() * chol.solve(&r);
            next[2] = wrap_angle(next[2]);
            if !next.iter().all(|v| v.is_finite()) {
                break;
            }
            let mut step = &next - &x;
            step[2] = wrap_angle(step[2]);
            x = next;
            if step.amax() < 1e-10 {
                break;
            }
        }
        // A failed relinearisation keeps the last good iterate (at worst the prior: plain EKF).
        if let Some((h, r)) = linearise(&x) {
            for (k, b) in blocks.iter_mut().enumerate() {
                b.h_robot.copy_from(&h.view((2 * k, 0), (2, 3)));
                b.h_landmark.copy_from(&h.view((2 * k, 3 + 2 * k), (2, 2)));
                b.innovation.copy_from(&r.rows(2 * k, 2));
            }
        }
        Ok(())
    }

    /// One batched EKF correction with a sparse `H`. Returns the NIS of the batch.
    ///
    /// With the compact `H_c` over the touched columns `c` (robot + observed landmarks):
    /// ```text
    /// B = P Hᵀ = P[:, c] H_cᵀ            (n × m)
    /// S = H P Hᵀ + R = H_c B[c, :] + R = L Lᵀ
    /// V = B L⁻ᵀ,  K = V L⁻¹ = B S⁻¹,  x ← x + K ν = x + V (L⁻¹ ν)
    /// Joseph:  P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ
    ///            = P − K Bᵀ − B Kᵀ + K S Kᵀ
    ///            = P − B S⁻¹ Bᵀ + D S⁻¹ Dᵀ,   D = K S − B = V Lᵀ − B
    ///            = P − V Vᵀ + E Eᵀ,           E = D L⁻ᵀ
    /// ```
    /// The last line is the Joseph form exactly, for whatever gain was computed: `E Eᵀ` is
    /// the PSD price of the gain's error. Our `K` comes from the same factor, so `E` is
    /// rounding-sized; it is applied whenever it reaches P's own rounding level.
    /// Each term is a rank-m symmetric update computed on the upper triangle only.
    pub(crate) fn joint_update(&mut self, blocks: &[RowBlock]) -> Result<f64, FilterError> {
        let mut cols: Vec<usize> = vec![0, 1, 2];
        let mut col_of: HashMap<usize, usize> = HashMap::new();
        let m: usize = blocks.iter().map(|b| b.innovation.len()).sum();
        for b in blocks {
            let off = self.slots[b.slot].offset;
            let d = b.h_landmark.ncols();
            debug_assert_eq!(d, self.slots[b.slot].kind.dim(), "feature Jacobian width");
            col_of.entry(off).or_insert_with(|| {
                cols.extend(off..off + d);
                cols.len() - d
            });
        }
        let mut h_c = DMatrix::zeros(m, cols.len());
        let mut nu = DVector::zeros(m);
        let mut r = DMatrix::zeros(m, m);
        let mut row = 0;
        for b in blocks {
            let k = b.innovation.len();
            let c = col_of[&self.slots[b.slot].offset];
            h_c.view_mut((row, 0), (k, 3)).copy_from(&b.h_robot);
            h_c.view_mut((row, c), (k, b.h_landmark.ncols()))
                .copy_from(&b.h_landmark);
            nu.rows_mut(row, k).copy_from(&b.innovation);
            r.view_mut((row, row), (k, k)).copy_from(&b.r);
            row += k;
        }
        if !(h_c.iter().all(|v| v.is_finite()) && nu.iter().all(|v| v.is_finite())) {
            return Err(FilterError::Numerical(
                "non-finite Jacobian or innovation".into(),
            ));
        }
        let p_cols = self.cov.gather_columns(&cols); // n × |c|
        let b = &p_cols * h_c.transpose(); // n × m
        let b_c = DMatrix::from_fn(cols.len(), m, |i, j| b[(cols[i], j)]);
        let mut s = &h_c * b_c + &r;
        s = (&s + s.transpose()) * 0.5;
        let chol = Cholesky::new(s).ok_or_else(|| {
            FilterError::Numerical("innovation covariance S is not positive definite".into())
        })?;
        let l = chol.l();
        let b_t = b.transpose();
        let v_t = l
            .solve_lower_triangular(&b_t)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?; // m × n
        let w = l
            .solve_lower_triangular(&nu)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?; // L⁻¹ ν
        let nis = w.norm_squared();
        let dx = v_t.tr_mul(&w); // K ν = V L⁻¹ ν
        if !(dx.iter().all(|v| v.is_finite())
            && nis.is_finite()
            && v_t.iter().all(|v| v.is_finite()))
        {
            return Err(FilterError::Numerical("non-finite gain".into()));
        }
        // Gain error of the computed K: Dᵀ = L Vᵀ − Bᵀ, Eᵀ = L⁻¹ Dᵀ.
        let d_t = &l * &v_t - &b_t;
        let e_t = l
            .solve_lower_triangular(&d_t)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?;
        let v = v_t.transpose();
        self.cov.add_symmetric_product(&(-&v), &v_t);
        let rounding = f64::EPSILON * self.cov.max_diagonal();
        if e_t.norm_squared() > rounding {
            self.cov.add_symmetric_product(&e_t.transpose(), &e_t);
        }
        for (x, d) in self.mean.iter_mut().zip(dx.iter()) {
            *x += d;
        }
        self.mean[2] = wrap_angle(self.mean[2]);
        Ok(nis)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum AssocResult {
    Existing(usize),
    New(u32),
}

pub(crate) fn validate_observation(o: &Observation) -> Option<RejectReason> {
    if !(o.range_m.is_finite() && o.bearing_rad.is_finite()) {
        return Some(RejectReason::NonFinite);
    }
    if o.range_m < 0.0 {
        return Some(RejectReason::NegativeRange);
    }
    if o.bearing_rad.abs() > std::f64::consts::PI {
        return Some(RejectReason::BearingOutOfRange);
    }
    None
}

#[cfg(test)]
#[path = "filter_tests.rs"]
mod tests;
