//! The [`RosMessage`] trait: the ROS 2 type name of each message type, and a helper to create
//! a ros2-client topic for it.

use ros2_client::{
    dds::{rustdds::Topic, Node},
    CreateResult, Message, MessageTypeName, Name, QosProfile, ServiceTypeName,
};

/// A wire-exact ROS 2 message type with a known ROS type name.
///
/// Every message type of this crate implements it, together with [`ros2_client::Message`];
/// so do the request and response types of its services (`KIND` `"srv"`).
pub trait RosMessage: Message {
    /// ROS package of the type, e.g. `"geometry_msgs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, e.g. `"PoseStamped"` or `"Trigger_Request"`.
    const NAME: &'static str;
    /// `"msg"` for a message, `"srv"` for the request or response of a service.
    const KIND: &'static str = "msg";

    /// The ros2-client type name, as passed to `Node::create_topic`.
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }

    /// The ROS 2 type name, e.g. `"geometry_msgs/msg/PoseStamped"`.
    fn ros_type_name() -> String {
        format!("{}/{}/{}", Self::PACKAGE, Self::KIND, Self::NAME)
    }

    /// The DDS type name, e.g. `"geometry_msgs::msg::dds_::PoseStamped_"`.
    fn dds_type_name() -> String {
        format!("{}::{}::dds_::{}_", Self::PACKAGE, Self::KIND, Self::NAME)
    }
}

/// A ROS 2 service type: its name and its wire-exact request and response types.
pub trait RosService {
    /// ROS package of the type, e.g. `"std_srvs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, e.g. `"Trigger"`.
    const NAME: &'static str;
    /// The request.
    type Request: RosMessage + Clone + 'static;
    /// The response.
    type Response: RosMessage + 'static;

    /// The ros2-client type name, as passed to `Node::create_server`.
    fn type_name() -> ServiceTypeName {
        ServiceTypeName::new(Self::PACKAGE, Self::NAME)
    }

    /// The ROS 2 type name, e.g. `"std_srvs/srv/Trigger"`.
    fn ros_type_name() -> String {
        format!("{}/srv/{}", Self::PACKAGE, Self::NAME)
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

/// Implements [`ros2_client::Message`] and [`RosMessage`] for a type (a message, or with a
/// fourth argument `"srv"` the request or response of a service).
macro_rules! ros_message {
    ($ty:ty, $package:literal, $name:literal) => {
        $crate::ros_message::ros_message!($ty, $package, $name, "msg");
    };
    ($ty:ty, $package:literal, $name:literal, $kind:literal) => {
        impl ::ros2_client::Message for $ty {}
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $package;
            const NAME: &'static str = $name;
            const KIND: &'static str = $kind;
        }
    };
}
pub(crate) use ros_message;
