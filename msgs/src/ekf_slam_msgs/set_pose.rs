//! [`SetPose`]: put the robot at a pose, keeping the map (`msgs/srv/SetPose.srv`).

use serde::{Deserialize, Serialize};

use crate::geometry_msgs::PoseWithCovarianceStamped;
use crate::ros_message::{ros_message, RosService};

/// `ekf_slam_msgs/srv/SetPose` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetPoseRequest {
    /// The pose, in the node's map frame (x, y, yaw and their covariance are used).
    pub pose: PoseWithCovarianceStamped,
}
ros_message!(SetPoseRequest, "ekf_slam_msgs", "SetPose_Request", "srv");

/// `ekf_slam_msgs/srv/SetPose` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct SetPoseResponse {
    /// Whether the pose was set.
    pub success: bool,
    /// What was done, or why not.
    pub message: String,
}
ros_message!(SetPoseResponse, "ekf_slam_msgs", "SetPose_Response", "srv");

/// `ekf_slam_msgs/srv/SetPose`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SetPose;

impl RosService for SetPose {
    const PACKAGE: &'static str = "ekf_slam_msgs";
    const NAME: &'static str = "SetPose";
    type Request = SetPoseRequest;
    type Response = SetPoseResponse;
}
