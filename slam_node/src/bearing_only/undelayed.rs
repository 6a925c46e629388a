//! The bearing-only scan update: undelayed initialization of new landmarks, the weighting
//! and pruning of hypotheses, the two update policies, and inverse-depth features.
//!
//! # Observation
//! Only the body-frame bearing is fused: `ν = wrap(b − h_b(x_r, L))`, a 1-D innovation with
//! `R = σ_b²` and the sparse Jacobian `[∂h_b/∂x_r, 0 … ∂h_b/∂L … 0]` (the bearing row of the
//! range/bearing model, or [`super::inverse_depth::predict_bearing`]). All rows of a scan
//! go into one batched correction (`EkfSlam::joint_update`, Joseph form).
//!
//! # Initialization (first sighting of an ID)
//! For every hypothesis `(s_j, σ_j)` of [`super::geometric_series`] the landmark is placed
//! as if the range `s_j` had been measured with σ `σ_j`, through the inverse observation
//! `L_j = g(x_r, s_j, b)`:
//! ```text
//! P_LjLj = G_r P_rr G_rᵀ + G_z diag(σ_j², σ_b²) G_zᵀ,   P_Lj· = G_r P_r·,   Λ_j = 1/N_g
//! ```
//! Each hypothesis is correlated with the rest of the state only through the robot, as if it
//! were the only one. Inverse depth: `y = (s, θ + o_ψ + b, ρ_init)`,
//! `P_yy = G_r P_rr G_rᵀ + G_z diag(σ_b², σ_ρ²) G_zᵀ`.
//!
//! # Weights (every scan, for every landmark that still has hypotheses)
//! `ln Λ_j ← ln Λ_j + ln λ_j`, then normalized over the landmark's live hypotheses, with
//! `λ_j` evaluated at the prior of the scan:
//! - **detected**: `λ_j = N(ν_j; 0, S_j)`, `S_j = H_j P H_jᵀ + σ_b²`;
//! - **visibility**: with `v_j` = probability that hypothesis j puts the landmark inside the
//!   sensor's field of view and range (Gaussian marginals of the predicted range and
//!   bearing, robot uncertainty included, `R` not: visibility depends on the true
//!   position), a detection multiplies by `v_j` when `v_j < 0.05`, and a scan without the ID
//!   multiplies by `1 − P_D v_j` when `v_j > 0.95`.
//!
//!   The bearing likelihood alone cannot tell a hypothesis beyond the sensor's range from
//!   one inside it, and says nothing when the landmark is not detected; the visibility terms
//!   add that. They are applied only when the hypothesis is *confident* about visibility:
//!   given the landmark position, visibility is deterministic, so successive scans are not
//!   independent evidence about it, and multiplying a borderline `v_j` (say 0.3, a wide far
//!   hypothesis whose mean lies just beyond `max_range`) scan after scan would prune the
//!   right hypothesis on the strength of one uncertainty counted many times. A confident
//!   contradiction (< 5 %) is strong evidence at once, so counting it again does not change
//!   the outcome: the hypothesis goes within a scan or two. Each factor is floored at 10⁻¹²,
//!   and the configured sensor model (`fov_rad`, `min_range_m`, `max_range_m`,
//!   `detection_probability`) defaults to a 360° sensor with unlimited range, for which
//!   `v_j = 1` and the terms cancel in the normalization.
//!
//! - **birth**: a first sighting means the ID was *not* detected in the previous scan, so
//!   each new hypothesis that would confidently have been visible from the robot pose of
//!   that scan (`v_j > 0.95`, with its initial covariance and the current robot
//!   covariance) starts with its weight multiplied by `1 − P_D v_j`. A landmark that
//!   appears at the range limit thus favours the far hypotheses at once.
//!
//! Negative information is only available when the caller also passes scans that do not
//! contain the ID (empty scans included).
//!
//! # Policies
//! - simplified: after reweighting, only the most likely hypothesis gets a bearing row,
//!   with `R`;
//! - federated: every live hypothesis gets a row with `R_j = R/ρ_j`,
//!   `ρ_j = Λ_j^n / Σ_i Λ_i^n`; the rows are fused as if independent, and since
//!   `Σ ρ_j = 1` their information adds up to one measurement's.
//!
//! # Pruning
//! After the correction, a hypothesis with `Λ_j < τ/N` (N live hypotheses of its landmark)
//! is removed with its rows and columns of `P` (marginalisation, O(n²) moves); the most
//! likely one is never pruned. Hypotheses of one landmark that have converged onto each
//! other (FIS corrects all of them, so two can end at the same point and then explain every
//! bearing equally, which would keep both forever) are merged: when each lies within 1σ of
//! the other, `(L_i − L_k)ᵀ P_ii⁻¹ (L_i − L_k) < 1` and the same with `P_kk`, the lighter one
//! is removed and its weight added to the heavier one (mixture reduction).
//! When one is left it becomes an ordinary landmark. An
//! inverse-depth feature becomes a Euclidean landmark when its linearity index falls below
//! the threshold.

use std::collections::{BTreeMap, HashMap};

use nalgebra::{DMatrix, DVector, Matrix2, Vector2, Vector3, Vector4};

use super::hypotheses::geometric_series;
use super::inverse_depth;
use super::{
    BearingOnlyConfig, BearingOnlyError, BearingOnlyMethod, FeatureKind, HypothesisState,
    HypothesisView, PendingKind,
};
use crate::angle::wrap_angle;
use crate::config::FilterMode;
use crate::filter::{
    EkfSlam, FilterError, Observation, ObservationOutcome, RejectReason, RowBlock, ScanReport,
    SensorSetup, Slot,
};
use crate::initialization::inverse_observation;
use crate::observation_model::{predict, SensorMount};

/// A visibility probability below this, for a detected landmark, is evidence against the
/// hypothesis.
pub const CONFIDENTLY_INVISIBLE: f64 = 0.05;
/// A visibility probability above this, for a landmark not detected, is evidence against
/// the hypothesis.
pub const CONFIDENTLY_VISIBLE: f64 = 0.95;
/// Floor of every likelihood factor, so a log-weight stays finite.
pub const LIKELIHOOD_FLOOR: f64 = 1e-12;
/// Smallest FIS share: `R_j = R/ρ_j` stays finite.
const MIN_SHARE: f64 = 1e-12;
/// Two hypotheses of a landmark closer than this squared Mahalanobis distance under each
/// one's own covariance are merged.
pub const MERGE_DISTANCE_SQ: f64 = 1.0;

/// Checks one bearing. NaN, ±∞ and values outside [−π, π] are refused.
pub fn validate_bearing(bearing_rad: f64) -> Result<(), BearingOnlyError> {
    if bearing_rad.is_finite() && bearing_rad.abs() <= std::f64::consts::PI {
        Ok(())
    } else {
        Err(BearingOnlyError::InvalidBearing(bearing_rad))
    }
}

/// Standard normal CDF `Φ(x) = ½ erfc(−x/√2)`.
pub fn normal_cdf(x: f64) -> f64 {
    if x == f64::INFINITY {
        return 1.0;
    }
    if x == f64::NEG_INFINITY {
        return 0.0;
    }
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Complementary error function, Chebyshev fit with fractional error < 1.2·10⁻⁷:
/// `erfc(z) ≈ t·exp(−z² + P(t))`, `t = 1/(1 + z/2)` for `z ≥ 0`, `erfc(−z) = 2 − erfc(z)`.
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    const C: [f64; 10] = [
        -1.265_512_23,
        1.000_023_68,
        0.374_091_96,
        0.096_784_18,
        -0.186_288_06,
        0.278_868_07,
        -1.135_203_98,
        1.488_515_87,
        -0.822_152_23,
        0.170_872_77,
    ];
    let mut poly = 0.0;
    for c in C.iter().rev() {
        poly = poly * t + c;
    }
    let r = t * (-z * z + poly).exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// `P(lo ≤ X ≤ hi)` for `X ~ N(mean, σ²)`; a step when `σ = 0`.
fn interval_probability(mean: f64, sigma: f64, lo: f64, hi: f64) -> f64 {
    if sigma.is_nan() || sigma <= 0.0 {
        return if mean >= lo && mean <= hi { 1.0 } else { 0.0 };
    }
    (normal_cdf((hi - mean) / sigma) - normal_cdf((lo - mean) / sigma)).clamp(0.0, 1.0)
}

/// Probability that a landmark predicted at `(range, bearing)` with marginal σs
/// `(σ_r, σ_b)` is inside the sensor's range interval and field of view.
pub fn visibility_probability(
    cfg: &BearingOnlyConfig,
    range_m: f64,
    sigma_range_m: f64,
    bearing_rad: f64,
    sigma_bearing_rad: f64,
) -> f64 {
    let hi = cfg.max_range_m.unwrap_or(f64::INFINITY);
    let p_range = interval_probability(range_m, sigma_range_m, cfg.min_range_m, hi);
    let half = 0.5 * cfg.fov_rad;
    let p_bearing = if half >= std::f64::consts::PI {
        1.0
    } else {
        interval_probability(bearing_rad, sigma_bearing_rad, -half, half)
    };
    p_range * p_bearing
}

/// `ln N(ν; 0, S)` for a scalar.
fn log_normal_pdf(nu: f64, s: f64) -> f64 {
    -0.5 * (nu * nu / s + (std::f64::consts::TAU * s).ln())
}

/// `ln Σ exp(a_i)`.
fn log_sum_exp(a: &[f64]) -> f64 {
    let m = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return m;
    }
    m + a.iter().map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// Where every feature of the state is, by kind.
#[derive(Debug, Default)]
struct StateIndex {
    /// Landmark ID → slot indices of its hypotheses, in state order.
    groups: BTreeMap<u32, Vec<usize>>,
    /// Landmark ID → slot index of its inverse-depth feature.
    inverse: HashMap<u32, usize>,
}

impl StateIndex {
    fn build(slots: &[Slot]) -> Self {
        let mut out = StateIndex::default();
        for (k, s) in slots.iter().enumerate() {
            match s.kind {
                FeatureKind::Point => {}
                FeatureKind::Hypothesis(_) => out.groups.entry(s.id).or_default().push(k),
                FeatureKind::InverseDepth => {
                    out.inverse.insert(s.id, k);
                }
            }
        }
        out
    }
}

/// Prediction of one Euclidean feature: bearing row, its innovation variance without `R`,
/// and visibility.
struct PointPrediction {
    block: RowBlock,
    /// `H P Hᵀ` of the bearing row (no `R`).
    hph: f64,
    /// Probability of being inside the sensor's field of view and range.
    visibility: f64,
}

impl EkfSlam {
    fn pose_vector(&self) -> Vector3<f64> {
        Vector3::new(self.mean[0], self.mean[1], self.mean[2])
    }

    fn bo_config(&self) -> &BearingOnlyConfig {
        &self.config.bearing_only
    }

    /// Bearing prediction of the 2-D feature in slot `k` for measured bearing `z`
    /// (`None`: the sensor sits on it). With `z = None` the innovation is 0.
    fn predict_point(
        &self,
        k: usize,
        z: Option<f64>,
        r: f64,
        mount: &SensorMount,
    ) -> Option<PointPrediction> {
        let o = self.slots[k].offset;
        let pose = self.pose_vector();
        let l = Vector2::new(self.mean[o], self.mean[o + 1]);
        let pred = predict(&pose, &l, mount)?;
        // Σ = H P Hᵀ over (robot, landmark) for the range and bearing rows.
        let p5 = self.cov.gather_block(&[0, 1, 2, o, o + 1]);
        let mut h = DMatrix::zeros(2, 5);
        h.view_mut((0, 0), (2, 3)).copy_from(&pred.h_robot);
        h.view_mut((0, 3), (2, 2)).copy_from(&pred.h_landmark);
        let sigma = &h * p5 * h.transpose();
        let visibility = visibility_probability(
            self.bo_config(),
            pred.range_m,
            sigma[(0, 0)].max(0.0).sqrt(),
            pred.bearing_rad,
            sigma[(1, 1)].max(0.0).sqrt(),
        );
        let (hr, hl) = pred.bearing_rows();
        let nu = z.map_or(0.0, |z| wrap_angle(z - pred.bearing_rad));
        Some(PointPrediction {
            block: RowBlock {
                slot: k,
                h_robot: DMatrix::from_row_slice(1, 3, hr.as_slice()),
                h_landmark: DMatrix::from_row_slice(1, 2, hl.as_slice()),
                innovation: DVector::from_element(1, nu),
                r: DMatrix::from_element(1, 1, r),
            },
            hph: sigma[(1, 1)],
            visibility,
        })
    }

    /// Bearing row of the inverse-depth feature in slot `k`.
    fn predict_inverse_depth(
        &self,
        k: usize,
        z: f64,
        r: f64,
        mount: &SensorMount,
    ) -> Option<RowBlock> {
        let o = self.slots[k].offset;
        let y = Vector4::new(
            self.mean[o],
            self.mean[o + 1],
            self.mean[o + 2],
            self.mean[o + 3],
        );
        let p = inverse_depth::predict_bearing(&self.pose_vector(), &y, mount)?;
        Some(RowBlock {
            slot: k,
            h_robot: DMatrix::from_row_slice(1, 3, p.h_robot.as_slice()),
            h_landmark: DMatrix::from_row_slice(1, 4, p.h_feature.as_slice()),
            innovation: DVector::from_element(1, wrap_angle(z - p.bearing_rad)),
            r: DMatrix::from_element(1, 1, r),
        })
    }

    /// Scan update in bearing-only mode (see the module documentation). Known-ID
    /// association only; ranges are ignored.
    pub(crate) fn update_bearing_only(
        &mut self,
        observations: &[Observation],
        sensor: &SensorSetup,
    ) -> Result<ScanReport, FilterError> {
        let sigma_b = sensor.noise.bearing_rad;
        if !(sigma_b.is_finite() && sigma_b > 0.0) {
            return Err(FilterError::InvalidInput(format!(
                "bearing noise σ must be finite and > 0, got {sigma_b}"
            )));
        }
        let r = sigma_b * sigma_b;
        let mount = sensor.mount;
        let cfg = *self.bo_config();
        let odometry_only = self.config.mode == FilterMode::OdometryOnly;

        // Validation and known-ID association: the ID, once, and a usable bearing.
        let mut outcomes: Vec<Option<ObservationOutcome>> = observations
            .iter()
            .map(|o| {
                validate_bearing(o.bearing_rad)
                    .err()
                    .map(|_| ObservationOutcome::Rejected {
                        reason: if o.bearing_rad.is_finite() {
                            RejectReason::BearingOutOfRange
                        } else {
                            RejectReason::NonFinite
                        },
                    })
            })
            .collect();
        let mut count: HashMap<u32, usize> = HashMap::new();
        for o in observations {
            if let Some(id) = o.id {
                *count.entry(id).or_default() += 1;
            }
        }
        let mut detection_of: HashMap<u32, usize> = HashMap::new();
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
                Some(id) if count[&id] > 1 => {
                    outcomes[i] = Some(ObservationOutcome::Rejected {
                        reason: RejectReason::DuplicateId,
                    })
                }
                Some(id) => {
                    detection_of.insert(id, i);
                }
            }
        }

        let index = StateIndex::build(&self.slots);
        let mut blocks: Vec<RowBlock> = Vec::new();
        let mut fused: Vec<(usize, u32)> = Vec::new();
        let mut new_ids: Vec<(usize, u32)> = Vec::new();
        // (slot, new log-weight), applied once the correction has succeeded.
        let mut new_weights: Vec<(usize, f64)> = Vec::new();

        // Hypothesis groups: reweight all (detected or not), then pick their rows.
        for (&id, group) in &index.groups {
            // Any detection carrying the ID, even a rejected one, means "not missed".
            let mentioned = count.contains_key(&id);
            let det = detection_of.get(&id).copied();
            if odometry_only {
                if let Some(i) = det {
                    outcomes[i] = Some(ObservationOutcome::Ignored { landmark_id: id });
                }
                continue;
            }
            let z = det.map(|i| observations[i].bearing_rad);
            let preds: Vec<Option<PointPrediction>> = group
                .iter()
                .map(|&k| self.predict_point(k, z, r, &mount))
                .collect();
            let mut lw: Vec<f64> = Vec::with_capacity(group.len());
            for (&k, p) in group.iter().zip(&preds) {
                let FeatureKind::Hypothesis(h) = self.slots[k].kind else {
                    unreachable!("group holds hypotheses only")
                };
                let mut ll = 0.0;
                if let Some(p) = p {
                    if z.is_some() {
                        // λ_j = N(ν_j; 0, S_j), S_j = H_j P H_jᵀ + R
                        ll += log_normal_pdf(p.block.innovation[0], p.hph + r);
                        if p.visibility < CONFIDENTLY_INVISIBLE {
                            ll += p.visibility.max(LIKELIHOOD_FLOOR).ln();
                        }
                    } else if !mentioned && p.visibility > CONFIDENTLY_VISIBLE {
                        // missed although confidently visible: 1 − P_D v_j
                        ll += (1.0 - cfg.detection_probability * p.visibility)
                            .max(LIKELIHOOD_FLOOR)
                            .ln();
                    }
                }
                lw.push(h.log_weight + ll);
            }
            let lse = log_sum_exp(&lw);
            if lse.is_finite() {
                for v in &mut lw {
                    *v -= lse;
                }
            }
            for (&k, &v) in group.iter().zip(&lw) {
                new_weights.push((k, v));
            }
            let Some(i) = det else { continue };
            let best = (0..group.len())
                .max_by(|&a, &b| lw[a].total_cmp(&lw[b]))
                .expect("a group is never empty");
            match cfg.method {
                BearingOnlyMethod::Simplified | BearingOnlyMethod::InverseDepth => {
                    if let Some(p) = &preds[best] {
                        blocks.push(p.block.clone());
                    }
                }
                BearingOnlyMethod::Federated => {
                    // ρ_j = Λ_j^n / Σ Λ_i^n over the live hypotheses, R_j = R/ρ_j
                    let n = cfg.fis_exponent;
                    let powered: Vec<f64> = lw.iter().map(|l| n * l).collect();
                    let norm = log_sum_exp(&powered);
                    for (p, lp) in preds.iter().zip(&powered) {
                        if let Some(p) = p {
                            let share = (lp - norm).exp().max(MIN_SHARE);
                            let mut b = p.block.clone();
                            b.r[(0, 0)] = r / share;
                            blocks.push(b);
                        }
                    }
                }
            }
            outcomes[i] = Some(ObservationOutcome::Updated { landmark_id: id });
            fused.push((i, id));
        }

        // Ordinary landmarks and inverse-depth features; first sightings.
        for (i, o) in observations.iter().enumerate() {
            if outcomes[i].is_some() {
                continue;
            }
            let id = o.id.expect("validated above");
            let existing = self
                .by_id
                .get(&id)
                .copied()
                .map(|k| (k, false))
                .or_else(|| index.inverse.get(&id).map(|&k| (k, true)));
            let Some((k, is_inverse)) = existing else {
                new_ids.push((i, id));
                continue;
            };
            if odometry_only {
                outcomes[i] = Some(ObservationOutcome::Ignored { landmark_id: id });
                continue;
            }
            let block = if is_inverse {
                self.predict_inverse_depth(k, o.bearing_rad, r, &mount)
            } else {
                self.predict_point(k, Some(o.bearing_rad), r, &mount)
                    .map(|p| p.block)
            };
            match block {
                Some(b) => {
                    blocks.push(b);
                    outcomes[i] = Some(ObservationOutcome::Updated { landmark_id: id });
                    fused.push((i, id));
                }
                None => {
                    outcomes[i] = Some(ObservationOutcome::Rejected {
                        reason: RejectReason::DegenerateGeometry,
                    })
                }
            }
        }

        let nis = if blocks.is_empty() {
            None
        } else {
            Some(self.joint_update(&blocks)?)
        };
        let nis_dof = if nis.is_some() { blocks.len() } else { 0 };
        if let Some(phi_slots) = nis.map(|_| &blocks) {
            // Keep the ray azimuths of inverse-depth features in (−π, π].
            for b in phi_slots {
                if self.slots[b.slot].kind == FeatureKind::InverseDepth {
                    let o = self.slots[b.slot].offset;
                    self.mean[o + 2] = wrap_angle(self.mean[o + 2]);
                }
            }
        }

        // The correction succeeded: commit the weights and counts, prune, resolve.
        for (k, v) in new_weights {
            if let FeatureKind::Hypothesis(h) = &mut self.slots[k].kind {
                h.log_weight = v;
            }
        }
        for &(_, id) in &fused {
            for s in self.slots.iter_mut().filter(|s| s.id == id) {
                s.observations += 1;
            }
        }
        for (i, id) in new_ids {
            self.initialize_bearing_only(id, observations[i].bearing_rad, sigma_b, &mount);
            outcomes[i] = Some(ObservationOutcome::Initialized { landmark_id: id });
        }
        self.prune_hypotheses(cfg.prune_tau);
        if cfg.method == BearingOnlyMethod::InverseDepth {
            self.convert_linear_inverse_depth(cfg.linearity_threshold, &mount);
        }
        self.bearing_only.previous_scan_pose = Some(self.pose());
        Ok(ScanReport {
            outcomes: outcomes
                .into_iter()
                .map(|o| o.expect("every observation has an outcome"))
                .collect(),
            nis,
            nis_dof,
        })
    }

    /// Removes every hypothesis with `Λ_j < τ/N` (never a landmark's most likely one),
    /// merges hypotheses that have converged onto each other, renormalizes the survivors,
    /// and turns a lone survivor into an ordinary landmark.
    fn prune_hypotheses(&mut self, tau: f64) {
        let index = StateIndex::build(&self.slots);
        let mut doomed: Vec<usize> = Vec::new();
        for group in index.groups.values() {
            let mut lw: Vec<f64> = group.iter().map(|&k| log_weight(&self.slots[k])).collect();
            let best = (0..group.len())
                .max_by(|&a, &b| lw[a].total_cmp(&lw[b]))
                .expect("non-empty");
            let threshold = (tau / group.len() as f64).ln();
            let mut keep: Vec<bool> = (0..group.len())
                .map(|j| j == best || lw[j] >= threshold)
                .collect();
            // Merge, heaviest first: a lighter survivor within 1σ of a heavier one joins it.
            let mut order: Vec<usize> = (0..group.len()).filter(|&j| keep[j]).collect();
            order.sort_by(|&a, &b| lw[b].total_cmp(&lw[a]));
            for (n, &light) in order.iter().enumerate() {
                if let Some(&heavy) = order[..n]
                    .iter()
                    .find(|&&h| keep[h] && self.coincide(group[h], group[light]))
                {
                    keep[light] = false;
                    lw[heavy] = log_sum_exp(&[lw[heavy], lw[light]]);
                }
            }
            let kept: Vec<f64> = (0..group.len())
                .filter(|&j| keep[j])
                .map(|j| lw[j])
                .collect();
            let lse = log_sum_exp(&kept);
            for (j, &k) in group.iter().enumerate() {
                if keep[j] {
                    if let FeatureKind::Hypothesis(h) = &mut self.slots[k].kind {
                        h.log_weight = lw[j] - lse;
                    }
                } else {
                    doomed.push(k);
                }
            }
        }
        doomed.sort_unstable_by(|a, b| b.cmp(a));
        for k in doomed {
            self.remove_slot(k);
        }
        let index = StateIndex::build(&self.slots);
        for (&id, group) in &index.groups {
            if let [k] = group[..] {
                self.slots[k].kind = FeatureKind::Point;
                self.by_id.insert(id, k);
            }
        }
    }

    /// Two 2-D features each within 1σ (squared Mahalanobis < [`MERGE_DISTANCE_SQ`]) of the
    /// other under its own marginal covariance.
    fn coincide(&self, a: usize, b: usize) -> bool {
        let (oa, ob) = (self.slots[a].offset, self.slots[b].offset);
        let d = Vector2::new(
            self.mean[oa] - self.mean[ob],
            self.mean[oa + 1] - self.mean[ob + 1],
        );
        [oa, ob].iter().all(|&o| {
            Matrix2::from_fn(|i, j| self.cov.get(o + i, o + j))
                .try_inverse()
                .is_some_and(|inv| (d.transpose() * inv * d)[(0, 0)] < MERGE_DISTANCE_SQ)
        })
    }

    /// Replaces every inverse-depth feature whose linearity index is below `threshold` by
    /// its Euclidean point: `L = a + m(φ)/ρ`, `P_LL = J P_yy Jᵀ`, `P_L· = J P_y·`.
    fn convert_linear_inverse_depth(&mut self, threshold: f64, mount: &SensorMount) {
        let pose = self.pose_vector();
        loop {
            let candidate = self.slots.iter().position(|s| {
                s.kind == FeatureKind::InverseDepth && {
                    let o = s.offset;
                    let y = Vector4::new(
                        self.mean[o],
                        self.mean[o + 1],
                        self.mean[o + 2],
                        self.mean[o + 3],
                    );
                    let sigma_rho = self.cov.get(o + 3, o + 3).max(0.0).sqrt();
                    inverse_depth::linearity_index(&pose, &y, sigma_rho, mount) < threshold
                }
            });
            let Some(k) = candidate else { break };
            self.convert_to_point(k);
        }
    }

    /// Inverse-depth feature in slot `k` → Euclidean landmark appended at the end.
    fn convert_to_point(&mut self, k: usize) {
        let slot = self.slots[k];
        let o = slot.offset;
        let y = Vector4::new(
            self.mean[o],
            self.mean[o + 1],
            self.mean[o + 2],
            self.mean[o + 3],
        );
        let (l, j) = inverse_depth::to_point(&y);
        let j = DMatrix::from_row_slice(2, 4, j.transpose().as_slice());
        let cols = self.cov.gather_columns(&[o, o + 1, o + 2, o + 3]); // P_·y, n × 4
        let cross_full = &j * cols.transpose(); // J P_y·, 2 × n
        let block = cross_full.columns(o, 4) * j.transpose(); // J P_yy Jᵀ
        let n = self.cov.dim();
        let keep: Vec<usize> = (0..n).filter(|c| *c < o || *c >= o + 4).collect();
        let cross = cross_full.select_columns(&keep);
        self.remove_slot(k);
        let offset = self.cov.dim();
        let block = (&block + block.transpose()) * 0.5;
        self.cov.push(&cross, &block);
        self.mean.push(l.x);
        self.mean.push(l.y);
        self.by_id.insert(slot.id, self.slots.len());
        self.slots.push(Slot {
            id: slot.id,
            offset,
            observations: slot.observations,
            kind: FeatureKind::Point,
        });
    }

    /// Appends a feature of dimension `d = mean.len()`: `P_ff = G_r P_rr G_rᵀ + M`,
    /// `P_f· = G_r P_r·`, with `M` the measurement part `G_z N G_zᵀ`.
    fn push_feature(
        &mut self,
        id: u32,
        kind: FeatureKind,
        mean: &[f64],
        g_r: &DMatrix<f64>,
        m: &DMatrix<f64>,
    ) {
        let robot_cols = self.cov.gather_columns(&[0, 1, 2]); // P_·r, n × 3
        let cross = g_r * robot_cols.transpose(); // d × n
        let prr = robot_cols.rows(0, 3).into_owned();
        let block = g_r * prr * g_r.transpose() + m;
        let offset = self.cov.dim();
        self.cov.push(&cross, &block);
        self.mean.extend_from_slice(mean);
        if kind.is_point() {
            self.by_id.insert(id, self.slots.len());
        }
        self.slots.push(Slot {
            id,
            offset,
            observations: 1,
            kind,
        });
    }

    /// First sighting: the series of hypotheses (or one point when `N_g = 1`), or an
    /// inverse-depth feature.
    fn initialize_bearing_only(
        &mut self,
        id: u32,
        bearing_rad: f64,
        sigma_b: f64,
        mount: &SensorMount,
    ) {
        let cfg = *self.bo_config();
        let pose = self.pose_vector();
        if cfg.method == BearingOnlyMethod::InverseDepth {
            let init = inverse_depth::initialize(&pose, bearing_rad, cfg.rho_init_per_m, mount);
            let g_r = DMatrix::from_row_slice(4, 3, init.g_robot.transpose().as_slice());
            let g_z = DMatrix::from_row_slice(4, 2, init.g_measurement.transpose().as_slice());
            let noise = DMatrix::from_diagonal(&DVector::from_vec(vec![
                sigma_b * sigma_b,
                cfg.sigma_rho_per_m * cfg.sigma_rho_per_m,
            ]));
            let m = &g_z * noise * g_z.transpose();
            self.push_feature(
                id,
                FeatureKind::InverseDepth,
                init.feature.as_slice(),
                &g_r,
                &m,
            );
            return;
        }
        let series = geometric_series(cfg.s_min_m, cfg.s_max_m, cfg.alpha, cfg.beta)
            .expect("validated with the configuration");
        let log_w = -(series.len() as f64).ln();
        for (j, h) in series.iter().enumerate() {
            let inv = inverse_observation(&pose, h.range_m, bearing_rad, mount);
            let noise = Matrix2::new(h.sigma_m * h.sigma_m, 0.0, 0.0, sigma_b * sigma_b);
            let m = inv.g_measurement * noise * inv.g_measurement.transpose();
            let kind = if series.len() == 1 {
                FeatureKind::Point
            } else {
                FeatureKind::Hypothesis(HypothesisState {
                    index: j,
                    log_weight: log_w,
                    initial: *h,
                })
            };
            self.push_feature(
                id,
                kind,
                inv.landmark.as_slice(),
                &DMatrix::from_row_slice(2, 3, inv.g_robot.transpose().as_slice()),
                &DMatrix::from_row_slice(2, 2, m.transpose().as_slice()),
            );
        }
        if let Some(previous) = self.bearing_only.previous_scan_pose {
            self.apply_birth_evidence(id, series.len(), previous, mount);
        }
    }

    /// The ID was not detected at the previous scan (pose `previous`): every hypothesis of
    /// the `n` just added that would confidently have been visible from there is
    /// multiplied by `1 − P_D v_j` (see the module documentation).
    fn apply_birth_evidence(&mut self, id: u32, n: usize, previous: [f64; 3], mount: &SensorMount) {
        let cfg = *self.bo_config();
        if n < 2 || cfg.detection_probability == 0.0 {
            return;
        }
        let first = self.slots.len() - n;
        let pose = Vector3::from(previous);
        let mut lw = Vec::with_capacity(n);
        for k in first..self.slots.len() {
            debug_assert_eq!(self.slots[k].id, id);
            let o = self.slots[k].offset;
            let l = Vector2::new(self.mean[o], self.mean[o + 1]);
            let mut ll = log_weight(&self.slots[k]);
            if let Some(pred) = predict(&pose, &l, mount) {
                let p5 = self.cov.gather_block(&[0, 1, 2, o, o + 1]);
                let mut h = DMatrix::zeros(2, 5);
                h.view_mut((0, 0), (2, 3)).copy_from(&pred.h_robot);
                h.view_mut((0, 3), (2, 2)).copy_from(&pred.h_landmark);
                let sigma = &h * p5 * h.transpose();
                let v = visibility_probability(
                    &cfg,
                    pred.range_m,
                    sigma[(0, 0)].max(0.0).sqrt(),
                    pred.bearing_rad,
                    sigma[(1, 1)].max(0.0).sqrt(),
                );
                if v > CONFIDENTLY_VISIBLE {
                    ll += (1.0 - cfg.detection_probability * v)
                        .max(LIKELIHOOD_FLOOR)
                        .ln();
                }
            }
            lw.push(ll);
        }
        let lse = log_sum_exp(&lw);
        for (k, w) in (first..self.slots.len()).zip(lw) {
            if let FeatureKind::Hypothesis(h) = &mut self.slots[k].kind {
                h.log_weight = w - lse;
            }
        }
    }

    /// Removes every pending feature (hypotheses, inverse depth) of landmark `id`.
    pub(crate) fn remove_pending(&mut self, id: u32) -> bool {
        let mut found = false;
        while let Some(k) = self
            .slots
            .iter()
            .rposition(|s| s.id == id && !s.kind.is_point())
        {
            self.remove_slot(k);
            found = true;
        }
        found
    }

    /// Live hypotheses and inverse-depth features, in state order (read-only, for display:
    /// the slam_node marker namespace of hypotheses, the report's figures).
    pub fn hypotheses(&self) -> Vec<HypothesisView> {
        let pose = self.pose_vector();
        let mount = self.config.mount();
        self.slots
            .iter()
            .filter(|s| !s.kind.is_point())
            .map(|s| {
                let o = s.offset;
                match s.kind {
                    FeatureKind::Hypothesis(h) => HypothesisView {
                        landmark_id: s.id,
                        weight: h.log_weight.exp(),
                        x_m: self.mean[o],
                        y_m: self.mean[o + 1],
                        covariance: Matrix2::from_fn(|i, j| self.cov.get(o + i, o + j)),
                        observations: s.observations,
                        kind: PendingKind::Range {
                            index: h.index,
                            initial_range_m: h.initial.range_m,
                            initial_sigma_m: h.initial.sigma_m,
                        },
                    },
                    _ => {
                        let y = Vector4::new(
                            self.mean[o],
                            self.mean[o + 1],
                            self.mean[o + 2],
                            self.mean[o + 3],
                        );
                        let mut yv = y;
                        yv[3] = yv[3].max(inverse_depth::MIN_VIEW_INVERSE_DEPTH);
                        let (l, j) = inverse_depth::to_point(&yv);
                        let p4 = nalgebra::Matrix4::from_fn(|a, b| self.cov.get(o + a, o + b));
                        let c = j * p4 * j.transpose();
                        let sigma_rho = p4[(3, 3)].max(0.0).sqrt();
                        HypothesisView {
                            landmark_id: s.id,
                            weight: 1.0,
                            x_m: l.x,
                            y_m: l.y,
                            covariance: 0.5 * (c + c.transpose()),
                            observations: s.observations,
                            kind: PendingKind::InverseDepth {
                                anchor_m: [y[0], y[1]],
                                azimuth_rad: y[2],
                                inverse_depth_per_m: y[3],
                                sigma_inverse_depth_per_m: sigma_rho,
                                linearity_index: inverse_depth::linearity_index(
                                    &pose, &y, sigma_rho, &mount,
                                ),
                            },
                        }
                    }
                }
            })
            .collect()
    }

    /// Number of live hypotheses and inverse-depth features.
    pub fn hypothesis_count(&self) -> usize {
        self.slots.iter().filter(|s| !s.kind.is_point()).count()
    }

    /// IDs of landmarks still being initialized (ascending).
    pub fn pending_landmark_ids(&self) -> Vec<u32> {
        let mut ids: Vec<u32> = self
            .slots
            .iter()
            .filter(|s| !s.kind.is_point())
            .map(|s| s.id)
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }
}

fn log_weight(s: &Slot) -> f64 {
    match s.kind {
        FeatureKind::Hypothesis(h) => h.log_weight,
        _ => 0.0,
    }
}

#[cfg(test)]
#[path = "undelayed_tests.rs"]
mod tests;
