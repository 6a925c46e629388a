//! Angle helpers.
//!
//! `sim_node` must not depend on `slam_node`, so it carries its own copy of the wrapping
//! convention used across the workspace: angles are radians wrapped to (−π, π].

use std::f64::consts::{PI, TAU};

/// Wraps an angle in radians to the half-open interval (−π, π].
///
/// `wrap(a) = a − 2π·k` with the integer `k` chosen so that the result lies in (−π, π];
/// in particular `wrap(π) = π` and `wrap(−π) = π`. Values already inside the interval are
/// returned unchanged (bit for bit). Non-finite input gives NaN.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    if angle_rad > -PI && angle_rad <= PI {
        return angle_rad;
    }
    if !angle_rad.is_finite() {
        return f64::NAN;
    }
    // r ∈ [0, 2π); map (π, 2π) to (−π, 0).
    let r = angle_rad.rem_euclid(TAU);
    if r > PI {
        r - TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        assert_eq!(wrap_angle(0.0), 0.0);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert!((wrap_angle(-PI - 0.1) - (PI - 0.1)).abs() < 1e-12);
        assert!((wrap_angle(TAU + 0.25) - 0.25).abs() < 1e-12);
        for i in -1000..1000 {
            let a = i as f64 * 0.0123;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
        assert!(wrap_angle(f64::INFINITY).is_nan());
        assert!(wrap_angle(f64::NAN).is_nan());
    }
}
