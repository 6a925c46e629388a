//! The range/bearing scan update: validate and associate (one call into
//! [`crate::association`]), fuse every re-observation in one batched correction, then place
//! the new landmarks from the corrected pose.

use nalgebra::{DMatrix, DVector, Matrix2, Vector2};

use super::associate::Plan;
use super::correction::RowBlock;
use super::linearity::Rows;
use super::{
    EkfSlam, FilterError, Observation, ObservationOutcome, RejectReason, ScanReport, SensorSetup,
    UpdateStats,
};
use crate::association::gating::RangeBearingNoise;
use crate::config::{FilterMode, JacobianPoint, MeasurementKind};
use crate::covariance::congruence_resolved;
use crate::initialization::inverse_observation;
use crate::observation_model::{predict, RangeBearingPrediction};
use crate::state::{FeatureKind, Slot};
use slam_math::angle::wrap_angle;

impl EkfSlam {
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
        if !noise.is_usable() {
            return Err(FilterError::InvalidInput(format!(
                "sensor noise must be finite and > 0 with a normal variance, got {noise:?}"
            )));
        }
        let prior_pose = self.pose();
        if let Some(ins) = self.inspector.as_deref_mut() {
            ins.correction = None;
            ins.created.clear();
        }
        let plans = self.associate(observations, sensor);
        let mut outcomes: Vec<Option<ObservationOutcome>> = plans
            .iter()
            .map(|p| match *p {
                Plan::Reject(reason) => Some(ObservationOutcome::Rejected { reason }),
                Plan::Fuse(_) | Plan::Place(_) => None,
            })
            .collect();

        let noise_model = self.range_bearing_noise(sensor);
        let pose = self.pose_vec();
        let mut blocks = Vec::new();
        let mut fused = Vec::new();
        // Committed with the correction: the state is unchanged when it fails.
        let mut counts = UpdateStats::default();
        for (i, p) in plans.iter().enumerate() {
            let Plan::Fuse(slot) = *p else {
                continue;
            };
            let id = self.slots[slot].id;
            if self.config.mode == FilterMode::OdometryOnly {
                outcomes[i] = Some(ObservationOutcome::Ignored { landmark_id: id });
                continue;
            }
            let o = &observations[i];
            let off = self.slots[slot].offset;
            let l = Vector2::new(self.mean[off], self.mean[off + 1]);
            let Some(pred) = predict(&pose, &l, &sensor.mount) else {
                outcomes[i] = Some(ObservationOutcome::Rejected {
                    reason: RejectReason::DegenerateGeometry,
                });
                continue;
            };
            let r = noise_model.at(pred.range_m);
            let rows = self
                .pairing_nonlinearity(&pred, &l, off, &r, &sensor.mount)
                .map_or(Rows::Both, |n| {
                    Rows::passing(&n, self.config.linearity_threshold)
                });
            match rows {
                Rows::None => {
                    counts.nonlinear_geometry_rejections += 1;
                    outcomes[i] = Some(ObservationOutcome::Rejected {
                        reason: RejectReason::NonlinearGeometry,
                    });
                    continue;
                }
                Rows::Range => counts.range_row_only += 1,
                Rows::Bearing => counts.bearing_row_only += 1,
                Rows::Both => {}
            }
            // ν = z − h(x), bearing wrapped
            let nu = Vector2::new(
                o.range_m - pred.range_m,
                wrap_angle(o.bearing_rad - pred.bearing_rad),
            );
            // FEJ: H at the robot prior (the current mean) and the landmark's first estimate.
            let jac = match self.first_estimates.get(&id) {
                Some(first) if self.config.jacobians == JacobianPoint::FirstEstimates => {
                    predict(&pose, first, &sensor.mount).unwrap_or(pred)
                }
                _ => pred,
            };
            blocks.push(row_block(slot, rows, &jac, &nu, &r));
            fused.push((i, id, rows));
        }
        if self.config.update_iterations > 1 && !blocks.is_empty() {
            let z: Vec<(&Observation, Rows)> = fused
                .iter()
                .map(|&(i, _, rows)| (&observations[i], rows))
                .collect();
            self.iterate_linearisation(&mut blocks, &z, &sensor.mount)?;
        }
        let innovation = if blocks.is_empty() {
            None
        } else {
            // The invariant retraction rotates the landmarks with the robot's heading
            // correction, which a fixed map must not do: there it is the standard EKF.
            let prior = (self.config.jacobians == JacobianPoint::Invariant && !self.map_fixed)
                .then(|| self.mean.clone());
            let innovation = self.joint_correction(&blocks)?;
            if let Some(prior) = prior {
                self.retract_invariant(&prior);
            }
            for &(i, id, _) in &fused {
                outcomes[i] = Some(ObservationOutcome::Updated { landmark_id: id });
                let k = self.by_id[&id];
                self.slots[k].observations += 1;
            }
            Some(innovation)
        };
        let nis = innovation.map(|(nis, _)| nis);
        let u = &mut self.update_stats;
        u.nonlinear_geometry_rejections += counts.nonlinear_geometry_rejections;
        u.range_row_only += counts.range_row_only;
        u.bearing_row_only += counts.bearing_row_only;
        let nis_dof = if nis.is_some() {
            blocks.iter().map(|b| b.innovation.len()).sum()
        } else {
            0
        };

        for (i, p) in plans.iter().enumerate() {
            if let Plan::Place(id) = *p {
                if self.map_fixed {
                    outcomes[i] = Some(ObservationOutcome::Rejected {
                        reason: RejectReason::NotInFixedMap,
                    });
                    continue;
                }
                let o = &observations[i];
                outcomes[i] = Some(if self.add_landmark(id, o.range_m, o.bearing_rad, sensor) {
                    ObservationOutcome::Initialized { landmark_id: id }
                } else {
                    ObservationOutcome::Rejected {
                        reason: RejectReason::NonFinite,
                    }
                });
            }
        }
        let outcomes: Vec<ObservationOutcome> = outcomes
            .into_iter()
            .map(|o| o.expect("every observation has an outcome"))
            .collect();
        let nis_test = self.record_nis(nis, nis_dof);
        let report = ScanReport {
            outcomes,
            nis,
            nis_dof,
            nis_test,
            innovation_log_det: innovation.map(|(_, log_det)| log_det),
        };
        if self.inspector.is_some() {
            self.record_inspection(prior_pose, observations, &blocks, &fused, &report);
        }
        if !self.map_fixed {
            self.manage_map(&report.outcomes);
        }
        Ok(report)
    }

    /// The sensor's noise with the configured range-proportional part.
    fn range_bearing_noise(&self, sensor: &SensorSetup) -> RangeBearingNoise {
        RangeBearingNoise {
            sigma: sensor.noise,
            range_fraction: self.config.range_noise_fraction,
        }
    }
}

/// The correction rows `rows` of one pairing: Jacobians of `jac`, innovation `nu`, noise `r`.
pub(super) fn row_block(
    slot: usize,
    rows: Rows,
    jac: &RangeBearingPrediction,
    nu: &Vector2<f64>,
    r: &Matrix2<f64>,
) -> RowBlock {
    let idx = rows.indices();
    let k = idx.len();
    RowBlock {
        slot,
        h_robot: DMatrix::from_fn(k, 3, |a, c| jac.h_robot[(idx[a], c)]),
        h_landmark: DMatrix::from_fn(k, 2, |a, c| jac.h_landmark[(idx[a], c)]),
        innovation: DVector::from_fn(k, |a, _| nu[idx[a]]),
        r: DMatrix::from_fn(k, k, |a, b| r[(idx[a], idx[b])]),
    }
}

impl EkfSlam {
    /// Places a landmark from its first sighting:
    /// `L = g(x_r, z)`, `P_LL = G_r P_rr G_rᵀ + G_z R G_zᵀ`, `P_Lx = G_r P_r·`.
    ///
    /// `false` (nothing placed) when `L` or its covariance is not finite: a finite but
    /// enormous range or mount offset overflows them, and ∞ in `P` would become NaN in
    /// every update after. Also when a variance of `L` is left to rounding
    /// ([`congruence_resolved`]: a robot covariance of 1e60 after hostile input).
    fn add_landmark(
        &mut self,
        id: u32,
        range_m: f64,
        bearing_rad: f64,
        sensor: &SensorSetup,
    ) -> bool {
        let inv = inverse_observation(&self.pose_vec(), range_m, bearing_rad, &sensor.mount);
        let r = self.range_bearing_noise(sensor).at(range_m);
        let robot_cols = self.cov.gather_columns(&[0, 1, 2]); // n × 3 = P_·r = P_r·ᵀ
        let g_r = DMatrix::from_iterator(2, 3, inv.g_robot.iter().copied());
        let cross = &g_r * robot_cols.transpose(); // 2 × n
        let prr = self.pose_covariance();
        let block = inv.g_robot * prr * inv.g_robot.transpose()
            + inv.g_measurement * r * inv.g_measurement.transpose();
        let finite = |v: &f64| v.is_finite();
        if !(inv.landmark.iter().all(finite)
            && block.iter().all(finite)
            && cross.iter().all(finite)
            && congruence_resolved(
                &inv.g_robot,
                &prr,
                &(inv.g_measurement * r * inv.g_measurement.transpose()),
            ))
        {
            return false;
        }
        let offset = self.cov.dim();
        if let Some(ins) = self.inspector.as_deref_mut() {
            ins.created.push(super::inspect::NewLandmark {
                landmark_id: id,
                state_index: offset,
                position: [inv.landmark.x, inv.landmark.y],
                g_robot: inv.g_robot,
                g_measurement: inv.g_measurement,
                r,
                robot_covariance: prr,
                covariance: block,
                cross_robot: nalgebra::Matrix2x3::from_fn(|i, j| cross[(i, j)]),
            });
        }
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
        true
    }
}
