//! The motion input of an interval between two odometry messages, from their twist or
//! from the difference of their poses (the table in the parent module).

use super::{OdometrySource, QueueConfig};
use crate::config::MotionModelKind;
use crate::motion_model::MotionInput;
use crate::node::convert::{motion_input_from_twist, OdometrySample};

#[cfg(test)]
mod tests;

/// Seconds between two nanosecond stamps, as the offline runner computes dt.
pub fn dt_between(from_ns: i64, to_ns: i64) -> f64 {
    (to_ns - from_ns) as f64 / 1e9
}

/// `(Δs, Δθ)` from pose `p0` to pose `p1` (the inverse of the odometry model's mean).
pub use slam_math::motion::odometry_increments as pose_delta;

/// The motion over `[a, b]` inside the interval from odometry `o` to odometry `s`, as
/// `config` says to compute it (the table in the parent module).
pub(super) fn interval_motion(
    config: &QueueConfig,
    o: &OdometrySample,
    s: &OdometrySample,
    a: i64,
    b: i64,
) -> MotionInput {
    let dt = dt_between(a, b);
    match config.source {
        OdometrySource::Twist => motion_input_from_twist(s.v_mps, s.omega_radps, dt, config.model),
        OdometrySource::PoseDelta | OdometrySource::Tf => {
            let (ds, dtheta) = pose_delta(o.pose, s.pose);
            match config.model {
                MotionModelKind::Velocity => {
                    let total = dt_between(o.stamp_ns, s.stamp_ns);
                    MotionInput::Velocity {
                        v_mps: ds / total,
                        omega_radps: dtheta / total,
                        dt_s: dt,
                    }
                }
                MotionModelKind::Odometry => {
                    let whole = a == o.stamp_ns && b == s.stamp_ns;
                    let f = if whole {
                        1.0
                    } else {
                        (b - a) as f64 / (s.stamp_ns - o.stamp_ns) as f64
                    };
                    MotionInput::Odometry {
                        ds_m: ds * f,
                        dtheta_rad: dtheta * f,
                        dt_s: dt,
                    }
                }
            }
        }
    }
}
