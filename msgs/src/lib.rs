//! Wire-exact ROS 2 (Jazzy/Kilted) message types used by the EKF-SLAM nodes. The layer that
//! puts them on DDS (participant set-up, `--ros-args`, parameters, QoS, clock) is the
//! `ros_runtime` crate.
//!
//! Message modules are named after their ROS packages (`geometry_msgs::PoseStamped` is
//! `geometry_msgs/msg/PoseStamped`). Every message type derives serde's `Serialize` /
//! `Deserialize` with the field order of the .msg definition, so ros2-client's CDR encoding of
//! it is byte-identical to what rclpy / rclcpp put on the wire (checked against rclpy by
//! `tests/conformance.rs`). Each implements [`ros2_client::Message`] and [`RosMessage`], which
//! gives its ROS type name:
//!
//! ```
//! use msgs::{geometry_msgs::PoseStamped, RosMessage};
//! assert_eq!(PoseStamped::ros_type_name(), "geometry_msgs/msg/PoseStamped");
//! assert_eq!(PoseStamped::dds_type_name(), "geometry_msgs::msg::dds_::PoseStamped_");
//! ```

pub mod builtin_interfaces;
pub mod cdr;
pub mod diagnostic_msgs;
pub mod ekf_slam_msgs;
pub mod geometry_msgs;
pub mod lifecycle_msgs;
pub mod mrpt_msgs;
pub mod nav_msgs;
pub mod rcl_interfaces;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod std_srvs;
pub mod tf2_msgs;
pub mod visualization_msgs;

mod ros_message;

pub use cdr::{from_cdr, to_cdr, CdrError};
pub use ros_message::{create_topic, RosMessage, RosService};
