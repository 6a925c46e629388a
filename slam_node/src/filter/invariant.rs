//! The right-invariant EKF for SLAM (`jacobians: invariant`; Barrau & Bonnabel 2015, "An
//! EKF-SLAM algorithm with consistency properties").
//!
//! The state `χ = (θ, x, p₁ … pₙ)` is an element of the group SE₂₊ₙ(2): one rotation `R(θ)`
//! shared by the robot position `x` and every landmark `pᵢ`. The error is right-invariant,
//! `χ = exp(ξ) χ̂`, with `ξ = (ξ_θ, ξ_x, ξ_p₁ … ξ_pₙ)`:
//!
//! ```text
//! θ = θ̂ + ξ_θ,   x = R(ξ_θ) x̂ + V(ξ_θ) ξ_x,   pᵢ = R(ξ_θ) p̂ᵢ + V(ξ_θ) ξ_pᵢ
//! ```
//!
//! (`V` the SO(2) left Jacobian, see [`slam_math::se2::exp`]). To first order the standard
//! (additive) error `δ = χ − χ̂` is `δ = T(χ̂) ξ` with
//!
//! ```text
//! T(χ̂) = I + c(χ̂) e_θᵀ,   c(χ̂) = [J x̂; 0; J p̂₁; …; J p̂ₙ],   J = [0 −1; 1 0],
//! T⁻¹ = I − c e_θᵀ        (e_θᵀ c = 0)
//! ```
//!
//! The filter keeps `P` in standard coordinates, `P = T P_ξ Tᵀ`, so the rest of the filter
//! (association, gates, landmark placement, reports) reads it unchanged:
//!
//! * **Prediction.** A motion is a right multiplication `χ ← χ U(u)` that leaves the map
//!   alone, so the invariant error propagates with `F_ξ = I` plus noise. In standard
//!   coordinates that is `T(χ̂ₖ₊₁) T(χ̂ₖ)⁻¹ = I + J (x̂ₖ₊₁ − x̂ₖ) e_θᵀ` on the robot rows: the
//!   exact Jacobian of both motion steps of [`slam_math::motion`] (`F[0..2, 2]` is
//!   `J (x̂ₖ₊₁ − x̂ₖ)`). The noise `Ad_χ̂ w` maps back to the robot block only. Prediction
//!   is therefore the standard one.
//! * **Update.** `H_ξ = H T`, so `S = H_ξ P_ξ H_ξᵀ + R = H P Hᵀ + R`, `K_ξ = T⁻¹ K`, and the
//!   posterior about `χ̂` is the standard Joseph form. The mean is then retracted on the
//!   group: `ξ̂ = T(χ̂)⁻¹ δ̂` with `δ̂ = K ν`, and `χ̂⁺ = exp(ξ̂) χ̂` ([`EkfSlam::retract_invariant`]).
//! * **Reset.** As in the paper, the posterior covariance of `ξ` is taken as that of the
//!   error about `χ̂⁺` (the Baker–Campbell–Hausdorff term, second order in `ξ̂`, is
//!   dropped). In standard coordinates about `χ̂⁺` that is `P⁺ = M P Mᵀ` with
//!
//!   ```text
//!   M = T(χ̂⁺) T(χ̂)⁻¹ = I + u e_θᵀ,   u = c(χ̂⁺) − c(χ̂) = [J (x⁺ − x̂); 0; J (p⁺ᵢ − p̂ᵢ)]
//!   M P Mᵀ = P + u bᵀ + b uᵀ + P_θθ u uᵀ,   b = P e_θ
//!   ```
//!
//!   a rank-2 symmetric update, O(n²).
//! * **Landmark placement.** A first sighting `p = x + R(θ) m(z)` has the Jacobian `G_r`
//!   with `G_r [J x̂; 1] = J p̂` and `G_r [I₂; 0] = I₂`, so the standard augmentation maps
//!   the three directions that no measurement can see (global translation, and rotation
//!   about the origin, `N(χ̂) = T(χ̂) N_ξ` with the constant `N_ξ`) onto those of the
//!   augmented state: placement needs no change either.
//!
//! Why it is consistent: `h` is invariant to a rigid motion of the whole world, so
//! `H(χ̂) N(χ̂) = 0` at every estimate, i.e. `H_ξ N_ξ = 0` with `N_ξ` constant, while
//! prediction (`F_ξ = I`) and the reset keep `N_ξ` fixed. The information along the three
//! directions never grows. The standard EKF moves the estimate without the reset `M`, so the
//! next linearisation point's `N(χ̂⁺)` differs from the direction its `P` was left
//! uninformed along: spurious heading information.

use slam_math::angle::wrap_angle;
use slam_math::se2;

use nalgebra::{DMatrix, DVector};

use super::EkfSlam;
use crate::covariance::variance_resolved;

impl EkfSlam {
    /// Replaces the additive correction `x̂ + δ̂` just applied to the mean by the group
    /// retraction `exp(T(χ̂)⁻¹ δ̂) χ̂` and transports `P` with `M = T(χ̂⁺) T(χ̂)⁻¹`.
    /// `prior` is the mean before the correction. Only point landmarks are in the group
    /// (the range/bearing filter has no other features).
    pub(crate) fn retract_invariant(&mut self, prior: &[f64]) {
        let n = self.mean.len();
        debug_assert_eq!(prior.len(), n, "the correction does not resize the state");
        let phi = wrap_angle(self.mean[2] - prior[2]);
        // ξ for one position block: ξ_q = δ_q − δ_θ J q̂, with J q̂ = [−q̂y, q̂x].
        let retract = |q: [f64; 2], d: [f64; 2]| {
            let xi = [d[0] + phi * q[1], d[1] - phi * q[0], phi];
            se2::transform_point(se2::exp(xi), q)
        };
        let mut offsets = vec![0];
        offsets.extend(
            self.slots
                .iter()
                .filter(|s| s.kind.is_point())
                .map(|s| s.offset),
        );
        let mut u = DVector::zeros(n);
        let mut moved = Vec::with_capacity(offsets.len());
        for &o in &offsets {
            let q = [prior[o], prior[o + 1]];
            let d = [self.mean[o] - q[0], self.mean[o + 1] - q[1]];
            let next = retract(q, d);
            // u = J (q⁺ − q̂)
            u[o] = -(next[1] - q[1]);
            u[o + 1] = next[0] - q[0];
            moved.push((o, next));
        }
        // Far from the origin (a pose of 1e12 m after hostile input) the retraction or the
        // transport below can overflow: then the additive correction already applied
        // stands, rather than ∞ entering the state.
        let finite = |v: &f64| v.is_finite();
        if !(u.iter().all(finite) && moved.iter().all(|(_, q)| q.iter().all(finite))) {
            return;
        }
        if phi == 0.0 {
            self.write_moved(&moved);
            return; // M = I: no rotation, no transport (and the retraction was additive)
        }
        // M P Mᵀ − P = [u, b] [[P_θθ, 1], [1, 0]] [u, b]ᵀ
        let b = self.cov.gather_columns(&[2]); // P e_θ
        let p_tt = self.cov.get(2, 2);
        let a = DMatrix::from_fn(n, 2, |i, c| if c == 0 { u[i] } else { b[(i, 0)] });
        let c_t = DMatrix::from_fn(2, n, |r, j| {
            if r == 0 {
                p_tt * u[j] + b[(j, 0)]
            } else {
                u[j]
            }
        });
        let (amax, cmax) = (a.amax(), c_t.amax());
        if !(amax * cmax * 2.0).is_finite() || !c_t.iter().all(finite) {
            return;
        }
        // The transported variances P_ii + P_θθ u_i² + 2 u_i b_i, left to rounding far from
        // the origin: the additive correction stands then too.
        let resolved = (0..n).all(|i| {
            let (p_ii, ui, bi) = (self.cov.get(i, i), u[i], b[(i, 0)]);
            variance_resolved(
                p_ii + p_tt * ui * ui + 2.0 * ui * bi,
                p_ii + p_tt * ui * ui + 2.0 * (ui * bi).abs(),
                3,
            )
        });
        if !resolved {
            return;
        }
        self.write_moved(&moved);
        self.cov
            .add_symmetric_product(&a, &c_t, &self.config.dense_kernel());
    }

    fn write_moved(&mut self, moved: &[(usize, [f64; 2])]) {
        for &(o, [x, y]) in moved {
            self.mean[o] = x;
            self.mean[o + 1] = y;
        }
    }
}

#[cfg(test)]
mod tests;
