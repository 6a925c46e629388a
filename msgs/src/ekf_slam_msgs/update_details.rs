//! [`UpdateDetails`]: what one scan update computed, detection by detection.

use serde::{Deserialize, Serialize};

use crate::{ros_message::ros_message, std_msgs::Header};

/// `ekf_slam_msgs/msg/UpdateDetails`: per detection of one applied detections message its
/// decision, the predicted measurement, innovation, `S`, `R`, NIS, the `H` blocks and gain
/// rows, and for a new landmark the inverse-observation Jacobians and the covariance
/// blocks it created; plus the prior over the state rows the update touched, from which
/// all of it can be recomputed. Layout: `msgs/msg/UpdateDetails.msg`; every
/// per-detection array has [`UpdateDetails::PER_DETECTION`] entries per detection.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UpdateDetails {
    /// Stamp of the detections message; frame `map`.
    pub header: Header,
    /// The filter's linearisation (`standard`, `first_estimates`, `invariant`, with
    /// `+iterated N`): with `invariant` the posterior is the Joseph form retracted on the
    /// group and transported.
    pub jacobians: String,
    /// Robot `[x, y, θ]` before the update.
    pub prior_pose: [f64; 3],
    /// Degrees of freedom of the fused batch; 0 when nothing was fused.
    pub nis_dof: u32,
    /// NIS of the fused batch (0 when `nis_dof` is 0).
    pub nis: f64,
    /// Rows of the joint state the prior covers: robot, then each fused landmark's x, y.
    pub prior_state_rows: Vec<i32>,
    /// The prior mean at those rows.
    pub prior_mean: Vec<f64>,
    /// The prior covariance over those rows (row-major, n × n).
    pub prior_covariance: Vec<f64>,
    /// `[1]` outcome constant.
    pub outcomes: Vec<u8>,
    /// `[1]` map ID; −1 when rejected.
    pub landmark_ids: Vec<i32>,
    /// `[1]` empty unless rejected, else the reason.
    pub reject_reasons: Vec<String>,
    /// `[2]` measured range, bearing.
    pub measured: Vec<f64>,
    /// `[1]` row of the landmark's x in the joint state; −1 unless updated or initialized.
    pub state_indices: Vec<i32>,
    /// `[1]` [`UpdateDetails::ROW_RANGE`] | [`UpdateDetails::ROW_BEARING`] when updated.
    pub fused_rows: Vec<u8>,
    /// `[2]` predicted range, bearing.
    pub predicted: Vec<f64>,
    /// `[2]` innovation, bearing wrapped.
    pub innovation: Vec<f64>,
    /// `[4]` `S` block (2×2).
    pub innovation_covariance: Vec<f64>,
    /// `[4]` `R` (2×2).
    pub measurement_noise: Vec<f64>,
    /// `[1]` NIS over the block.
    pub detection_nis: Vec<f64>,
    /// `[6]` `∂h/∂(x, y, θ)` (2×3).
    pub h_robot: Vec<f64>,
    /// `[4]` `∂h/∂(landmark x, y)` (2×2).
    pub h_landmark: Vec<f64>,
    /// `[6]` gain rows of the robot (3×2).
    pub gain_robot: Vec<f64>,
    /// `[4]` gain rows of the observed landmark (2×2).
    pub gain_landmark: Vec<f64>,
    /// `[2]` new landmark's position.
    pub landmark_position: Vec<f64>,
    /// `[6]` `G_r` (2×3).
    pub g_robot: Vec<f64>,
    /// `[4]` `G_z` (2×2).
    pub g_measurement: Vec<f64>,
    /// `[9]` `P_rr` the landmark was placed from (3×3).
    pub robot_covariance: Vec<f64>,
    /// `[4]` created `P_LL` (2×2).
    pub landmark_covariance: Vec<f64>,
    /// `[6]` created `P_Lr` (2×3).
    pub landmark_robot_covariance: Vec<f64>,
}
ros_message!(UpdateDetails, "ekf_slam_msgs", "UpdateDetails");

impl UpdateDetails {
    /// Fused into the landmark as a re-observation.
    pub const UPDATED: u8 = 0;
    /// Created the landmark.
    pub const INITIALIZED: u8 = 1;
    /// A re-observation not fused (odometry-only mode).
    pub const IGNORED: u8 = 2;
    /// Not used; the reason is in `reject_reasons`.
    pub const REJECTED: u8 = 3;
    /// `fused_rows` bit: the range row was fused.
    pub const ROW_RANGE: u8 = 1;
    /// `fused_rows` bit: the bearing row was fused.
    pub const ROW_BEARING: u8 = 2;

    /// Entries per detection of each per-detection array, by field name.
    pub const PER_DETECTION: [(&'static str, usize); 21] = [
        ("outcomes", 1),
        ("landmark_ids", 1),
        ("reject_reasons", 1),
        ("measured", 2),
        ("state_indices", 1),
        ("fused_rows", 1),
        ("predicted", 2),
        ("innovation", 2),
        ("innovation_covariance", 4),
        ("measurement_noise", 4),
        ("detection_nis", 1),
        ("h_robot", 6),
        ("h_landmark", 4),
        ("gain_robot", 6),
        ("gain_landmark", 4),
        ("landmark_position", 2),
        ("g_robot", 6),
        ("g_measurement", 4),
        ("robot_covariance", 9),
        ("landmark_covariance", 4),
        ("landmark_robot_covariance", 6),
    ];

    /// Lengths of the per-detection arrays, in [`UpdateDetails::PER_DETECTION`] order.
    fn lengths(&self) -> [usize; 21] {
        [
            self.outcomes.len(),
            self.landmark_ids.len(),
            self.reject_reasons.len(),
            self.measured.len(),
            self.state_indices.len(),
            self.fused_rows.len(),
            self.predicted.len(),
            self.innovation.len(),
            self.innovation_covariance.len(),
            self.measurement_noise.len(),
            self.detection_nis.len(),
            self.h_robot.len(),
            self.h_landmark.len(),
            self.gain_robot.len(),
            self.gain_landmark.len(),
            self.landmark_position.len(),
            self.g_robot.len(),
            self.g_measurement.len(),
            self.robot_covariance.len(),
            self.landmark_covariance.len(),
            self.landmark_robot_covariance.len(),
        ]
    }

    /// Checks every per-detection array has its entries for each detection, the prior is
    /// n rows, n means and n × n covariances, and the outcomes are known.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.outcomes.len();
        for ((name, k), len) in Self::PER_DETECTION.iter().zip(self.lengths()) {
            if len != k * n {
                return Err(format!(
                    "UpdateDetails: {n} detections but {len} {name} (expected {})",
                    k * n
                ));
            }
        }
        let rows = self.prior_state_rows.len();
        if self.prior_mean.len() != rows || self.prior_covariance.len() != rows * rows {
            return Err(format!(
                "UpdateDetails: {rows} prior rows but {} prior_mean and {} prior_covariance",
                self.prior_mean.len(),
                self.prior_covariance.len()
            ));
        }
        if let Some(o) = self.outcomes.iter().find(|&&o| o > Self::REJECTED) {
            return Err(format!("UpdateDetails: unknown outcome {o}"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
