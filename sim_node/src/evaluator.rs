//! The evaluator: compares an estimate with the truth, step by step.
//!
//! It sees the truth ([`TruthSnapshot`], [`ScanTruth`], the true landmarks) and an
//! estimate given as plain data ([`PoseEstimate`], [`LandmarkEstimate`],
//! [`AssociationRecord`]) so that it stays independent of the filter's types.
//!
//! # Metrics of a step ([`StepRow`])
//! * pose error `e = [x̂ − x, ŷ − y, wrap(θ̂ − θ)]` (estimate minus truth, heading wrapped
//!   to (−π, π] in radians, reported in degrees), position error `√(e_x² + e_y²)`;
//! * pose NEES `ε = eᵀ P⁻¹ e` (3 dof). `None` — never NaN — when `P` is not positive
//!   definite (e.g. `P₀ = 0` at t = 0);
//! * per-axis ±3σ bounds `3·√P_ii`;
//! * map RMS `√(mean_j ‖m̂_j − m_j‖²)` over the initialized map landmarks matched to a truth
//!   landmark, with the count n of N; the mean 2-dof landmark NEES over the same set;
//! * the filter's NIS, if given;
//! * association scoring of the scan (cumulative wrong associations).
//!
//! # Map-to-truth matching
//! * [`LandmarkMatching::KnownIds`]: map landmark `m` is truth landmark `m` (the filter
//!   uses the detection IDs); a map ID that is no truth ID is spurious.
//! * [`LandmarkMatching::ByInitialization`]: map landmark `m` is the truth landmark of the
//!   detection that initialized it (from the association records). A map landmark
//!   initialized from clutter, or from a truth landmark that already has a map landmark
//!   (a duplicate), is spurious.
//!
//! # Association scoring
//! A *fused* association is a detection used to update an existing map landmark. It is
//! **correct** when the detection's truth landmark `a` equals the truth landmark the map
//! landmark is matched to, and **wrong** otherwise (a detection of `a` — or clutter —
//! fused into a landmark matched to `b ≠ a`). In known-ID mode an initialization from a
//! detection whose truth differs from the reported ID is also counted as wrong.
//! An *opportunity* is a detection of a truth landmark that is already in the map;
//! `precision = correct / fused`, `recall = correct / opportunities`. An opportunity that
//! was rejected, ignored or used to initialize a duplicate is a *missed* association.
//!
//! Records of one scan are processed in two passes: initializations first, then fused
//! updates, so the order of the records does not matter.

use crate::angle::wrap_angle;
use crate::simulator::{ScanTruth, TruthSnapshot};
use crate::stats::nees_band;
use crate::world::TrueLandmark;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use thiserror::Error;

/// Relative pivot threshold below which a covariance counts as singular: a Cholesky pivot
/// `L_ii²` smaller than `1e-12·P_ii` means state `i` is (numerically) determined by the
/// others, so `P⁻¹` does not exist in any useful sense.
const SINGULAR_PIVOT_RATIO: f64 = 1e-12;

/// Estimated pose and its 3×3 covariance (`[x_m, y_m, theta_rad]`, row-major).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseEstimate {
    /// Estimated pose `[x_m, y_m, theta_rad]`.
    pub pose: [f64; 3],
    /// Pose covariance (m², m·rad, rad²), row-major.
    pub covariance: [[f64; 3]; 3],
}

/// One estimated map landmark.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LandmarkEstimate {
    /// The filter's landmark ID.
    pub map_id: u32,
    /// Estimated x, m.
    pub x_m: f64,
    /// Estimated y, m.
    pub y_m: f64,
    /// Marginal 2×2 position covariance, m², row-major.
    pub covariance: [[f64; 2]; 2],
}

/// What the filter did with one detection of a scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct AssociationRecord {
    /// Index of the detection in the scan (and in [`ScanTruth::landmark`]).
    pub detection_index: usize,
    /// The map landmark the detection was fused into or initialized; `None` if it was
    /// rejected or ignored.
    pub map_id: Option<u32>,
    /// `true` if the detection initialized `map_id` (a new landmark).
    pub initialized: bool,
}

/// A normalized innovation squared value with its degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Nis {
    /// NIS value `νᵀ S⁻¹ ν`.
    pub value: f64,
    /// Degrees of freedom (dimension of the stacked innovation).
    pub dof: usize,
}

/// The association records of a scan together with its truth.
#[derive(Debug, Clone, Copy)]
pub struct ScanAssociations<'a> {
    /// One record per detection the filter handled (detections without a record count as
    /// not used).
    pub records: &'a [AssociationRecord],
    /// Truth of the same scan.
    pub truth: &'a ScanTruth,
}

/// Everything the evaluator needs from the estimator at one step.
#[derive(Debug, Clone, Copy)]
pub struct EstimateSnapshot<'a> {
    /// Pose estimate.
    pub pose: &'a PoseEstimate,
    /// Current map.
    pub landmarks: &'a [LandmarkEstimate],
    /// Association records, on steps with a scan.
    pub scan: Option<ScanAssociations<'a>>,
    /// NIS of the update, if the filter reports one.
    pub nis: Option<Nis>,
}

/// How map landmarks are matched to truth landmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandmarkMatching {
    /// Map ID = truth ID (known data association).
    KnownIds,
    /// Map landmark ↦ truth landmark of the detection that initialized it.
    ByInitialization,
}

/// Evaluator errors (inconsistent input).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum EvalError {
    /// An association record points past the end of the scan.
    #[error("association record refers to detection {detection_index} but the scan has {detections} detections")]
    DetectionIndexOutOfRange {
        /// The offending index.
        detection_index: usize,
        /// Number of detections in the scan truth.
        detections: usize,
    },
}

/// Metrics of one step. Angles in the error/σ fields are radians except where the name
/// says `deg`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRow {
    /// Time, s.
    pub time_s: f64,
    /// Position error `√(e_x² + e_y²)`, m.
    pub position_error_m: f64,
    /// Heading error `wrap(θ̂ − θ)`, degrees in (−180, 180].
    pub heading_error_deg: f64,
    /// `x̂ − x`, m.
    pub error_x_m: f64,
    /// `ŷ − y`, m.
    pub error_y_m: f64,
    /// `wrap(θ̂ − θ)`, rad.
    pub error_theta_rad: f64,
    /// `3·√P_xx`, m.
    pub sigma3_x_m: f64,
    /// `3·√P_yy`, m.
    pub sigma3_y_m: f64,
    /// `3·√P_θθ`, rad.
    pub sigma3_theta_rad: f64,
    /// Pose NEES (3 dof); `None` if the covariance is not positive definite.
    pub pose_nees: Option<f64>,
    /// Map RMS error over matched landmarks, m; `None` with no matched landmark.
    pub map_rms_m: Option<f64>,
    /// Mean 2-dof NEES of the matched landmarks with a positive-definite covariance.
    pub map_nees_mean: Option<f64>,
    /// n: truth landmarks that have a matched map landmark.
    pub landmarks_initialized: usize,
    /// N: number of truth landmarks.
    pub landmarks_total: usize,
    /// Number of landmarks in the estimated map.
    pub map_size: usize,
    /// Map landmarks not matched to a truth landmark (clutter, duplicates, unknown IDs).
    pub spurious_landmarks: usize,
    /// NIS of this step's update, if given.
    pub nis: Option<f64>,
    /// Degrees of freedom of `nis`.
    pub nis_dof: Option<usize>,
    /// Fused (update) associations in this step's scan.
    pub scan_fused: usize,
    /// Wrong associations in this step's scan.
    pub scan_wrong_associations: usize,
    /// Wrong associations so far (cumulative).
    pub wrong_associations: usize,
}

/// Summary of a whole run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of evaluated steps.
    pub steps: usize,
    /// Time of the last evaluated step, s.
    pub final_time_s: f64,
    /// Final position error, m.
    pub final_position_error_m: f64,
    /// Final heading error, degrees.
    pub final_heading_error_deg: f64,
    /// Final map RMS, m.
    pub final_map_rms_m: Option<f64>,
    /// Final n (matched truth landmarks).
    pub final_landmarks_initialized: usize,
    /// N (truth landmarks).
    pub landmarks_total: usize,
    /// Final map size.
    pub final_map_size: usize,
    /// Final number of spurious map landmarks.
    pub final_spurious_landmarks: usize,
    /// RMS over time of the position error, m.
    pub position_rmse_m: f64,
    /// RMS over time of the heading error, degrees.
    pub heading_rmse_deg: f64,
    /// Largest position error, m.
    pub max_position_error_m: f64,
    /// Largest |heading error|, degrees.
    pub max_abs_heading_error_deg: f64,
    /// Fraction of steps with |e_x| ≤ 3σ_x.
    pub within_3sigma_x: f64,
    /// Fraction of steps with |e_y| ≤ 3σ_y.
    pub within_3sigma_y: f64,
    /// Fraction of steps with |e_θ| ≤ 3σ_θ.
    pub within_3sigma_theta: f64,
    /// Time-average pose NEES over the steps where it is defined (expected 3).
    pub mean_pose_nees: Option<f64>,
    /// Number of steps with a defined NEES.
    pub pose_nees_samples: usize,
    /// Fraction of those inside the per-step two-sided 95 % χ²₃ band.
    pub pose_nees_in_band_95: Option<f64>,
    /// `Σ NIS / Σ dof` over the updates (expected 1).
    pub mean_nis_per_dof: Option<f64>,
    /// Number of NIS values.
    pub nis_samples: usize,
    /// Fraction of NIS values inside their two-sided 95 % χ²_dof band.
    pub nis_in_band_95: Option<f64>,
    /// Fused (update) associations.
    pub fused_associations: usize,
    /// Correct fused associations.
    pub correct_associations: usize,
    /// Wrong associations (wrong fused ones, plus wrong-ID initializations with known IDs).
    pub wrong_associations: usize,
    /// Detections of already-mapped truth landmarks.
    pub association_opportunities: usize,
    /// Opportunities not fused into a landmark of the right truth.
    pub missed_associations: usize,
    /// `correct / fused`.
    pub association_precision: Option<f64>,
    /// `correct / opportunities`.
    pub association_recall: Option<f64>,
    /// Map landmarks initialized from clutter.
    pub spurious_from_clutter: usize,
    /// Map landmarks initialized from an already-mapped truth landmark.
    pub spurious_duplicates: usize,
    /// Map landmarks with an ID unknown to the truth (known-ID mode).
    pub spurious_unknown_ids: usize,
}

/// Pose error `[x̂ − x, ŷ − y, wrap(θ̂ − θ)]` (m, m, rad).
pub fn pose_error(truth: [f64; 3], estimate: [f64; 3]) -> [f64; 3] {
    [
        estimate[0] - truth[0],
        estimate[1] - truth[1],
        wrap_angle(estimate[2] - truth[2]),
    ]
}

/// `eᵀ P⁻¹ e` for a 3-vector; `None` if `P` (symmetrized) is not positive definite,
/// numerically singular or non-finite.
pub fn nees3(error: [f64; 3], covariance: [[f64; 3]; 3]) -> Option<f64> {
    let p = Matrix3::from_fn(|i, j| 0.5 * (covariance[i][j] + covariance[j][i]));
    let e = Vector3::from(error);
    quadratic_form(p, e)
}

/// `eᵀ P⁻¹ e` for a 2-vector; `None` if `P` (symmetrized) is not positive definite,
/// numerically singular or non-finite.
pub fn nees2(error: [f64; 2], covariance: [[f64; 2]; 2]) -> Option<f64> {
    let p = Matrix2::from_fn(|i, j| 0.5 * (covariance[i][j] + covariance[j][i]));
    let e = Vector2::from(error);
    quadratic_form(p, e)
}

fn quadratic_form<D>(p: nalgebra::OMatrix<f64, D, D>, e: nalgebra::OVector<f64, D>) -> Option<f64>
where
    D: nalgebra::DimName,
    nalgebra::DefaultAllocator:
        nalgebra::allocator::Allocator<D, D> + nalgebra::allocator::Allocator<D>,
{
    if !p.iter().chain(e.iter()).all(|v| v.is_finite()) {
        return None;
    }
    let diag = p.diagonal();
    let chol = p.cholesky()?;
    let l = chol.l();
    for i in 0..diag.len() {
        if diag[i].is_nan()
            || diag[i] <= 0.0
            || l[(i, i)] * l[(i, i)] < SINGULAR_PIVOT_RATIO * diag[i]
        {
            return None;
        }
    }
    // εᵀ P⁻¹ ε = ‖L⁻¹ ε‖² with P = L Lᵀ
    let z = l.solve_lower_triangular(&e)?;
    let v = z.norm_squared();
    v.is_finite().then_some(v)
}

/// The evaluator. Feed it one [`EstimateSnapshot`] per step with [`Evaluator::evaluate`].
#[derive(Debug, Clone)]
pub struct Evaluator {
    truth: HashMap<u32, TrueLandmark>,
    matching: LandmarkMatching,
    /// map ID ↦ truth ID (None = clutter) — ByInitialization only.
    mapping: HashMap<u32, Option<u32>>,
    /// truth ID ↦ its (first) map landmark.
    primary: HashMap<u32, u32>,
    rows: Vec<StepRow>,
    fused: usize,
    correct: usize,
    wrong: usize,
    opportunities: usize,
    missed: usize,
    spurious_clutter: usize,
    spurious_duplicates: usize,
    spurious_unknown: usize,
}

impl Evaluator {
    /// A new evaluator for the given true landmarks.
    pub fn new(landmarks: &[TrueLandmark], matching: LandmarkMatching) -> Self {
        Self {
            truth: landmarks.iter().map(|l| (l.id, *l)).collect(),
            matching,
            mapping: HashMap::new(),
            primary: HashMap::new(),
            rows: Vec::new(),
            fused: 0,
            correct: 0,
            wrong: 0,
            opportunities: 0,
            missed: 0,
            spurious_clutter: 0,
            spurious_duplicates: 0,
            spurious_unknown: 0,
        }
    }

    /// The filter removed map landmark `map_id` (e.g. a tentative landmark that was never
    /// confirmed). Call it **after** evaluating the step whose scan removed it, so that
    /// the scan's own records are still scored against it.
    ///
    /// Its truth match is dropped; if it was the matched (primary) landmark of truth
    /// landmark `a`, the oldest remaining map landmark initialized from `a` takes its
    /// place, so a landmark re-created after a removal is not a duplicate. Cumulative
    /// counters (wrong associations, spurious initializations) are kept.
    pub fn forget_landmark(&mut self, map_id: u32) {
        match self.matching {
            LandmarkMatching::KnownIds => {
                if self.primary.get(&map_id) == Some(&map_id) {
                    self.primary.remove(&map_id);
                }
            }
            LandmarkMatching::ByInitialization => {
                let Some(Some(a)) = self.mapping.remove(&map_id) else {
                    return;
                };
                if self.primary.get(&a) == Some(&map_id) {
                    self.primary.remove(&a);
                    let heir = self
                        .mapping
                        .iter()
                        .filter(|(_, t)| **t == Some(a))
                        .map(|(m, _)| *m)
                        .min();
                    if let Some(m) = heir {
                        self.primary.insert(a, m);
                    }
                }
            }
        }
    }

    /// The matching rule in use.
    pub fn matching(&self) -> LandmarkMatching {
        self.matching
    }

    /// The truth landmark a map landmark is matched to (`None`: clutter/unknown/unseen).
    pub fn truth_of(&self, map_id: u32) -> Option<u32> {
        match self.matching {
            LandmarkMatching::KnownIds => self.truth.contains_key(&map_id).then_some(map_id),
            LandmarkMatching::ByInitialization => self.mapping.get(&map_id).copied().flatten(),
        }
    }

    /// Whether map landmark `map_id` is the matched (non-spurious) landmark of its truth.
    fn is_primary(&self, map_id: u32) -> bool {
        match self.truth_of(map_id) {
            Some(a) => match self.matching {
                LandmarkMatching::KnownIds => true,
                LandmarkMatching::ByInitialization => self.primary.get(&a) == Some(&map_id),
            },
            None => false,
        }
    }

    /// Evaluates one step and records its row.
    pub fn evaluate(
        &mut self,
        truth: &TruthSnapshot,
        estimate: &EstimateSnapshot<'_>,
    ) -> Result<StepRow, EvalError> {
        let (scan_fused, scan_wrong) = match estimate.scan {
            Some(s) => self.score_scan(s)?,
            None => (0, 0),
        };

        let e = pose_error(truth.pose, estimate.pose.pose);
        let p = estimate.pose.covariance;
        let sig3 = |i: usize| 3.0 * p[i][i].max(0.0).sqrt();

        if self.matching == LandmarkMatching::KnownIds {
            for l in estimate.landmarks {
                if self.truth.contains_key(&l.map_id) {
                    self.primary.entry(l.map_id).or_insert(l.map_id);
                }
            }
        }
        let (mut sq, mut n, mut nees_sum, mut nees_n) = (0.0, 0_usize, 0.0, 0_usize);
        let mut seen = std::collections::HashSet::new();
        for l in estimate.landmarks {
            if !self.is_primary(l.map_id) || !seen.insert(l.map_id) {
                continue;
            }
            let t = self.truth[&self.truth_of(l.map_id).expect("primary has truth")];
            let d = [l.x_m - t.x_m, l.y_m - t.y_m];
            sq += d[0] * d[0] + d[1] * d[1];
            n += 1;
            if let Some(v) = nees2(d, l.covariance) {
                nees_sum += v;
                nees_n += 1;
            }
        }

        let row = StepRow {
            time_s: truth.time_s,
            position_error_m: e[0].hypot(e[1]),
            heading_error_deg: e[2].to_degrees(),
            error_x_m: e[0],
            error_y_m: e[1],
            error_theta_rad: e[2],
            sigma3_x_m: sig3(0),
            sigma3_y_m: sig3(1),
            sigma3_theta_rad: sig3(2),
            pose_nees: nees3(e, p),
            map_rms_m: (n > 0).then(|| (sq / n as f64).sqrt()),
            map_nees_mean: (nees_n > 0).then(|| nees_sum / nees_n as f64),
            landmarks_initialized: n,
            landmarks_total: self.truth.len(),
            map_size: estimate.landmarks.len(),
            spurious_landmarks: estimate.landmarks.len() - n,
            nis: estimate.nis.map(|x| x.value),
            nis_dof: estimate.nis.map(|x| x.dof),
            scan_fused,
            scan_wrong_associations: scan_wrong,
            wrong_associations: self.wrong,
        };
        self.rows.push(row);
        Ok(row)
    }

    /// Scores the association records of one scan; returns (fused, wrong) of this scan.
    fn score_scan(&mut self, s: ScanAssociations<'_>) -> Result<(usize, usize), EvalError> {
        let truth = &s.truth.landmark;
        for r in s.records {
            if r.detection_index >= truth.len() {
                return Err(EvalError::DetectionIndexOutOfRange {
                    detection_index: r.detection_index,
                    detections: truth.len(),
                });
            }
        }
        let mut used = vec![false; truth.len()];
        let (mut fused, mut wrong) = (0, 0);

        // Pass 1: initializations.
        for r in s.records.iter().filter(|r| r.initialized) {
            let Some(m) = r.map_id else { continue };
            let i = r.detection_index;
            used[i] = true;
            let t = truth[i];
            if let Some(a) = t {
                if self.primary.contains_key(&a) {
                    // A new landmark instead of re-associating a mapped one.
                    self.opportunities += 1;
                    self.missed += 1;
                }
            }
            match self.matching {
                LandmarkMatching::KnownIds => {
                    if self.truth.contains_key(&m) {
                        self.primary.entry(m).or_insert(m);
                    } else {
                        self.spurious_unknown += 1;
                    }
                    if t != Some(m) {
                        wrong += 1;
                    }
                }
                LandmarkMatching::ByInitialization => {
                    if self.mapping.contains_key(&m) {
                        continue; // re-initialization of a known map ID: keep the first
                    }
                    match t {
                        None => self.spurious_clutter += 1,
                        Some(a) => {
                            if let std::collections::hash_map::Entry::Vacant(e) =
                                self.primary.entry(a)
                            {
                                e.insert(m);
                            } else {
                                self.spurious_duplicates += 1;
                            }
                        }
                    }
                    self.mapping.insert(m, t);
                }
            }
        }

        // Pass 2: fused updates.
        for r in s.records.iter().filter(|r| !r.initialized) {
            let Some(m) = r.map_id else { continue };
            let i = r.detection_index;
            used[i] = true;
            let t = truth[i];
            fused += 1;
            let correct = t.is_some() && self.truth_of(m) == t;
            if correct {
                self.correct += 1;
            } else {
                wrong += 1;
            }
            if let Some(a) = t {
                if self.primary.contains_key(&a) {
                    self.opportunities += 1;
                    if !correct {
                        self.missed += 1;
                    }
                }
            }
        }

        // Detections the filter did not use.
        for (i, t) in truth.iter().enumerate() {
            if used[i] {
                continue;
            }
            if let Some(a) = t {
                if self.primary.contains_key(a) {
                    self.opportunities += 1;
                    self.missed += 1;
                }
            }
        }

        self.fused += fused;
        self.wrong += wrong;
        Ok((fused, wrong))
    }

    /// All rows so far.
    pub fn rows(&self) -> &[StepRow] {
        &self.rows
    }

    /// Summary of the rows so far.
    pub fn summary(&self) -> Summary {
        let rows = &self.rows;
        let n = rows.len();
        let last = rows.last();
        let nf = n.max(1) as f64;
        let frac = |f: &dyn Fn(&StepRow) -> bool| rows.iter().filter(|r| f(r)).count() as f64 / nf;

        let (lo3, hi3) = nees_band(3, 1, 0.95);
        let nees: Vec<f64> = rows.iter().filter_map(|r| r.pose_nees).collect();
        let nees_in = nees.iter().filter(|v| **v >= lo3 && **v <= hi3).count();

        let nis: Vec<(f64, usize)> = rows
            .iter()
            .filter_map(|r| Some((r.nis?, r.nis_dof?)))
            .filter(|(_, d)| *d > 0)
            .collect();
        let nis_dof_sum: usize = nis.iter().map(|x| x.1).sum();
        let nis_in = nis
            .iter()
            .filter(|(v, d)| {
                let (lo, hi) = nees_band(*d, 1, 0.95);
                *v >= lo && *v <= hi
            })
            .count();

        Summary {
            steps: n,
            final_time_s: last.map_or(0.0, |r| r.time_s),
            final_position_error_m: last.map_or(0.0, |r| r.position_error_m),
            final_heading_error_deg: last.map_or(0.0, |r| r.heading_error_deg),
            final_map_rms_m: last.and_then(|r| r.map_rms_m),
            final_landmarks_initialized: last.map_or(0, |r| r.landmarks_initialized),
            landmarks_total: self.truth.len(),
            final_map_size: last.map_or(0, |r| r.map_size),
            final_spurious_landmarks: last.map_or(0, |r| r.spurious_landmarks),
            position_rmse_m: (rows.iter().map(|r| r.position_error_m.powi(2)).sum::<f64>() / nf)
                .sqrt(),
            heading_rmse_deg: (rows
                .iter()
                .map(|r| r.heading_error_deg.powi(2))
                .sum::<f64>()
                / nf)
                .sqrt(),
            max_position_error_m: rows.iter().map(|r| r.position_error_m).fold(0.0, f64::max),
            max_abs_heading_error_deg: rows
                .iter()
                .map(|r| r.heading_error_deg.abs())
                .fold(0.0, f64::max),
            within_3sigma_x: frac(&|r| r.error_x_m.abs() <= r.sigma3_x_m),
            within_3sigma_y: frac(&|r| r.error_y_m.abs() <= r.sigma3_y_m),
            within_3sigma_theta: frac(&|r| r.error_theta_rad.abs() <= r.sigma3_theta_rad),
            mean_pose_nees: (!nees.is_empty())
                .then(|| nees.iter().sum::<f64>() / nees.len() as f64),
            pose_nees_samples: nees.len(),
            pose_nees_in_band_95: (!nees.is_empty()).then(|| nees_in as f64 / nees.len() as f64),
            mean_nis_per_dof: (nis_dof_sum > 0)
                .then(|| nis.iter().map(|x| x.0).sum::<f64>() / nis_dof_sum as f64),
            nis_samples: nis.len(),
            nis_in_band_95: (!nis.is_empty()).then(|| nis_in as f64 / nis.len() as f64),
            fused_associations: self.fused,
            correct_associations: self.correct,
            wrong_associations: self.wrong,
            association_opportunities: self.opportunities,
            missed_associations: self.missed,
            association_precision: (self.fused > 0)
                .then(|| self.correct as f64 / self.fused as f64),
            association_recall: (self.opportunities > 0)
                .then(|| self.correct as f64 / self.opportunities as f64),
            spurious_from_clutter: self.spurious_clutter,
            spurious_duplicates: self.spurious_duplicates,
            spurious_unknown_ids: self.spurious_unknown,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ZERO3: [[f64; 3]; 3] = [[0.0; 3]; 3];

    fn truth(t: f64, pose: [f64; 3]) -> TruthSnapshot {
        TruthSnapshot { time_s: t, pose }
    }

    fn lms() -> Vec<TrueLandmark> {
        vec![
            TrueLandmark {
                id: 0,
                x_m: 0.0,
                y_m: 5.0,
            },
            TrueLandmark {
                id: 1,
                x_m: 10.0,
                y_m: 0.0,
            },
            TrueLandmark {
                id: 2,
                x_m: -3.0,
                y_m: -4.0,
            },
        ]
    }

    fn est(id: u32, x: f64, y: f64) -> LandmarkEstimate {
        LandmarkEstimate {
            map_id: id,
            x_m: x,
            y_m: y,
            covariance: [[0.25, 0.0], [0.0, 0.25]],
        }
    }

    fn rec(i: usize, m: Option<u32>, init: bool) -> AssociationRecord {
        AssociationRecord {
            detection_index: i,
            map_id: m,
            initialized: init,
        }
    }

    #[test]
    fn nees_hand_computed() {
        // diagonal: 1²/1 + 2²/4 + 0.1²/0.01 = 3
        let v = nees3(
            [1.0, 2.0, 0.1],
            [[1.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 0.01]],
        );
        assert!((v.unwrap() - 3.0).abs() < 1e-12);
        // correlated: P_xy block [[2,1],[1,2]] ⇒ P⁻¹ = ⅓[[2,−1],[−1,2]]; e = [1,1,0] ⇒ 2/3
        let v = nees3(
            [1.0, 1.0, 0.0],
            [[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 1.0]],
        );
        assert!((v.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // e = [1, 0, 1], P = [[1, 0, .5], [0, 1, 0], [.5, 0, 1]]: P⁻¹ x-θ block = 4/3 [[1, −.5], [−.5, 1]]
        // ⇒ 4/3 (1 − 1 + 1) = 4/3
        let v = nees3(
            [1.0, 0.0, 1.0],
            [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.5, 0.0, 1.0]],
        );
        assert!((v.unwrap() - 4.0 / 3.0).abs() < 1e-12);
        // singular / zero / indefinite / NaN ⇒ None
        assert_eq!(nees3([0.0; 3], ZERO3), None);
        assert_eq!(
            nees3(
                [1.0, 0.0, 0.0],
                [[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            ),
            None
        );
        assert_eq!(
            nees3(
                [1.0, 0.0, 0.0],
                [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
            ),
            None
        );
        assert_eq!(nees2([1.0, 0.0], [[f64::NAN, 0.0], [0.0, 1.0]]), None);
        assert!((nees2([1.0, 1.0], [[0.5, 0.0], [0.0, 2.0]]).unwrap() - 2.5).abs() < 1e-12);
    }

    #[test]
    fn heading_error_wraps() {
        let e = pose_error(
            [0.0, 0.0, 179f64.to_radians()],
            [0.0, 0.0, (-179f64).to_radians()],
        );
        assert!((e[2].to_degrees() - 2.0).abs() < 1e-9);
        let e = pose_error(
            [0.0, 0.0, (-179f64).to_radians()],
            [0.0, 0.0, 179f64.to_radians()],
        );
        assert!((e[2].to_degrees() + 2.0).abs() < 1e-9);

        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        let p = PoseEstimate {
            pose: [1.0, 1.0, (-179f64).to_radians()],
            covariance: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.01]],
        };
        let snap = EstimateSnapshot {
            pose: &p,
            landmarks: &[],
            scan: None,
            nis: None,
        };
        let row = ev
            .evaluate(&truth(1.0, [1.0, 4.0, 179f64.to_radians()]), &snap)
            .unwrap();
        assert!((row.heading_error_deg - 2.0).abs() < 1e-9);
        assert!((row.position_error_m - 3.0).abs() < 1e-12);
        // NEES uses the wrapped heading error: 9/1 + (2°)²/0.01
        let want = 9.0 + (2f64.to_radians()).powi(2) / 0.01;
        assert!((row.pose_nees.unwrap() - want).abs() < 1e-9);
        assert!((row.sigma3_theta_rad - 0.3).abs() < 1e-12);
    }

    #[test]
    fn initial_step_with_zero_covariance_has_no_nees() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        let p = PoseEstimate {
            pose: [4.0, 0.0, 1.5],
            covariance: ZERO3,
        };
        let snap = EstimateSnapshot {
            pose: &p,
            landmarks: &[],
            scan: None,
            nis: None,
        };
        let row = ev.evaluate(&truth(0.0, [4.0, 0.0, 1.5]), &snap).unwrap();
        assert_eq!(row.pose_nees, None);
        assert_eq!(row.map_rms_m, None);
        assert_eq!(row.landmarks_initialized, 0);
        let s = ev.summary();
        assert_eq!(s.mean_pose_nees, None);
        assert_eq!(s.pose_nees_samples, 0);
        let json = serde_json_like(&s);
        assert!(!json.contains("NaN"), "{json}");
    }

    fn serde_json_like(s: &Summary) -> String {
        format!("{s:?}")
    }

    #[test]
    fn known_ids_map_rms_and_scoring() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        let p = PoseEstimate {
            pose: [0.0, 0.0, 0.0],
            covariance: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        };
        // scan 1: detections of 0 and 1 initialize 0 and 1
        let st = ScanTruth {
            landmark: vec![Some(1), Some(0)],
        };
        let recs = [rec(0, Some(1), true), rec(1, Some(0), true)];
        let map = [est(0, 0.0, 5.3), est(1, 10.4, 0.0)];
        let row = ev
            .evaluate(
                &truth(1.0, [0.0; 3]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: &map,
                    scan: Some(ScanAssociations {
                        records: &recs,
                        truth: &st,
                    }),
                    nis: None,
                },
            )
            .unwrap();
        // RMS √((0.09 + 0.16)/2)
        assert!((row.map_rms_m.unwrap() - (0.125f64).sqrt()).abs() < 1e-12);
        assert_eq!((row.landmarks_initialized, row.landmarks_total), (2, 3));
        assert_eq!(row.spurious_landmarks, 0);
        // map NEES mean: (0.09/0.25 + 0.16/0.25)/2 = 0.5
        assert!((row.map_nees_mean.unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(row.wrong_associations, 0);

        // scan 2: detection of 0 reported as 1 (wrong ID) and fused into 1; detection of 1
        // rejected; clutter ignored; unknown map ID 7 initialized from clutter.
        let st = ScanTruth {
            landmark: vec![None, Some(0), Some(1), None],
        };
        let recs = [
            rec(1, Some(1), false),
            rec(2, None, false),
            rec(3, Some(7), true),
        ];
        let map = [est(0, 0.0, 5.3), est(1, 10.4, 0.0), est(7, 1.0, 1.0)];
        let row = ev
            .evaluate(
                &truth(2.0, [0.0; 3]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: &map,
                    scan: Some(ScanAssociations {
                        records: &recs,
                        truth: &st,
                    }),
                    nis: Some(Nis { value: 2.0, dof: 2 }),
                },
            )
            .unwrap();
        // wrong: the fused one and the clutter-initialized one (truth None ≠ 7)
        assert_eq!(row.scan_wrong_associations, 2);
        assert_eq!(row.wrong_associations, 2);
        assert_eq!(row.scan_fused, 1);
        assert_eq!(row.spurious_landmarks, 1);
        assert_eq!(row.nis, Some(2.0));
        let s = ev.summary();
        assert_eq!(s.fused_associations, 1);
        assert_eq!(s.correct_associations, 0);
        assert_eq!(s.association_opportunities, 2);
        assert_eq!(s.missed_associations, 2);
        assert_eq!(s.spurious_unknown_ids, 1);
        assert_eq!(s.association_precision, Some(0.0));
        assert_eq!(s.association_recall, Some(0.0));
        assert_eq!(s.nis_samples, 1);
        assert_eq!(s.mean_nis_per_dof, Some(1.0));
    }

    #[test]
    fn unknown_ids_matching_by_initialization() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::ByInitialization);
        let p = PoseEstimate {
            pose: [0.0, 0.0, 0.0],
            covariance: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        };
        let mut step = |t: f64,
                        st: ScanTruth,
                        recs: &[AssociationRecord],
                        map: &[LandmarkEstimate]|
         -> StepRow {
            ev.evaluate(
                &truth(t, [0.0; 3]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: map,
                    scan: Some(ScanAssociations {
                        records: recs,
                        truth: &st,
                    }),
                    nis: None,
                },
            )
            .unwrap()
        };
        // scan 1: truth 2 → map 0, truth 0 → map 1, clutter → map 2 (spurious)
        let r = step(
            1.0,
            ScanTruth {
                landmark: vec![Some(2), None, Some(0)],
            },
            &[
                rec(0, Some(0), true),
                rec(1, Some(2), true),
                rec(2, Some(1), true),
            ],
            &[est(0, -3.0, -4.0), est(1, 0.0, 5.0), est(2, 3.0, 3.0)],
        );
        assert_eq!((r.landmarks_initialized, r.spurious_landmarks), (2, 1));
        assert_eq!(r.map_rms_m, Some(0.0));
        // scan 2: truth 0 fused into map 1 (correct), truth 2 fused into map 1 (wrong),
        // truth 0 again initializes map 3 (duplicate, missed), clutter fused into 0 (wrong)
        let r = step(
            2.0,
            ScanTruth {
                landmark: vec![Some(0), Some(2), Some(0), None],
            },
            &[
                rec(3, Some(0), false),
                rec(2, Some(3), true),
                rec(1, Some(1), false),
                rec(0, Some(1), false),
            ],
            &[
                est(0, -3.0, -4.0),
                est(1, 0.0, 5.0),
                est(2, 3.0, 3.0),
                est(3, 0.1, 5.0),
            ],
        );
        assert_eq!(r.scan_fused, 3);
        assert_eq!(r.scan_wrong_associations, 2);
        assert_eq!((r.landmarks_initialized, r.spurious_landmarks), (2, 2));
        let s = ev.summary();
        assert_eq!(s.spurious_from_clutter, 1);
        assert_eq!(s.spurious_duplicates, 1);
        assert_eq!(s.correct_associations, 1);
        // opportunities: truth 0 (init dup), truth 0 fused, truth 2 fused
        assert_eq!(s.association_opportunities, 3);
        assert_eq!(s.missed_associations, 2);
        assert!((s.association_precision.unwrap() - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.association_recall.unwrap() - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(ev.truth_of(3), Some(0));
        assert_eq!(ev.truth_of(2), None);
    }

    #[test]
    fn forgotten_landmarks_hand_their_truth_on() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::ByInitialization);
        let p = PoseEstimate {
            pose: [0.0; 3],
            covariance: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        };
        let step = |ev: &mut Evaluator,
                    st: Vec<Option<u32>>,
                    recs: &[AssociationRecord],
                    map: &[LandmarkEstimate]| {
            let st = ScanTruth { landmark: st };
            ev.evaluate(
                &truth(1.0, [0.0; 3]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: map,
                    scan: Some(ScanAssociations {
                        records: recs,
                        truth: &st,
                    }),
                    nis: None,
                },
            )
            .unwrap()
        };
        // Truth 0 initializes map 0, then (a duplicate) map 1; map 0 is removed.
        step(
            &mut ev,
            vec![Some(0)],
            &[rec(0, Some(0), true)],
            &[est(0, 0.0, 5.0)],
        );
        let r = step(
            &mut ev,
            vec![Some(0)],
            &[rec(0, Some(1), true)],
            &[est(0, 0.0, 5.0), est(1, 0.0, 5.1)],
        );
        assert_eq!(r.spurious_landmarks, 1);
        ev.forget_landmark(0);
        assert_eq!(ev.truth_of(0), None);
        let r = step(
            &mut ev,
            vec![Some(0)],
            &[rec(0, Some(1), false)],
            &[est(1, 0.0, 5.1)],
        );
        assert_eq!((r.landmarks_initialized, r.spurious_landmarks), (1, 0));
        assert_eq!(r.scan_wrong_associations, 0);
        assert_eq!(ev.truth_of(1), Some(0));
        // Clutter landmarks just disappear; forgetting twice is harmless.
        ev.forget_landmark(0);
        ev.forget_landmark(9);
        // Known IDs: a removed and re-created ID is not a missed association.
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        step(
            &mut ev,
            vec![Some(2)],
            &[rec(0, Some(2), true)],
            &[est(2, -3.0, -4.0)],
        );
        ev.forget_landmark(2);
        step(
            &mut ev,
            vec![Some(2)],
            &[rec(0, Some(2), true)],
            &[est(2, -3.0, -4.0)],
        );
        let s = ev.summary();
        assert_eq!((s.missed_associations, s.wrong_associations), (0, 0));
    }

    #[test]
    fn bad_detection_index_is_an_error() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        let p = PoseEstimate {
            pose: [0.0; 3],
            covariance: ZERO3,
        };
        let st = ScanTruth {
            landmark: vec![Some(0)],
        };
        let recs = [rec(1, Some(0), false)];
        let err = ev
            .evaluate(
                &truth(1.0, [0.0; 3]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: &[],
                    scan: Some(ScanAssociations {
                        records: &recs,
                        truth: &st,
                    }),
                    nis: None,
                },
            )
            .unwrap_err();
        assert_eq!(
            err,
            EvalError::DetectionIndexOutOfRange {
                detection_index: 1,
                detections: 1
            }
        );
    }

    #[test]
    fn summary_statistics() {
        let mut ev = Evaluator::new(&lms(), LandmarkMatching::KnownIds);
        let p = PoseEstimate {
            pose: [0.0; 3],
            covariance: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        };
        for (k, x) in [1.0, 2.0, 4.0].iter().enumerate() {
            ev.evaluate(
                &truth(k as f64, [*x, 0.0, 0.0]),
                &EstimateSnapshot {
                    pose: &p,
                    landmarks: &[],
                    scan: None,
                    nis: None,
                },
            )
            .unwrap();
        }
        let s = ev.summary();
        assert_eq!(s.steps, 3);
        assert!((s.position_rmse_m - (21.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.max_position_error_m, 4.0);
        assert!((s.mean_pose_nees.unwrap() - 7.0).abs() < 1e-12);
        // per-step 95 % band of χ²₃ is [0.216, 9.35]: 1 and 4 are in, 16 is out
        assert!((s.pose_nees_in_band_95.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // 3σ = 3: errors 1 and 2 within, 4 not
        assert!((s.within_3sigma_x - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.within_3sigma_y, 1.0);
    }

    /// An "oracle" estimator (truth pose, exact landmarks, correct associations) scored
    /// on a simulated run: zero errors, no wrong associations, precision = recall = 1.
    #[test]
    fn oracle_estimator_on_a_simulated_run() {
        use crate::simulator::Simulator;
        for matching in [
            LandmarkMatching::KnownIds,
            LandmarkMatching::ByInitialization,
        ] {
            let mut cfg = crate::config::tests::basic();
            cfg.sensor.max_range_m = 12.0;
            cfg.duration_s = Some(30.0);
            let mut sim = Simulator::new(&cfg, 4).unwrap();
            let truth_lms = sim.landmarks().to_vec();
            let mut ev = Evaluator::new(&truth_lms, matching);
            // truth ID -> map ID assigned by the oracle (0, 1, 2, … in order of first sighting)
            let mut map_of: HashMap<u32, u32> = HashMap::new();
            let p = PoseEstimate {
                pose: [0.0; 3],
                covariance: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.001]],
            };
            while let Some(step) = sim.step() {
                let mut recs = Vec::new();
                if let Some(st) = &step.scan_truth {
                    for (i, t) in st.landmark.iter().enumerate() {
                        let a = t.unwrap();
                        let next = map_of.len() as u32;
                        let new = !map_of.contains_key(&a);
                        let m = *map_of.entry(a).or_insert(match matching {
                            LandmarkMatching::KnownIds => a,
                            LandmarkMatching::ByInitialization => next,
                        });
                        recs.push(rec(i, Some(m), new));
                    }
                }
                let map: Vec<LandmarkEstimate> = map_of
                    .iter()
                    .map(|(a, m)| {
                        let l = truth_lms.iter().find(|l| l.id == *a).unwrap();
                        est(*m, l.x_m, l.y_m)
                    })
                    .collect();
                let pe = PoseEstimate {
                    pose: step.truth.pose,
                    ..p
                };
                let row = ev
                    .evaluate(
                        &step.truth,
                        &EstimateSnapshot {
                            pose: &pe,
                            landmarks: &map,
                            scan: step.scan_truth.as_ref().map(|t| ScanAssociations {
                                records: &recs,
                                truth: t,
                            }),
                            nis: None,
                        },
                    )
                    .unwrap();
                assert_eq!(row.position_error_m, 0.0);
                assert_eq!(row.pose_nees, Some(0.0));
                assert_eq!(row.spurious_landmarks, 0);
                assert_eq!(row.map_rms_m.unwrap_or(0.0), 0.0);
            }
            let s = ev.summary();
            assert_eq!(s.steps, 300);
            assert_eq!(s.final_landmarks_initialized, 2, "{matching:?}");
            assert_eq!(s.wrong_associations, 0);
            assert_eq!(s.missed_associations, 0);
            assert!(s.fused_associations > 100);
            assert_eq!(s.association_precision, Some(1.0));
            assert_eq!(s.association_recall, Some(1.0));
            assert_eq!(s.mean_pose_nees, Some(0.0));
        }
    }
}
