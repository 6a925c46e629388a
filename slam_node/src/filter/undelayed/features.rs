//! Bearing-only features entering and changing form in the state: the undelayed
//! initialization of a first sighting (the hypothesis series or an inverse-depth feature),
//! the birth evidence of the scan before it, and the conversion of an inverse-depth feature
//! to a point.

use nalgebra::{DMatrix, DVector, Matrix2, Vector2, Vector3, Vector4};

use super::pruning::log_weight;
use crate::bearing_only::inverse_depth;
use crate::bearing_only::likelihood::{
    log_sum_exp, visibility_probability, CONFIDENTLY_VISIBLE, LIKELIHOOD_FLOOR,
};
use crate::bearing_only::{geometric_series, BearingOnlyMethod};
use crate::covariance::congruence_resolved;
use crate::filter::EkfSlam;
use crate::initialization::inverse_observation;
use crate::observation_model::{predict, SensorMount};
use crate::state::{FeatureKind, HypothesisState, Slot};

impl EkfSlam {
    /// Replaces every inverse-depth feature whose linearity index is below `threshold` by
    /// its Euclidean point: `L = a + m(φ)/ρ`, `P_LL = J P_yy Jᵀ`, `P_L· = J P_y·`.
    pub(super) fn convert_linear_inverse_depth(&mut self, threshold: f64, mount: &SensorMount) {
        let pose = self.pose_vec();
        // Features whose conversion would overflow stay in inverse depth.
        let mut kept: Vec<u32> = Vec::new();
        loop {
            let candidate = self.slots.iter().position(|s| {
                s.kind == FeatureKind::InverseDepth && !kept.contains(&s.id) && {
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
            if !self.convert_to_point(k) {
                kept.push(self.slots[k].id);
            }
        }
    }

    /// Inverse-depth feature in slot `k` → Euclidean landmark appended at the end; `false`
    /// (unchanged) when the point or its covariance would not be finite.
    fn convert_to_point(&mut self, k: usize) -> bool {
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
        let finite = |v: &f64| v.is_finite();
        if !(l.iter().all(finite) && cross.iter().all(finite) && block.iter().all(finite)) {
            // Left in inverse depth: its Euclidean form would overflow.
            return false;
        }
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
        true
    }

    /// The covariance of a feature about to be appended: `P_ff = G_r P_rr G_rᵀ + M`,
    /// `P_f· = G_r P_r·`, with `M` the measurement part `G_z N G_zᵀ`; `None` when it or
    /// `mean` is not finite (a robot covariance near `f64::MAX` after hostile input
    /// overflows it) or a variance of `P_ff` is left to rounding ([`congruence_resolved`]),
    /// so that nothing is appended.
    fn feature_covariance(
        &self,
        mean: &[f64],
        g_r: &DMatrix<f64>,
        m: &DMatrix<f64>,
    ) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let robot_cols = self.cov.gather_columns(&[0, 1, 2]); // P_·r, n × 3
        let cross = g_r * robot_cols.transpose(); // d × n
        let prr = robot_cols.rows(0, 3).into_owned();
        let block = g_r * &prr * g_r.transpose() + m;
        let finite = |v: &f64| v.is_finite();
        (mean.iter().all(finite)
            && cross.iter().all(finite)
            && block.iter().all(finite)
            && congruence_resolved(g_r, &prr, m))
        .then_some((cross, block))
    }

    /// Appends a feature of dimension `d = mean.len()` with its covariance from
    /// [`Self::feature_covariance`].
    fn push_feature(
        &mut self,
        id: u32,
        kind: FeatureKind,
        mean: &[f64],
        (cross, block): &(DMatrix<f64>, DMatrix<f64>),
    ) {
        let offset = self.cov.dim();
        self.cov.push(cross, block);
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
    /// inverse-depth feature. `false` (nothing added) when a feature's covariance is not
    /// finite.
    pub(super) fn initialize_bearing_only(
        &mut self,
        id: u32,
        bearing_rad: f64,
        sigma_b: f64,
        mount: &SensorMount,
    ) -> bool {
        let cfg = *self.bo_config();
        let pose = self.pose_vec();
        if cfg.method == BearingOnlyMethod::InverseDepth {
            let init = inverse_depth::initialize(&pose, bearing_rad, cfg.rho_init_per_m, mount);
            let g_r = DMatrix::from_row_slice(4, 3, init.g_robot.transpose().as_slice());
            let g_z = DMatrix::from_row_slice(4, 2, init.g_measurement.transpose().as_slice());
            let noise = DMatrix::from_diagonal(&DVector::from_vec(vec![
                sigma_b * sigma_b,
                cfg.sigma_rho_per_m * cfg.sigma_rho_per_m,
            ]));
            let m = &g_z * noise * g_z.transpose();
            let Some(cov) = self.feature_covariance(init.feature.as_slice(), &g_r, &m) else {
                return false;
            };
            self.push_feature(id, FeatureKind::InverseDepth, init.feature.as_slice(), &cov);
            return true;
        }
        let series = geometric_series(cfg.s_min_m, cfg.s_max_m, cfg.alpha, cfg.beta)
            .expect("validated with the configuration");
        let log_w = -(series.len() as f64).ln();
        let features: Vec<_> = series
            .iter()
            .enumerate()
            .map(|(j, h)| {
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
                let g_r = DMatrix::from_row_slice(2, 3, inv.g_robot.transpose().as_slice());
                let m = DMatrix::from_row_slice(2, 2, m.transpose().as_slice());
                (kind, inv.landmark, g_r, m)
            })
            .collect();
        // Every hypothesis is checked before any is appended, so a series is added whole.
        // Against the state with the earlier ones appended, a hypothesis's covariance adds
        // only its cross terms with them, bounded by the two blocks checked here (P is PSD).
        if !features
            .iter()
            .all(|(_, l, g_r, m)| self.feature_covariance(l.as_slice(), g_r, m).is_some())
        {
            return false;
        }
        for (kind, landmark, g_r, m) in &features {
            if let Some(cov) = self.feature_covariance(landmark.as_slice(), g_r, m) {
                self.push_feature(id, *kind, landmark.as_slice(), &cov);
            }
        }
        if let Some(previous) = self.bearing_only.previous_scan_pose {
            self.apply_birth_evidence(id, series.len(), previous, mount);
        }
        true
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
}
