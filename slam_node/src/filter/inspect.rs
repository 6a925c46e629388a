//! What one range/bearing scan update computed, for inspection (the offline runner's
//! `--trace`): per detection the decision, the predicted measurement, innovation, `S`,
//! NIS, the non-zero blocks of `H`, the gain rows of the robot and of the observed
//! landmark, and for a new landmark the inverse-observation Jacobians and the covariance
//! blocks it created.
//!
//! Nothing is recorded unless [`EkfSlam::set_inspection`] turned it on: the update then
//! keeps copies of quantities it computes anyway (and solves for the few gain rows asked
//! for); otherwise it costs one branch per update.
//!
//! The update fuses all re-observations of a scan in one batched correction, so `S` and
//! the gain are those of the batch: a detection's `s` is its 2×2 diagonal block of the
//! joint `S`, its gain rows are its two columns of the joint `K = P Hᵀ S⁻¹`, and its `nis`
//! is `νᵢᵀ Sᵢᵢ⁻¹ νᵢ` over that block (the batch NIS is [`UpdateInspection::nis`]).

use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x3, Matrix3};

use super::linearity::Rows;
use super::{EkfSlam, ObservationOutcome};

/// A re-observation fused into the state.
///
/// The linearity test may fuse one row of a pairing only (range `0` or bearing `1`):
/// `rows` lists the fused ones, and the entries of the other row are NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct FusedDetection {
    /// Map ID.
    pub landmark_id: u32,
    /// The measurement rows fused: `[0, 1]` for range and bearing.
    pub rows: Vec<usize>,
    /// Row of the landmark's x in the state (its y is the next row).
    pub state_index: usize,
    /// Predicted `[range, bearing]` at the linearisation point.
    pub predicted: [f64; 2],
    /// `z − h(x)`, bearing wrapped.
    pub innovation: [f64; 2],
    /// This detection's 2×2 block of the batch's `S = H P Hᵀ + R`.
    pub s: Matrix2<f64>,
    /// Its measurement noise `R` (2×2).
    pub r: Matrix2<f64>,
    /// `νᵀ S⁻¹ ν` over that block.
    pub nis: f64,
    /// ∂h/∂(x, y, θ) (2×3).
    pub h_robot: Matrix2x3<f64>,
    /// ∂h/∂(landmark x, y) (2×2).
    pub h_landmark: Matrix2<f64>,
    /// Gain rows of the robot (3×2: rows x, y, θ; this detection's two columns).
    pub gain_robot: nalgebra::Matrix3x2<f64>,
    /// Gain rows of the observed landmark (2×2).
    pub gain_landmark: Matrix2<f64>,
}

/// A first sighting placed as a new landmark.
#[derive(Debug, Clone, PartialEq)]
pub struct NewLandmark {
    /// Map ID.
    pub landmark_id: u32,
    /// Row of its x in the state.
    pub state_index: usize,
    /// Its position `g(x_r, z)`.
    pub position: [f64; 2],
    /// `G_r = ∂g/∂(x, y, θ)` (2×3).
    pub g_robot: Matrix2x3<f64>,
    /// `G_z = ∂g/∂(range, bearing)` (2×2).
    pub g_measurement: Matrix2<f64>,
    /// The measurement noise `R` it was placed with (2×2).
    pub r: Matrix2<f64>,
    /// The robot covariance `P_rr` it was placed from: the pose after the scan's
    /// correction (3×3).
    pub robot_covariance: Matrix3<f64>,
    /// The created `P_LL = G_r P_rr G_rᵀ + G_z R G_zᵀ`.
    pub covariance: Matrix2<f64>,
    /// The created cross-covariance with the robot, `P_Lr = G_r P_rr` (2×3); its
    /// cross-covariance with landmark `j` is `G_r P_rj`.
    pub cross_robot: Matrix2x3<f64>,
}

/// One detection of the scan.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionInspection {
    /// Index in the scan's observation list.
    pub index: usize,
    /// The measured `[range, bearing]`.
    pub measured: [f64; 2],
    /// The decision.
    pub outcome: ObservationOutcome,
    /// Set when the detection was fused.
    pub fused: Option<FusedDetection>,
    /// Set when it created a landmark.
    pub created: Option<NewLandmark>,
}

/// One scan update.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UpdateInspection {
    /// Robot pose before the update.
    pub prior_pose: [f64; 3],
    /// Every detection, in input order.
    pub detections: Vec<DetectionInspection>,
    /// NIS of the batch, when anything was fused.
    pub nis: Option<f64>,
    /// Its degrees of freedom.
    pub nis_dof: usize,
    /// Rows of the joint state the prior below covers: the robot (0, 1, 2), then each
    /// fused landmark's (x, y) in the order of the batch; all `S` and `K` entries above
    /// can be recomputed from these rows alone, as `H` is zero elsewhere.
    pub prior_rows: Vec<usize>,
    /// The mean at `prior_rows` before the update.
    pub prior_mean: DVector<f64>,
    /// The covariance over `prior_rows` before the update.
    pub prior_covariance: DMatrix<f64>,
}

/// What the batched correction hands back while inspecting: the joint `S`, the gain
/// rows asked for (`(state row, row of K over the batch's m columns)`), and the prior mean
/// and covariance over the touched rows (robot + observed landmarks).
#[derive(Debug, Clone, Default)]
pub(crate) struct CorrectionDetails {
    pub s: DMatrix<f64>,
    pub gain_rows: Vec<(usize, DVector<f64>)>,
    pub prior_rows: Vec<usize>,
    pub prior_mean: DVector<f64>,
    pub prior_covariance: DMatrix<f64>,
}

impl CorrectionDetails {
    pub(crate) fn gain(&self, row: usize, col: usize) -> f64 {
        self.gain_rows
            .iter()
            .find(|(r, _)| *r == row)
            .map_or(f64::NAN, |(_, k)| k[col])
    }
}

/// Inspection state between the calls of one update.
#[derive(Debug, Clone, Default)]
pub(crate) struct Inspector {
    /// The last update's inspection.
    pub last: Option<UpdateInspection>,
    /// Filled by the correction of the update in progress.
    pub correction: Option<CorrectionDetails>,
    /// Filled by first sightings of the update in progress.
    pub created: Vec<NewLandmark>,
}

impl EkfSlam {
    /// Records an [`UpdateInspection`] of every range/bearing scan update from now on
    /// (`true`) or stops (`false`).
    pub fn set_inspection(&mut self, on: bool) {
        self.inspector = on.then(|| Box::new(Inspector::default()));
    }

    /// The inspection of the last range/bearing scan update, taken out.
    pub fn take_inspection(&mut self) -> Option<UpdateInspection> {
        self.inspector.as_mut()?.last.take()
    }
}

impl EkfSlam {
    /// Assembles the update's inspection from what it computed: `blocks` are the fused
    /// rows (aligned with `fused`: `(observation index, landmark ID, rows fused)`), the correction
    /// details and new landmarks were filled on the way.
    pub(crate) fn record_inspection(
        &mut self,
        prior_pose: [f64; 3],
        observations: &[super::Observation],
        blocks: &[super::correction::RowBlock],
        fused: &[(usize, u32, Rows)],
        report: &super::ScanReport,
    ) {
        let Some(ins) = self.inspector.as_deref_mut() else {
            return;
        };
        let correction = ins.correction.take();
        let created = std::mem::take(&mut ins.created);
        // Without a correction the robot's rows are the whole prior that mattered (new
        // landmarks are placed from it, unchanged).
        let (prior_rows, prior_mean, prior_covariance) = match &correction {
            Some(c) => (
                c.prior_rows.clone(),
                c.prior_mean.clone(),
                c.prior_covariance.clone(),
            ),
            None => {
                let p = self.cov.gather_columns(&[0, 1, 2]);
                (
                    vec![0, 1, 2],
                    DVector::from_column_slice(&prior_pose),
                    DMatrix::from_fn(3, 3, |i, j| p[(i, j)]),
                )
            }
        };
        let correction = correction.unwrap_or_default();
        let mut detections: Vec<DetectionInspection> = report
            .outcomes
            .iter()
            .enumerate()
            .map(|(index, &outcome)| DetectionInspection {
                index,
                measured: observations
                    .get(index)
                    .map_or([f64::NAN; 2], |o| [o.range_m, o.bearing_rad]),
                outcome,
                fused: None,
                created: None,
            })
            .collect();
        let mut col = 0;
        for (&(i, landmark_id, rows), b) in fused.iter().zip(blocks) {
            let offset = self.slots[b.slot].offset;
            let idx = rows.indices();
            // Row `q` of the pairing is column `col + k` of the batch when idx[k] == q.
            let batch_col = |q: usize| idx.iter().position(|&r| r == q).map(|k| col + k);
            let s = Matrix2::from_fn(|r, q| match (batch_col(r), batch_col(q)) {
                (Some(a), Some(c)) => correction.s[(a, c)],
                _ => f64::NAN,
            });
            let row_of = |q: usize| idx.iter().position(|&r| r == q);
            let nu =
                nalgebra::Vector2::from_fn(|q, _| row_of(q).map_or(f64::NAN, |k| b.innovation[k]));
            let nis = {
                let k = idx.len();
                let sub = DMatrix::from_fn(k, k, |a, c| correction.s[(col + a, col + c)]);
                let v = DVector::from_fn(k, |a, _| b.innovation[a]);
                sub.try_inverse()
                    .map_or(f64::NAN, |si| (v.transpose() * si * &v)[(0, 0)])
            };
            let o = &observations[i];
            let pick =
                |m: &DMatrix<f64>, r: usize, q: usize| row_of(r).map_or(f64::NAN, |k| m[(k, q)]);
            let gain = |state_row: usize, q: usize| {
                batch_col(q).map_or(f64::NAN, |c| correction.gain(state_row, c))
            };
            detections[i].fused = Some(FusedDetection {
                landmark_id,
                rows: idx.to_vec(),
                state_index: offset,
                predicted: [
                    o.range_m - nu[0],
                    slam_math::angle::wrap_angle(o.bearing_rad - nu[1]),
                ],
                innovation: [nu[0], nu[1]],
                s,
                r: Matrix2::from_fn(|r, q| match (row_of(r), row_of(q)) {
                    (Some(a), Some(c)) => b.r[(a, c)],
                    _ => f64::NAN,
                }),
                nis,
                h_robot: Matrix2x3::from_fn(|r, q| pick(&b.h_robot, r, q)),
                h_landmark: Matrix2::from_fn(|r, q| pick(&b.h_landmark, r, q)),
                gain_robot: nalgebra::Matrix3x2::from_fn(gain),
                gain_landmark: Matrix2::from_fn(|r, q| gain(offset + r, q)),
            });
            col += idx.len();
        }
        for n in created {
            if let Some(d) = detections.iter_mut().find(|d| {
                matches!(d.outcome, ObservationOutcome::Initialized { landmark_id } if landmark_id == n.landmark_id)
            }) {
                d.created = Some(n);
            }
        }
        ins.last = Some(UpdateInspection {
            prior_pose,
            detections,
            nis: report.nis,
            nis_dof: report.nis_dof,
            prior_rows,
            prior_mean,
            prior_covariance,
        });
    }
}

#[cfg(test)]
mod tests;
