//! Prediction: the robot moves, the map stays.

use nalgebra::Vector2;

use super::{EkfSlam, FilterError};
use crate::config::JacobianPoint;
use crate::motion_model::{propagate, MotionInput};

impl EkfSlam {
    /// Prediction: `x_r ← f(x_r, u)`, `P_rr ← F P_rr Fᵀ + G Q Gᵀ`, `P_rm ← F P_rm`.
    /// Landmark rows are untouched and the cross block is deferred (see
    /// [`crate::covariance::JointCovariance`]), so a prediction costs O(1).
    pub fn predict(&mut self, input: &MotionInput) -> Result<(), FilterError> {
        input.validate().map_err(FilterError::InvalidInput)?;
        let noise = self.config.motion_noise_over(input.dt_s());
        let mut step = propagate(&self.pose_vec(), input, &noise);
        if self.config.jacobians == JacobianPoint::FirstEstimates {
            // Φ = [[1, 0, −(ŷ_{k+1|k} − ŷ_{k|k−1})], [0, 1, x̂_{k+1|k} − x̂_{k|k−1}], [0, 0, 1]]:
            // the standard F has the posterior x̂_{k|k} where FEJ keeps the prior x̂_{k|k−1}.
            step.f[(0, 2)] = -(step.pose[1] - self.prior_position.y);
            step.f[(1, 2)] = step.pose[0] - self.prior_position.x;
        }
        if !(step.pose.iter().all(|v| v.is_finite())
            && self.cov.robot_motion_is_finite(&step.f, &step.q_pose))
        {
            return Err(FilterError::Numerical(format!(
                "the motion {input:?} takes the pose or its covariance beyond floating point"
            )));
        }
        self.prior_position = Vector2::new(step.pose[0], step.pose[1]);
        self.cov.apply_robot_motion(&step.f, &step.q_pose);
        self.mean[0] = step.pose[0];
        self.mean[1] = step.pose[1];
        self.mean[2] = step.pose[2];
        Ok(())
    }
}
