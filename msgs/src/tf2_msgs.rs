//! `tf2_msgs`: [`TFMessage`], the payload of `/tf` and `/tf_static`.

use serde::{Deserialize, Serialize};

use crate::{geometry_msgs::TransformStamped, ros_message::ros_message};

/// `tf2_msgs/msg/TFMessage`: a batch of transforms.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
ros_message!(TFMessage, "tf2_msgs", "TFMessage");
