//! One scan's association against the filter's map: the glue between the EKF state and
//! the search algorithms.
//!
//! Unknown IDs, per scan:
//! 1. bring the [`SpatialIndex`] up to date (O(n) float compares, no Mahalanobis test);
//! 2. per detection, query the index with the conservative radius of
//!    [`super::spatial_index`] and compute `d²` only for the landmarks it returns (each
//!    landmark's `h(x̂)`, `H` and `S⁻¹` once per scan);
//! 3. nearest neighbour or JCBB over the pairs with `d² < γ_a`;
//! 4. with `loop_closure_min_support = k > 1`, the scan's loop-closure pairings (those with
//!    `√(det S / det R) ≥ loop_closure_innovation_ratio`: a landmark whose position relative
//!    to the robot has grown uncertain, so that fusing it moves the estimate far) are kept
//!    only if at least `k` of them were associated, else dropped
//!    ([`RejectReason::UnsupportedLoopClosure`]): one clutter point in one wide gate cannot
//!    close a loop, and with JCBB the `k` supporting pairings are jointly compatible;
//! 5. an unpaired detection is a new landmark if `min d² ≥ γ_n`, otherwise it is rejected:
//!    [`RejectReason::Ambiguous`] (NN: its landmark went to a closer detection),
//!    [`RejectReason::NotJointlyCompatible`] (JCBB left it out),
//!    [`RejectReason::InnovationGate`] (only the innovation gate kept it from pairing) or
//!    [`RejectReason::BetweenGates`] (between GATE_REJECT and GATE_AUGMENT).
//!
//! Known IDs: the ID names the landmark; with an innovation gate configured, a pairing
//! with `d² > χ²₂(p_g)` is rejected ([`RejectReason::InnovationGate`]), never fused.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::gating::{measurement_noise, Gates, LandmarkPrediction};
use super::jcbb::{jcbb, JcbbOptions, PairCovariance, Pairing};
use super::nearest_neighbour::{nearest_neighbour, Candidate, Decision};
use super::spatial_index::{sqrt_max_eigenvalue, IntMap, QueryBound, SpatialIndex};
use super::SPATIAL_INDEX_CELL_M;
use crate::config::{AssociationMode, FilterConfig};
use crate::covariance::JointCovariance;
use crate::filter::{
    AssocResult, EkfSlam, Observation, ObservationOutcome, RejectReason, SensorSetup, Slot,
};
use crate::observation_model::{sensor_position, SensorMount};

/// Cumulative association counters of a filter (see [`EkfSlam::association_stats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AssociationStats {
    /// Scans associated.
    pub scans: u64,
    /// Landmark predictions (`h`, `H`, `S⁻¹`) computed.
    pub landmark_predictions: u64,
    /// Detection–landmark `d²` evaluated (the index's survivors).
    pub mahalanobis_tests: u64,
    /// Pairings rejected by the innovation gate (known IDs), or detections kept from
    /// pairing only by it (unknown IDs).
    pub innovation_gate_rejections: u64,
    /// Detections between the association and the new-landmark gate.
    pub between_gates_rejections: u64,
    /// Nearest neighbour: detections whose landmark went to a closer one.
    pub ambiguous_rejections: u64,
    /// JCBB: detections with compatible landmarks left out of the joint hypothesis.
    pub jcbb_unpaired_rejections: u64,
    /// Loop-closure pairings dropped for want of `loop_closure_min_support`.
    pub loop_closure_unsupported_rejections: u64,
    /// JCBB interpretation-tree nodes visited.
    pub jcbb_nodes: u64,
    /// JCBB joint compatibility tests.
    pub jcbb_joint_tests: u64,
    /// Scans where the JCBB node bound stopped the search (best found used).
    pub jcbb_truncated_scans: u64,
    /// Most JCBB nodes in one scan.
    pub jcbb_max_nodes_per_scan: u64,
}

/// What association decided for one detection ([`EkfSlam::associate_only`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AssociationDecision {
    /// Would be fused into this landmark.
    Existing {
        /// Map ID.
        landmark_id: u32,
    },
    /// Would create a landmark.
    New,
    /// Would be rejected.
    Rejected {
        /// Why.
        reason: RejectReason,
    },
}

/// What unknown-ID association decided for one detection (slot level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnknownDecision {
    /// Fuse into this slot.
    Existing(usize),
    /// A new landmark.
    New,
    /// Neither.
    Rejected(RejectReason),
}

/// Per-filter association state: the spatial index, the resolved gates and the counters.
#[derive(Debug, Clone)]
pub struct ScanAssociationState {
    pub(crate) index: SpatialIndex,
    pub(crate) gates: Gates,
    pub(crate) stats: AssociationStats,
    pub(crate) jcbb: JcbbOptions,
    /// Candidates from the spatial index (default) or from the whole map.
    pub(crate) use_index: bool,
}

impl ScanAssociationState {
    /// State for a validated configuration.
    pub fn new(config: &FilterConfig) -> Self {
        Self {
            index: SpatialIndex::new(SPATIAL_INDEX_CELL_M),
            gates: Gates::from_config(config),
            stats: AssociationStats::default(),
            jcbb: JcbbOptions {
                max_nodes: config.jcbb_max_nodes,
                prune: true,
            },
            use_index: true,
        }
    }
}

/// Read-only view of the state a prediction needs.
struct Context<'a> {
    mean: &'a [f64],
    cov: &'a JointCovariance,
    pose: Vector3<f64>,
    p_rr: Matrix3<f64>,
    r: Matrix2<f64>,
    mount: SensorMount,
}

impl<'a> Context<'a> {
    fn new(mean: &'a [f64], cov: &'a JointCovariance, sensor: &SensorSetup) -> Self {
        Self {
            mean,
            cov,
            pose: Vector3::new(mean[0], mean[1], mean[2]),
            p_rr: Matrix3::from_fn(|i, j| cov.get(i, j)),
            r: measurement_noise(sensor.noise.range_m, sensor.noise.bearing_rad),
            mount: sensor.mount,
        }
    }

    fn predict(&self, slot: usize, offset: usize) -> Option<LandmarkPrediction> {
        LandmarkPrediction::new(
            slot,
            offset,
            self.mean,
            self.cov,
            &self.pose,
            &self.p_rr,
            &self.r,
            &self.mount,
        )
    }

    /// `g(x̂_r, z)`: the detection in the world frame.
    fn project(&self, o: &Observation) -> Vector2<f64> {
        let (s, _) = sensor_position(&self.pose, &self.mount);
        let a = self.pose[2] + self.mount.yaw_rad + o.bearing_rad;
        s + o.range_m * Vector2::new(a.cos(), a.sin())
    }

    fn query_bound(&self, sensor: &SensorSetup, gamma: f64) -> QueryBound {
        let p = &self.p_rr;
        let sigma_theta = p[(2, 2)].max(0.0).sqrt();
        let arm = self.mount.x_m.hypot(self.mount.y_m);
        QueryBound {
            sqrt_gamma: gamma.sqrt(),
            sigma_position_m: sqrt_max_eigenvalue(p[(0, 0)], p[(0, 1)], p[(1, 1)])
                + arm * sigma_theta,
            sigma_heading_rad: sigma_theta,
            sigma_range_m: sensor.noise.range_m,
            sigma_bearing_rad: sensor.noise.bearing_rad,
        }
    }
}

/// The scalar gates of a scan (copied out so the joint table can be borrowed mutably).
#[derive(Debug, Clone, Copy)]
struct GateValues {
    mahalanobis_threshold: f64,
    associate: f64,
    new_landmark: f64,
}

impl GateValues {
    fn of(g: &Gates) -> Self {
        Self {
            mahalanobis_threshold: g.mahalanobis_threshold,
            associate: g.associate,
            new_landmark: g.new_landmark,
        }
    }
}

/// One scored detection–landmark pair; `local` indexes the scan's predictions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scored {
    pub obs: usize,
    pub local: usize,
    pub nu: Vector2<f64>,
    pub d2: f64,
}

/// The predictions and `d²` of one scan.
pub(crate) struct Scoring {
    pub preds: Vec<LandmarkPrediction>,
    pub scored: Vec<Scored>,
}

/// Scores detections against the given slots per detection (sorted, deduplicated).
fn score(
    ctx: &Context<'_>,
    slots: &[Slot],
    observations: &[Observation],
    candidates: &[Vec<usize>],
    stats: &mut AssociationStats,
) -> Scoring {
    let mut local: IntMap<usize, Option<usize>> = IntMap::default();
    let mut preds = Vec::new();
    let mut scored = Vec::new();
    for (i, cands) in candidates.iter().enumerate() {
        let o = &observations[i];
        for &slot in cands {
            let l = *local.entry(slot).or_insert_with(|| {
                stats.landmark_predictions += 1;
                ctx.predict(slot, slots[slot].offset).map(|p| {
                    preds.push(p);
                    preds.len() - 1
                })
            });
            let Some(l) = l else { continue };
            let nu = preds[l].innovation(o.range_m, o.bearing_rad);
            let d2 = preds[l].d2(&nu);
            stats.mahalanobis_tests += 1;
            if d2.is_finite() {
                scored.push(Scored {
                    obs: i,
                    local: l,
                    nu,
                    d2,
                });
            }
        }
    }
    Scoring { preds, scored }
}

/// Joint innovation covariance blocks over the map's predictions: O(1) reads of `P` per
/// block, never a dense matrix.
struct MapPairs<'a> {
    preds: &'a [LandmarkPrediction],
    pairs: &'a [Pairing],
    cov: &'a JointCovariance,
    p_rr: Matrix3<f64>,
    cross: IntMap<(usize, usize), Matrix2<f64>>,
}

impl PairCovariance for MapPairs<'_> {
    fn block(&mut self, p: usize, q: usize) -> Matrix2<f64> {
        let (la, lb) = (self.pairs[p].landmark, self.pairs[q].landmark);
        let (a, b) = (&self.preds[la], &self.preds[lb]);
        if p == q {
            return a.s;
        }
        // C_pq = H_r^a P_rr H_r^bᵀ + H_r^a P_rb H_L^bᵀ + H_L^a P_ar H_r^bᵀ + H_L^a P_ab H_L^bᵀ
        let cov = self.cov;
        let p_ab = *self
            .cross
            .entry((la, lb))
            .or_insert_with(|| Matrix2::from_fn(|i, j| cov.get(a.offset + i, b.offset + j)));
        a.h_robot * self.p_rr * b.h_robot.transpose()
            + a.h_robot * b.p_rl * b.h_landmark.transpose()
            + a.h_landmark * a.p_rl.transpose() * b.h_robot.transpose()
            + a.h_landmark * p_ab * b.h_landmark.transpose()
    }
}

impl EkfSlam {
    /// Cumulative association counters.
    pub fn association_stats(&self) -> &AssociationStats {
        &self.association.stats
    }

    /// The gates in force.
    pub fn gates(&self) -> &Gates {
        &self.association.gates
    }

    /// The spatial index (synchronised at the start of each unknown-ID scan).
    pub fn spatial_index(&self) -> &SpatialIndex {
        &self.association.index
    }

    /// Candidates from the spatial index (`true`, the default) or from every landmark
    /// (`false`: the O(n)-per-detection reference). The decisions are the same either way
    /// (the index is conservative); only the cost differs.
    pub fn set_spatial_index(&mut self, enabled: bool) {
        self.association.use_index = enabled;
    }

    /// Unknown-ID association of one scan with the configured sensor, without fusing
    /// anything (benchmarks, diagnostics): one decision per observation, `None` for an
    /// invalid observation. The counters and the spatial index are updated; the estimate
    /// is not. With known IDs, every valid observation is `UnknownDecision::New` or
    /// `Existing` by its ID, after the innovation gate.
    pub fn associate_only(
        &mut self,
        observations: &[Observation],
    ) -> Vec<Option<AssociationDecision>> {
        let decisions = self.associate_slots(observations);
        decisions
            .into_iter()
            .map(|d| {
                d.map(|d| match d {
                    UnknownDecision::Existing(slot) => AssociationDecision::Existing {
                        landmark_id: self.slots[slot].id,
                    },
                    UnknownDecision::New => AssociationDecision::New,
                    UnknownDecision::Rejected(reason) => AssociationDecision::Rejected { reason },
                })
            })
            .collect()
    }

    fn associate_slots(&mut self, observations: &[Observation]) -> Vec<Option<UnknownDecision>> {
        let sensor = self.default_sensor();
        let mut outcomes: Vec<Option<ObservationOutcome>> = observations
            .iter()
            .map(|o| {
                crate::filter::validate_observation(o)
                    .map(|reason| ObservationOutcome::Rejected { reason })
            })
            .collect();
        if self.config.association != AssociationMode::Known {
            return self.associate_unknown(observations, &outcomes, &sensor);
        }
        let mut result: Vec<Option<AssocResult>> = observations
            .iter()
            .enumerate()
            .map(|(i, o)| {
                if outcomes[i].is_some() {
                    return None;
                }
                Some(match o.id.and_then(|id| self.by_id.get(&id)) {
                    Some(&slot) => AssocResult::Existing(slot),
                    None => AssocResult::New(0),
                })
            })
            .collect();
        self.gate_known(observations, &mut outcomes, &mut result, &sensor);
        (0..observations.len())
            .map(|i| match (result[i], outcomes[i]) {
                (Some(AssocResult::Existing(slot)), _) => Some(UnknownDecision::Existing(slot)),
                (Some(AssocResult::New(_)), _) => Some(UnknownDecision::New),
                (None, Some(ObservationOutcome::Rejected { reason })) => {
                    Some(UnknownDecision::Rejected(reason))
                }
                _ => None,
            })
            .collect()
    }

    /// Known IDs: rejects every pairing that fails the innovation gate (if configured).
    pub(crate) fn gate_known(
        &mut self,
        observations: &[Observation],
        outcomes: &mut [Option<ObservationOutcome>],
        result: &mut [Option<AssocResult>],
        sensor: &SensorSetup,
    ) {
        self.association.stats.scans += 1;
        let Some(gate) = self.association.gates.innovation else {
            return;
        };
        let ctx = Context::new(&self.mean, &self.cov, sensor);
        for (i, r) in result.iter_mut().enumerate() {
            let Some(AssocResult::Existing(slot)) = *r else {
                continue;
            };
            // A degenerate prediction is left for the update to reject.
            let Some(pred) = ctx.predict(slot, self.slots[slot].offset) else {
                continue;
            };
            let o = &observations[i];
            let d2 = pred.d2(&pred.innovation(o.range_m, o.bearing_rad));
            self.association.stats.landmark_predictions += 1;
            self.association.stats.mahalanobis_tests += 1;
            if d2.is_nan() || d2 > gate {
                *r = None;
                outcomes[i] = Some(ObservationOutcome::Rejected {
                    reason: RejectReason::InnovationGate,
                });
                self.association.stats.innovation_gate_rejections += 1;
            }
        }
    }

    /// The index's candidate slots per still-valid detection (sorted).
    fn indexed_candidates(
        &mut self,
        observations: &[Observation],
        outcomes: &[Option<ObservationOutcome>],
        ctx_sensor: &SensorSetup,
    ) -> Vec<Vec<usize>> {
        self.association
            .index
            .sync(&self.slots, &self.mean, &self.cov);
        let ctx = Context::new(&self.mean, &self.cov, ctx_sensor);
        let bound = ctx.query_bound(ctx_sensor, self.association.gates.reach());
        let mut ids = Vec::new();
        observations
            .iter()
            .enumerate()
            .map(|(i, o)| {
                if outcomes[i].is_some() {
                    return Vec::new();
                }
                ids.clear();
                self.association
                    .index
                    .query(&ctx.project(o), o.range_m, &bound, &mut ids);
                let mut slots: Vec<usize> = ids.iter().map(|id| self.by_id[id]).collect();
                slots.sort_unstable();
                slots
            })
            .collect()
    }

    /// Brute force: every landmark is a candidate of every still-valid detection. The
    /// reference the index is tested against.
    fn all_candidates(
        &self,
        observations: &[Observation],
        outcomes: &[Option<ObservationOutcome>],
    ) -> Vec<Vec<usize>> {
        (0..observations.len())
            .map(|i| {
                if outcomes[i].is_some() {
                    Vec::new()
                } else {
                    let mut slots: Vec<usize> = self.by_id.values().copied().collect();
                    slots.sort_unstable();
                    slots
                }
            })
            .collect()
    }

    /// Scores `candidates` (per detection).
    fn score_candidates(
        &mut self,
        observations: &[Observation],
        candidates: &[Vec<usize>],
        sensor: &SensorSetup,
    ) -> Scoring {
        let ctx = Context::new(&self.mean, &self.cov, sensor);
        score(
            &ctx,
            &self.slots,
            observations,
            candidates,
            &mut self.association.stats,
        )
    }

    /// Unknown IDs: nearest neighbour or JCBB on the indexed candidates, then the gates.
    pub(crate) fn associate_unknown(
        &mut self,
        observations: &[Observation],
        outcomes: &[Option<ObservationOutcome>],
        sensor: &SensorSetup,
    ) -> Vec<Option<UnknownDecision>> {
        self.association.stats.scans += 1;
        let n = observations.len();
        // Unknown-ID association runs with range–bearing point landmarks only (the
        // configuration refuses anything else), so every slot is a mapped point.
        debug_assert_eq!(self.slots.len(), self.by_id.len(), "point landmarks only");
        let candidates = if self.association.use_index && self.slots.len() == self.by_id.len() {
            self.indexed_candidates(observations, outcomes, sensor)
        } else {
            self.all_candidates(observations, outcomes)
        };
        let Scoring { preds, scored } = self.score_candidates(observations, &candidates, sensor);
        let gates = GateValues::of(&self.association.gates);
        let mut min_d2 = vec![f64::INFINITY; n];
        for s in &scored {
            min_d2[s.obs] = min_d2[s.obs].min(s.d2);
        }
        let gated: Vec<&Scored> = scored.iter().filter(|s| s.d2 < gates.associate).collect();
        let mut paired: Vec<Option<usize>> = vec![None; n]; // slot per detection
        let mut lost = vec![false; n];
        match self.config.association {
            AssociationMode::Jcbb => {
                let pairs: Vec<Pairing> = gated
                    .iter()
                    .map(|s| Pairing {
                        obs: s.obs,
                        landmark: s.local,
                        nu: s.nu,
                        d2: s.d2,
                    })
                    .collect();
                let mut blocks = MapPairs {
                    preds: &preds,
                    pairs: &pairs,
                    cov: &self.cov,
                    p_rr: Matrix3::from_fn(|i, j| self.cov.get(i, j)),
                    cross: IntMap::default(),
                };
                let joint_gates = &mut self.association.gates;
                let res = jcbb(
                    n,
                    &pairs,
                    &mut blocks,
                    |k| joint_gates.joint(k),
                    self.association.jcbb,
                );
                let st = &mut self.association.stats;
                st.jcbb_nodes += res.nodes;
                st.jcbb_joint_tests += res.joint_tests;
                st.jcbb_max_nodes_per_scan = st.jcbb_max_nodes_per_scan.max(res.nodes);
                st.jcbb_truncated_scans += u64::from(res.truncated);
                for (i, a) in res.assignment.iter().enumerate() {
                    match a {
                        Some(p) => paired[i] = Some(preds[pairs[*p].landmark].slot),
                        None => lost[i] = pairs.iter().any(|p| p.obs == i),
                    }
                }
            }
            _ => {
                let cands: Vec<Candidate> = gated
                    .iter()
                    .map(|s| Candidate {
                        obs: s.obs,
                        landmark: preds[s.local].slot,
                        d2: s.d2,
                    })
                    .collect();
                for (i, d) in nearest_neighbour(&cands, n, gates.associate)
                    .into_iter()
                    .enumerate()
                {
                    match d {
                        Decision::Match(slot) => paired[i] = Some(slot),
                        Decision::Ambiguous => lost[i] = true,
                        Decision::New => {}
                    }
                }
            }
        }
        let mut unsupported = vec![false; n];
        if self.config.loop_closure_min_support > 1 {
            let r = measurement_noise(sensor.noise.range_m, sensor.noise.bearing_rad);
            let ratio2 = self.config.loop_closure_innovation_ratio.powi(2);
            let pred_of: IntMap<usize, usize> =
                preds.iter().enumerate().map(|(k, p)| (p.slot, k)).collect();
            // √(det S / det R) ≥ ratio, squared to stay off the square root.
            let closing: Vec<usize> = (0..n)
                .filter(|&i| {
                    paired[i].is_some_and(|slot| {
                        preds[pred_of[&slot]].s.determinant() >= ratio2 * r.determinant()
                    })
                })
                .collect();
            if closing.len() < self.config.loop_closure_min_support as usize {
                for i in closing {
                    paired[i] = None;
                    unsupported[i] = true;
                }
            }
        }
        let jcbb_mode = self.config.association == AssociationMode::Jcbb;
        let st = &mut self.association.stats;
        (0..n)
            .map(|i| {
                if outcomes[i].is_some() {
                    return None;
                }
                Some(if let Some(slot) = paired[i] {
                    UnknownDecision::Existing(slot)
                } else if unsupported[i] {
                    st.loop_closure_unsupported_rejections += 1;
                    UnknownDecision::Rejected(RejectReason::UnsupportedLoopClosure)
                } else if min_d2[i] >= gates.new_landmark {
                    UnknownDecision::New
                } else if lost[i] {
                    if jcbb_mode {
                        st.jcbb_unpaired_rejections += 1;
                        UnknownDecision::Rejected(RejectReason::NotJointlyCompatible)
                    } else {
                        st.ambiguous_rejections += 1;
                        UnknownDecision::Rejected(RejectReason::Ambiguous)
                    }
                } else if min_d2[i] < gates.mahalanobis_threshold {
                    st.innovation_gate_rejections += 1;
                    UnknownDecision::Rejected(RejectReason::InnovationGate)
                } else {
                    st.between_gates_rejections += 1;
                    UnknownDecision::Rejected(RejectReason::BetweenGates)
                })
            })
            .collect()
    }
}
