//! The one batched Kalman correction every scan update ends in (range/bearing and
//! bearing-only alike): sparse `H`, Cholesky of `S`, Joseph form.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use super::{EkfSlam, FilterError};
use crate::covariance::variance_resolved;
use crate::dense;
use slam_math::angle::wrap_angle;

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

/// Floating-point operations of one correction of `m` rows from point landmarks (five
/// non-zero entries in each row of `H`: three robot, two landmark) in a state of dimension
/// `n`, counting the work the algebra of the batched correction (this module) needs:
/// ```text
/// B = P Hᵀ            2·5·n·m      S = H B_c + R     2·5·m²      S = L Lᵀ     m³/3
/// Vᵀ = L⁻¹ Bᵀ         n·m²         Dᵀ = L V'ᵀ − Bᵀ   n·m²        Eᵀ = L⁻¹ Dᵀ  n·m²
/// P −= V Vᵀ (upper triangle, diagonal included)       n(n+1)·m
/// ```
/// `E Eᵀ`, applied only when the gain error reaches `P`'s rounding level, is left out, as
/// are the dense reference kernel's products with the zeros of `H`. The achieved rate of
/// both kernels is quoted against this count.
pub fn correction_flops(n: usize, m: usize) -> f64 {
    let (n, m) = (n as f64, m as f64);
    10.0 * n * m + 10.0 * m * m + m * m * m / 3.0 + 3.0 * n * m * m + n * (n + 1.0) * m
}

impl EkfSlam {
    /// One batched EKF correction with a sparse `H`. Returns the NIS of the batch.
    #[cfg(test)]
    pub(crate) fn joint_update(&mut self, blocks: &[RowBlock]) -> Result<f64, FilterError> {
        self.joint_correction(blocks).map(|(nis, _)| nis)
    }

    /// The batched correction (see above), returning the NIS `νᵀ S⁻¹ ν` and `ln det S` of the batch
    /// (`ln det S = 2 Σ ln L_ii` from the Cholesky factor), the two terms of the
    /// innovation's Gaussian log-likelihood `−½ (νᵀ S⁻¹ ν + ln det S + m ln 2π)`.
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
    pub(crate) fn joint_correction(
        &mut self,
        blocks: &[RowBlock],
    ) -> Result<(f64, f64), FilterError> {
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
        let kernel = self.config.dense_kernel();
        let p_cols = self.cov.gather_columns(&cols); // n × |c|
        let b = dense::times_h_transpose(&kernel, &p_cols, &h_c); // n × m
        let b_c = DMatrix::from_fn(cols.len(), m, |i, j| b[(cols[i], j)]);
        let mut s = dense::h_times(&kernel, &h_c, &b_c) + &r;
        s = (&s + s.transpose()) * 0.5;
        let s_inspected = self.inspector.is_some().then(|| s.clone());
        let l = dense::cholesky_lower(&kernel, s).ok_or_else(|| {
            FilterError::Numerical("innovation covariance S is not positive definite".into())
        })?;
        let b_t = b.transpose();
        let v_t = dense::solve_lower(&kernel, &l, &b_t)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?; // m × n
        let w = l
            .solve_lower_triangular(&nu)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?; // L⁻¹ ν
        let nis = w.norm_squared();
        let log_det_s = 2.0 * l.diagonal().iter().map(|d| d.ln()).sum::<f64>();
        // A fixed map (Schmidt–Kalman consider states): the gain applied is K' = K with
        // every row but the robot's zeroed, V' = K' L. The Joseph identity below holds for
        // any gain: P ← P − V Vᵀ + E Eᵀ with E = (K' S − B) L⁻ᵀ = V' − V, which is −V on the
        // landmark rows and 0 on the robot's. The landmark block gets −V_L V_Lᵀ + V_L V_Lᵀ
        // (unchanged up to rounding), the robot–landmark block the consider update.
        let robot_only_gain;
        let v_gain = if self.map_fixed {
            let mut v = v_t.clone();
            v.columns_mut(3, v.ncols() - 3).fill(0.0);
            robot_only_gain = v;
            &robot_only_gain
        } else {
            &v_t
        };
        let dx = v_gain.tr_mul(&w); // K ν = V L⁻¹ ν
        if !(dx.iter().all(|v| v.is_finite())
            && nis.is_finite()
            && v_t.iter().all(|v| v.is_finite()))
        {
            return Err(FilterError::Numerical("non-finite gain".into()));
        }
        let prior_mean = s_inspected
            .is_some()
            .then(|| DVector::from_fn(cols.len(), |i, _| self.mean[cols[i]]));
        if let (Some(ins), Some(s), Some(prior_mean)) =
            (self.inspector.as_deref_mut(), s_inspected, prior_mean)
        {
            // K[r, :]ᵀ = L⁻ᵀ V[r, :]ᵀ for the robot rows and the observed landmarks' rows.
            let lt = l.transpose();
            let mut gain_rows = Vec::new();
            for &row in &cols {
                let k = lt.solve_upper_triangular(&v_gain.column(row).into_owned());
                gain_rows.push((row, k.unwrap_or_else(|| DVector::from_element(m, f64::NAN))));
            }
            ins.correction = Some(super::inspect::CorrectionDetails {
                s,
                gain_rows,
                prior_mean,
                prior_covariance: DMatrix::from_fn(cols.len(), cols.len(), |i, j| {
                    p_cols[(cols[i], j)]
                }),
                prior_rows: cols.clone(),
            });
        }
        // Gain error of the applied K: Dᵀ = L V'ᵀ − Bᵀ, Eᵀ = L⁻¹ Dᵀ.
        let d_t = dense::lower_product_minus(&kernel, &l, v_gain, &b_t);
        let e_t = dense::solve_lower(&kernel, &l, &d_t)
            .ok_or_else(|| FilterError::Numerical("singular Cholesky factor".into()))?;
        // A finite gain can still overflow P − V Vᵀ + E Eᵀ or the mean (a detection with
        // a finite but enormous mount offset): refused before anything is written, so ∞
        // never enters the state.
        let fits = |t: &DMatrix<f64>| {
            let a = t.amax();
            (a * a * m as f64).is_finite()
        };
        if !(fits(&v_t)
            && fits(&e_t)
            && self
                .mean
                .iter()
                .zip(dx.iter())
                .all(|(x, d)| (x + d).is_finite()))
        {
            return Err(FilterError::Numerical(
                "the correction overflows the state or its covariance".into(),
            ));
        }
        if let Some(i) = self.variance_lost_to_rounding(&v_t, &e_t) {
            return Err(FilterError::Numerical(format!(
                "the correction would leave the variance of state {i} ({:e}) below its \
                 rounding error",
                self.cov.get(i, i)
            )));
        }
        let v = v_t.transpose();
        self.cov.add_symmetric_product(&(-&v), &v_t, &kernel);
        let rounding = f64::EPSILON * self.cov.max_diagonal();
        if self.map_fixed || e_t.norm_squared() > rounding {
            self.cov
                .add_symmetric_product(&e_t.transpose(), &e_t, &kernel);
        }
        for (x, d) in self.mean.iter_mut().zip(dx.iter()) {
            *x += d;
        }
        self.mean[2] = wrap_angle(self.mean[2]);
        Ok((nis, log_det_s))
    }

    /// The first state whose posterior variance `P_ii − ‖V_i‖² + ‖E_i‖²` (`V_i`, `E_i` the
    /// columns of `Vᵀ`, `Eᵀ`) is not [`variance_resolved`]: a measurement many orders of
    /// magnitude more confident than a huge prior (σ of 1e-6 against a variance of 1e20,
    /// after hostile input). Refusing the correction keeps every variance non-negative.
    /// `E Eᵀ` is counted only where it is always applied (a fixed map); elsewhere it is
    /// rounding-sized and only adds.
    fn variance_lost_to_rounding(&self, v_t: &DMatrix<f64>, e_t: &DMatrix<f64>) -> Option<usize> {
        let m = v_t.nrows();
        (0..v_t.ncols()).find(|&i| {
            let prior = self.cov.get(i, i);
            let removed = v_t.column(i).norm_squared();
            let restored = if self.map_fixed {
                e_t.column(i).norm_squared()
            } else {
                0.0
            };
            !variance_resolved(prior - removed + restored, prior + removed + restored, m)
        })
    }
}
