//! ROS 2 runtime plumbing shared by the nodes, on ros2-client 0.12.1 (RustDDS).
//!
//! | module | what |
//! |---|---|
//! | [`context`] | DDS participant from `ROS_DOMAIN_ID` / `ROS_AUTOMATIC_DISCOVERY_RANGE` ([`make_context`]) |
//! | [`ros_args`] | `--ros-args` parsing ([`RosArgs`]) and remapping |
//! | [`names`] | name validation/expansion (`odom` in `/x` → `/x/odom`, `~/s` → `/x/node/s`) |
//! | [`params`] | parameter files + `-p` merged over defaults, typed deserialization ([`Params`]) |
//! | [`qos`] | QoS presets matching rclcpp/rclpy/tf2_ros |
//! | [`pubsub`] | resolved-name publishers/subscriptions, waiting for matches |
//! | [`clock`] | `/clock` (`rosgraph_msgs/Clock`) and `use_sim_time` ([`RosClock`]) |
//! | [`shutdown`] | SIGINT/SIGTERM and orderly teardown |
//! | [`logging`] | stderr logger, `/rosout`, [`RateLimitedLog`] |
//!
//! See `msgs/src/runtime/README.md` for how a node puts them together.
//!
//! Nothing in this module opens a socket except [`make_context`] and what is built on the
//! context it returns.

pub mod clock;
pub mod context;
mod error;
pub mod logging;
pub mod names;
pub mod params;
pub mod pubsub;
pub mod qos;
pub mod ros_args;
pub mod shutdown;

#[cfg(test)]
mod dds_tests;

pub use clock::{ClockPublisher, RosClock};
pub use context::{make_context, ContextSettings, DiscoveryRange};
pub use error::RuntimeError;
pub use logging::{RateLimitedLog, Rosout};
pub use names::NodeIdentity;
pub use params::{load_params, ParamError, ParamOrigin, Params};
pub use ros_args::{LogLevel, RosArgs, RosArgsError};
pub use shutdown::{ShutdownReason, ShutdownSignal};
