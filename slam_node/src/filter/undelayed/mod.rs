//! The bearing-only scan update: undelayed initialization of new landmarks, the weighting
//! and pruning of hypotheses, the two update policies, and inverse-depth features.
//!
//! # Observation
//! Only the body-frame bearing is fused: `ν = wrap(b − h_b(x_r, L))`, a 1-D innovation with
//! `R = σ_b²` and the sparse Jacobian `[∂h_b/∂x_r, 0 … ∂h_b/∂L … 0]` (the bearing row of the
//! range/bearing model, or [`crate::bearing_only::inverse_depth::predict_bearing`]). All rows of a scan
//! go into one batched correction (`EkfSlam::joint_update`, Joseph form).
//!
//! # Initialization (first sighting of an ID)
//! For every hypothesis `(s_j, σ_j)` of [`crate::bearing_only::geometric_series`] the landmark is placed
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

mod features;
mod predict;
mod pruning;
#[cfg(test)]
mod tests;
mod views;

use std::collections::{HashMap, HashSet};

use super::correction::RowBlock;
use super::{
    EkfSlam, FilterError, Observation, ObservationOutcome, RejectReason, ScanReport, SensorSetup,
};
use crate::association::{identify, DuplicateScope};
use crate::bearing_only::likelihood::{
    log_normal_pdf, log_sum_exp, CONFIDENTLY_INVISIBLE, CONFIDENTLY_VISIBLE, LIKELIHOOD_FLOOR,
};
use crate::bearing_only::{validate_bearing, BearingOnlyConfig, BearingOnlyMethod};
use crate::config::FilterMode;
use crate::state::FeatureKind;
use predict::{PointPrediction, StateIndex};
use slam_math::angle::wrap_angle;

/// Smallest FIS share: `R_j = R/ρ_j` stays finite.
const MIN_SHARE: f64 = 1e-12;

/// What the bearing-only update keeps between scans.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct BearingOnlyState {
    /// Robot pose estimate after the previous scan update, for the negative information
    /// of the scan before a first sighting.
    pub previous_scan_pose: Option<[f64; 3]>,
}

impl EkfSlam {
    /// The `bearing_only` section of the configuration.
    fn bo_config(&self) -> &BearingOnlyConfig {
        &self.config.bearing_only
    }

    /// Scan update in bearing-only mode (see the module documentation). Known-ID
    /// association only; ranges are ignored.
    pub(crate) fn update_bearing_only(
        &mut self,
        observations: &[Observation],
        sensor: &SensorSetup,
    ) -> Result<ScanReport, FilterError> {
        let sigma_b = sensor.noise.bearing_rad;
        if !crate::config::usable_std(sigma_b) {
            return Err(FilterError::InvalidInput(format!(
                "bearing noise σ must be finite and > 0 with a normal variance, got {sigma_b}"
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
        // Any detection of an ID, usable or not, is a sighting of it: it counts towards
        // a duplicate, and it means the ID was not missed.
        let usable: Vec<bool> = outcomes.iter().map(Option::is_none).collect();
        let mut detection_of: HashMap<u32, usize> = HashMap::new();
        for (i, id) in identify(observations, &usable, DuplicateScope::All)
            .into_iter()
            .enumerate()
        {
            match id {
                Some(Ok(id)) => {
                    detection_of.insert(id, i);
                }
                Some(Err(reason)) => outcomes[i] = Some(ObservationOutcome::Rejected { reason }),
                None => {}
            }
        }
        let sighted: HashSet<u32> = observations.iter().filter_map(|o| o.id).collect();

        let index = StateIndex::build(&self.slots);
        let mut blocks: Vec<RowBlock> = Vec::new();
        let mut fused: Vec<(usize, u32)> = Vec::new();
        let mut new_ids: Vec<(usize, u32)> = Vec::new();
        // (slot, new log-weight), applied once the correction has succeeded.
        let mut new_weights: Vec<(usize, f64)> = Vec::new();

        // Hypothesis groups: reweight all (detected or not), then pick their rows.
        for (&id, group) in &index.groups {
            // Any detection carrying the ID, even a rejected one, means "not missed".
            let mentioned = sighted.contains(&id);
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

        // Ordinary landmarks and inverse-depth features; first sightings. The linearity test
        // of the range/bearing update (`filter::linearity`) is not applied: measured on
        // q4_multi_landmark it rejects most bearings of points whose depth is still
        // uncertain (the cross term of depth and tangential error), which lowers the recall
        // and the NEES-in-band share; inverse-depth features have their own linearity index.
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

        let innovation = if blocks.is_empty() {
            None
        } else {
            Some(self.joint_correction(&blocks)?)
        };
        let nis = innovation.map(|(nis, _)| nis);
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
            let placed =
                self.initialize_bearing_only(id, observations[i].bearing_rad, sigma_b, &mount);
            outcomes[i] = Some(if placed {
                ObservationOutcome::Initialized { landmark_id: id }
            } else {
                ObservationOutcome::Rejected {
                    reason: RejectReason::NonFinite,
                }
            });
        }
        self.prune_hypotheses(cfg.prune_tau);
        if cfg.method == BearingOnlyMethod::InverseDepth {
            self.convert_linear_inverse_depth(cfg.linearity_threshold, &mount);
        }
        self.bearing_only.previous_scan_pose = Some(self.pose());
        let nis_test = self.record_nis(nis, nis_dof);
        Ok(ScanReport {
            outcomes: outcomes
                .into_iter()
                .map(|o| o.expect("every observation has an outcome"))
                .collect(),
            nis,
            nis_dof,
            nis_test,
            innovation_log_det: innovation.map(|(_, log_det)| log_det),
        })
    }
}
