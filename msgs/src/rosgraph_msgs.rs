//! `rosgraph_msgs`: [`Clock`], the payload of `/clock`.

use serde::{Deserialize, Serialize};

use crate::{builtin_interfaces::Time, ros_message::ros_message};

/// `rosgraph_msgs/msg/Clock`: the current simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Current time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock");
