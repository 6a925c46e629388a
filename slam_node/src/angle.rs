//! Angle helpers. Every difference of two angles goes through [`wrap_angle`].

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (−π, π].
///
/// `rem_euclid` keeps the result exact for angles already in range, which matters because
/// the filter wraps the heading after every step and must not drift it.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    if angle_rad > -PI && angle_rad <= PI {
        return angle_rad;
    }
    let a = (angle_rad + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps +π to −π; the convention here is (−π, π].
    if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Smallest signed difference `a − b`, wrapped to (−π, π].
pub fn angle_diff(a_rad: f64, b_rad: f64) -> f64 {
    wrap_angle(a_rad - b_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.5), 0.5);
        assert!((wrap_angle(TAU + 0.25) - 0.25).abs() < 1e-12);
        assert!((wrap_angle(-TAU - 0.25) + 0.25).abs() < 1e-12);
        for k in -50..50 {
            let a = k as f64 * 0.37;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
    }

    #[test]
    fn difference_across_the_cut() {
        let d = angle_diff(179f64.to_radians(), (-179f64).to_radians());
        assert!((d - (-2f64).to_radians()).abs() < 1e-12);
        let d = angle_diff((-179f64).to_radians(), 179f64.to_radians());
        assert!((d - 2f64.to_radians()).abs() < 1e-12);
    }
}
