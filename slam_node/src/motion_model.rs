//! Motion models for the robot part of the state, with their Jacobians.
//!
//! Two parametrisations of planar motion are supported:
//! - velocity commands `(v, ω)` held over `dt` (course / PythonRobotics model),
//! - odometry increments `(Δs, Δθ)` applied along the midpoint heading (lab model).

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector3};

use crate::angle::wrap_angle;

/// One motion measurement, in either parametrisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotionInput {
    /// Measured forward speed and turn rate over `dt_s`.
    Velocity {
        /// Forward speed (m/s).
        v_mps: f64,
        /// Turn rate (rad/s).
        omega_radps: f64,
        /// Integration period (s).
        dt_s: f64,
    },
    /// Measured forward travel and heading change over `dt_s`.
    Odometry {
        /// Distance travelled (m).
        ds_m: f64,
        /// Heading change (rad).
        dtheta_rad: f64,
        /// Period the increment covers (s); scales the per-second noise.
        dt_s: f64,
    },
}

impl MotionInput {
    /// Period the input covers.
    pub fn dt_s(&self) -> f64 {
        match *self {
            MotionInput::Velocity { dt_s, .. } | MotionInput::Odometry { dt_s, .. } => dt_s,
        }
    }

    /// Rejects non-finite values and a negative period.
    pub fn validate(&self) -> Result<(), String> {
        let (a, b, dt) = match *self {
            MotionInput::Velocity {
                v_mps,
                omega_radps,
                dt_s,
            } => (v_mps, omega_radps, dt_s),
            MotionInput::Odometry {
                ds_m,
                dtheta_rad,
                dt_s,
            } => (ds_m, dtheta_rad, dt_s),
        };
        if !(a.is_finite() && b.is_finite() && dt.is_finite()) {
            return Err(format!("motion input has a non-finite value: {self:?}"));
        }
        if dt < 0.0 {
            return Err(format!("motion input has a negative period dt_s = {dt}"));
        }
        Ok(())
    }
}

/// Standard deviations of the motion noise, per second of motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionNoise {
    /// Forward speed noise σ_v (m/s).
    pub v_mps: f64,
    /// Turn rate noise σ_ω (rad/s).
    pub omega_radps: f64,
}

/// The result of propagating the robot pose: new mean, `F = ∂f/∂x_r` and the noise
/// covariance already mapped into pose space, `G Q Gᵀ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionStep {
    /// Predicted pose `[x, y, θ]`, θ wrapped.
    pub pose: Vector3<f64>,
    /// Jacobian of the motion with respect to the pose.
    pub f: Matrix3<f64>,
    /// Process noise in pose space.
    pub q_pose: Matrix3<f64>,
}

/// Propagates `pose` through `input`, returning the mean and the linearisation.
pub fn propagate(pose: &Vector3<f64>, input: &MotionInput, noise: &MotionNoise) -> MotionStep {
    let theta = pose[2];
    match *input {
        MotionInput::Velocity {
            v_mps: v,
            omega_radps: w,
            dt_s: dt,
        } => {
            // f = [x + v dt cosθ, y + v dt sinθ, θ + ω dt]
            let (s, c) = theta.sin_cos();
            let new = Vector3::new(
                pose[0] + v * dt * c,
                pose[1] + v * dt * s,
                wrap_angle(theta + w * dt),
            );
            // F = ∂f/∂(x, y, θ)
            let f = Matrix3::new(1.0, 0.0, -v * dt * s, 0.0, 1.0, v * dt * c, 0.0, 0.0, 1.0);
            // G = ∂f/∂(v, ω),  Q = diag(σv², σω²)
            let g = Matrix3x2::new(dt * c, 0.0, dt * s, 0.0, 0.0, dt);
            let q = Matrix2::new(noise.v_mps.powi(2), 0.0, 0.0, noise.omega_radps.powi(2));
            MotionStep {
                pose: new,
                f,
                q_pose: g * q * g.transpose(),
            }
        }
        MotionInput::Odometry {
            ds_m: ds,
            dtheta_rad: dth,
            dt_s: dt,
        } => {
            // f = [x + Δs cos(θ + Δθ/2), y + Δs sin(θ + Δθ/2), θ + Δθ]
            let mid = theta + 0.5 * dth;
            let (s, c) = mid.sin_cos();
            let new = Vector3::new(pose[0] + ds * c, pose[1] + ds * s, wrap_angle(theta + dth));
            let f = Matrix3::new(1.0, 0.0, -ds * s, 0.0, 1.0, ds * c, 0.0, 0.0, 1.0);
            // G = ∂f/∂(Δs, Δθ); the increments' noise is the per-second noise times dt:
            // σ_Δs = σv·dt, σ_Δθ = σω·dt.
            let g = Matrix3x2::new(c, -0.5 * ds * s, s, 0.5 * ds * c, 0.0, 1.0);
            let q = Matrix2::new(
                (noise.v_mps * dt).powi(2),
                0.0,
                0.0,
                (noise.omega_radps * dt).powi(2),
            );
            MotionStep {
                pose: new,
                f,
                q_pose: g * q * g.transpose(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric_f(pose: Vector3<f64>, input: MotionInput) -> Matrix3<f64> {
        let noise = MotionNoise {
            v_mps: 0.0,
            omega_radps: 0.0,
        };
        let h = 1e-6;
        let mut j = Matrix3::zeros();
        for k in 0..3 {
            let mut p = pose;
            let mut m = pose;
            p[k] += h;
            m[k] -= h;
            let d = propagate(&p, &input, &noise).pose - propagate(&m, &input, &noise).pose;
            let mut col = d / (2.0 * h);
            col[2] = wrap_angle(d[2]) / (2.0 * h);
            j.set_column(k, &col);
        }
        j
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let inputs = [
            MotionInput::Velocity {
                v_mps: 1.3,
                omega_radps: 0.4,
                dt_s: 0.1,
            },
            MotionInput::Odometry {
                ds_m: 0.7,
                dtheta_rad: -0.3,
                dt_s: 0.25,
            },
        ];
        for theta in [-3.1, -1.0, 0.0, 0.7, 3.1] {
            let pose = Vector3::new(1.0, -2.0, theta);
            for input in inputs {
                let noise = MotionNoise {
                    v_mps: 0.1,
                    omega_radps: 0.05,
                };
                let step = propagate(&pose, &input, &noise);
                let num = numeric_f(pose, input);
                assert!((step.f - num).abs().max() < 1e-7, "{input:?} θ={theta}");
            }
        }
    }

    #[test]
    fn input_jacobian_matches_finite_differences() {
        // G is checked through q_pose: with σ = 1 on one input and 0 on the other,
        // q_pose = g_k g_kᵀ for that input's column g_k.
        let pose = Vector3::new(0.5, 0.2, 0.9);
        let h = 1e-6;
        let cases = [(1.0, 0.0), (0.0, 1.0)];
        for (k, (sv, sw)) in cases.into_iter().enumerate() {
            let noise = MotionNoise {
                v_mps: sv,
                omega_radps: sw,
            };
            let dt = 0.3;
            let (v, w) = (0.8, 0.6);
            let mk = |dv: f64, dw: f64| MotionInput::Velocity {
                v_mps: v + dv,
                omega_radps: w + dw,
                dt_s: dt,
            };
            let zero = MotionNoise {
                v_mps: 0.0,
                omega_radps: 0.0,
            };
            let (dv, dw) = if k == 0 { (h, 0.0) } else { (0.0, h) };
            let g = (propagate(&pose, &mk(dv, dw), &zero).pose
                - propagate(&pose, &mk(-dv, -dw), &zero).pose)
                / (2.0 * h);
            let q = propagate(&pose, &mk(0.0, 0.0), &noise).q_pose;
            assert!((q - g * g.transpose()).abs().max() < 1e-8);

            // Odometry: σ per second times dt is the σ of the increment.
            let od = |a: f64, b: f64| MotionInput::Odometry {
                ds_m: 0.5 + a,
                dtheta_rad: 0.2 + b,
                dt_s: dt,
            };
            let (da, db) = if k == 0 { (h, 0.0) } else { (0.0, h) };
            let g = (propagate(&pose, &od(da, db), &zero).pose
                - propagate(&pose, &od(-da, -db), &zero).pose)
                / (2.0 * h)
                * dt;
            let q = propagate(&pose, &od(0.0, 0.0), &noise).q_pose;
            assert!((q - g * g.transpose()).abs().max() < 1e-8);
        }
    }

    #[test]
    fn rejects_non_finite_input() {
        let bad = MotionInput::Velocity {
            v_mps: f64::NAN,
            omega_radps: 0.0,
            dt_s: 0.1,
        };
        assert!(bad.validate().is_err());
        let neg = MotionInput::Odometry {
            ds_m: 0.1,
            dtheta_rad: 0.0,
            dt_s: -1.0,
        };
        assert!(neg.validate().is_err());
    }
}
