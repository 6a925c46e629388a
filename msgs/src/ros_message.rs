//! The [`RosMessage`] trait: the ROS 2 type name of each message type, and a helper to create
//! a ros2-client topic for it.

use ros2_client::{
    dds::{rustdds::Topic, Node},
    CreateResult, Message, MessageTypeName, Name, QosProfile,
};

/// A wire-exact ROS 2 message type with a known ROS type name.
///
/// Every message type of this crate implements it, together with [`ros2_client::Message`].
pub trait RosMessage: Message {
    /// ROS package of the type, e.g. `"geometry_msgs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, e.g. `"PoseStamped"`.
    const NAME: &'static str;

    /// The ros2-client type name, as passed to `Node::create_topic`.
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }

    /// The ROS 2 type name, e.g. `"geometry_msgs/msg/PoseStamped"`.
    fn ros_type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The DDS type name, e.g. `"geometry_msgs::msg::dds_::PoseStamped_"`.
    fn dds_type_name() -> String {
        Self::type_name().dds_msg_type()
    }
}

/// Creates the topic `name` carrying messages of type `M` on `node`.
///
/// Shorthand for `node.create_topic(name, M::type_name(), qos)`.
pub fn create_topic<M: RosMessage>(
    node: &Node,
    name: &Name,
    qos: &QosProfile,
) -> CreateResult<Topic> {
    node.create_topic(name, M::type_name(), qos)
}

/// Implements [`ros2_client::Message`] and [`RosMessage`] for a type.
macro_rules! ros_message {
    ($ty:ty, $package:literal, $name:literal) => {
        impl ::ros2_client::Message for $ty {}
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $package;
            const NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_message;
