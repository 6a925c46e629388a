//! [`EvaluationState`]: per-step metrics of the estimate against ground truth.

use serde::{Deserialize, Serialize};

use crate::{ros_message::ros_message, std_msgs::Header};

/// `ekf_slam_msgs/msg/EvaluationState`: the evaluator's per-step metrics.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EvaluationState {
    /// Stamp of the evaluated estimate; frame `map`.
    pub header: Header,
    /// Distance between estimated and true robot position (m).
    pub position_error_m: f64,
    /// Estimated minus true heading, wrapped to (-π, π] (rad).
    pub heading_error_rad: f64,
    /// RMS position error over the mapped landmarks (m).
    pub map_rms_m: f64,
    /// Landmarks initialized in the filter.
    pub landmarks_mapped: u32,
    /// Landmarks in the true world.
    pub landmarks_total: u32,
    /// Pose NEES (3 dof), heading error wrapped.
    pub pose_nees: f64,
    /// Detections associated with the wrong landmark so far.
    pub wrong_associations: u32,
}
ros_message!(EvaluationState, "ekf_slam_msgs", "EvaluationState");
