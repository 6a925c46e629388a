//! `nav_msgs`: [`Odometry`] and [`Path`].

use serde::{Deserialize, Serialize};

use crate::{
    geometry_msgs::{PoseStamped, PoseWithCovariance, TwistWithCovariance},
    ros_message::ros_message,
    std_msgs::Header,
};

/// `nav_msgs/msg/Odometry`: pose in `header.frame_id`, twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and frame of the pose.
    pub header: Header,
    /// Frame of the twist (usually the robot's base frame).
    pub child_frame_id: String,
    /// Pose estimate with covariance.
    pub pose: PoseWithCovariance,
    /// Velocity estimate with covariance.
    pub twist: TwistWithCovariance,
}
ros_message!(Odometry, "nav_msgs", "Odometry");

/// `nav_msgs/msg/Path`: a sequence of poses (e.g. a trajectory).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame of the path.
    pub header: Header,
    /// The poses, in order.
    pub poses: Vec<PoseStamped>,
}
ros_message!(Path, "nav_msgs", "Path");
