//! The geometric series of range hypotheses along a bearing ray (Solà et al. 2005, §III).
//!
//! The unknown range `s ∈ [s_min, s_max]` of a landmark seen once is covered by Gaussians
//! whose σ grows with the mean (constant relative uncertainty `α`, so every hypothesis has
//! about the same linearisation quality in the bearing observation):
//!
//! ```text
//! s₁ = s_min / (1 − α)                       (so that s₁ − σ₁ = s_min)
//! s_j = β^(j−1) · s₁,    σ_j = α · s_j
//! N_g = 1 + ⌈ log_β( (1 − α)/(1 + α) · s_max/s_min ) ⌉   (the smallest N with s_N + σ_N ≥ s_max)
//! ```
//!
//! The last line follows from `s_N (1 + α) ≥ s_max ⇔ β^(N−1) ≥ (1 − α)/(1 + α) · s_max/s_min`.

use super::params::validate_series;
use super::BearingOnlyError;

/// One range hypothesis: the mean `s_j` and σ `σ_j` of the "range measurement" it stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeHypothesis {
    /// Mean range `s_j` (m).
    pub range_m: f64,
    /// σ of the range, `σ_j = α s_j` (m).
    pub sigma_m: f64,
}

/// Relative slack on `log_β(…)` before taking the ceiling, so that a ratio that is an exact
/// power of β up to rounding does not add a hypothesis.
const CEIL_SLACK: f64 = 1e-9;

/// Number of hypotheses `N_g` of the series covering `[s_min, s_max]`.
pub fn hypothesis_count(
    s_min_m: f64,
    s_max_m: f64,
    alpha: f64,
    beta: f64,
) -> Result<usize, BearingOnlyError> {
    validate_series(s_min_m, s_max_m, alpha, beta)?;
    // log_β(x) = ln x / ln β
    let x = (1.0 - alpha) / (1.0 + alpha) * s_max_m / s_min_m;
    let l = x.ln() / beta.ln();
    let extra = (l - CEIL_SLACK).ceil().max(0.0);
    if extra > 10_000.0 {
        return Err(BearingOnlyError::InvalidParameter {
            key: "beta".into(),
            reason: format!(
                "β = {beta} is so close to 1 that the series needs more than 10 000 hypotheses"
            ),
        });
    }
    Ok(1 + extra as usize)
}

/// The series `(s_j, σ_j)`, j = 1…N_g, nearest first.
pub fn geometric_series(
    s_min_m: f64,
    s_max_m: f64,
    alpha: f64,
    beta: f64,
) -> Result<Vec<RangeHypothesis>, BearingOnlyError> {
    let n = hypothesis_count(s_min_m, s_max_m, alpha, beta)?;
    let s1 = s_min_m / (1.0 - alpha);
    Ok((0..n)
        .map(|j| {
            let s = s1 * beta.powi(j as i32);
            RangeHypothesis {
                range_m: s,
                sigma_m: alpha * s,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_of_the_issue() {
        assert_eq!(hypothesis_count(0.5, 5.0, 0.3, 3.0).unwrap(), 3);
        assert_eq!(hypothesis_count(1.0, 100.0, 0.3, 3.0).unwrap(), 5);
        assert_eq!(hypothesis_count(1.0, 10.0, 0.3, 3.0).unwrap(), 3);
        // A range interval covered by one Gaussian: s_max ≤ s_min (1 + α)/(1 − α).
        assert_eq!(hypothesis_count(1.0, 1.5, 0.3, 3.0).unwrap(), 1);
    }

    #[test]
    fn ranges_and_sigmas() {
        let h = geometric_series(0.5, 5.0, 0.3, 3.0).unwrap();
        let s1 = 0.5 / 0.7;
        let expect = [s1, 3.0 * s1, 9.0 * s1];
        assert_eq!(h.len(), 3);
        for (hj, e) in h.iter().zip(expect) {
            assert!((hj.range_m - e).abs() < 1e-12);
            assert!((hj.sigma_m - 0.3 * e).abs() < 1e-12);
        }
        // s₁ − σ₁ = s_min and s_N + σ_N ≥ s_max, while s_{N−1} + σ_{N−1} < s_max.
        assert!((h[0].range_m - h[0].sigma_m - 0.5).abs() < 1e-12);
        assert!(h[2].range_m + h[2].sigma_m >= 5.0);
        assert!(h[1].range_m + h[1].sigma_m < 5.0);

        let h = geometric_series(1.0, 100.0, 0.3, 3.0).unwrap();
        assert_eq!(h.len(), 5);
        assert!((h[4].range_m - 81.0 / 0.7).abs() < 1e-9);
        assert!((h[4].sigma_m - 0.3 * 81.0 / 0.7).abs() < 1e-9);
    }

    #[test]
    fn exact_power_does_not_add_a_hypothesis() {
        // (1−α)/(1+α)·s_max/s_min = 9 = β² exactly → N_g = 3.
        let (a, b) = (0.3, 3.0);
        let s_max = 9.0 * (1.0 + a) / (1.0 - a);
        assert_eq!(hypothesis_count(1.0, s_max, a, b).unwrap(), 3);
        let h = geometric_series(1.0, s_max, a, b).unwrap();
        assert!((h[2].range_m * (1.0 + a) - s_max).abs() < 1e-9);
    }

    #[test]
    fn no_series_is_an_error_naming_the_parameter() {
        for (args, key) in [
            ((5.0, 5.0, 0.3, 3.0), "s_min_m"),
            ((6.0, 5.0, 0.3, 3.0), "s_min_m"),
            ((-1.0, 5.0, 0.3, 3.0), "s_min_m"),
            ((0.5, 5.0, 0.0, 3.0), "alpha"),
            ((0.5, 5.0, 1.2, 3.0), "alpha"),
            ((0.5, 5.0, 0.3, 1.0), "beta"),
            ((0.5, 5.0, 0.3, f64::NAN), "beta"),
            ((0.5, 5.0, 0.3, 1.0 + 1e-9), "beta"),
        ] {
            let e = geometric_series(args.0, args.1, args.2, args.3).unwrap_err();
            assert!(e.to_string().contains(key), "{args:?}: {e}");
        }
    }
}
