//! The error type shared by the runtime helpers.

use std::time::Duration;

use crate::{names::NameError, params::ParamError, ros_args::RosArgsError};

/// Everything that can go wrong while setting up or running the ROS 2 side of a node.
///
/// Each variant names the input that was wrong (environment variable, argument, parameter
/// key, topic) so the message can be shown to the user as is.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// `ROS_DOMAIN_ID` is not an integer in `0..=232`.
    #[error("invalid ROS_DOMAIN_ID `{value}`: {reason}")]
    InvalidDomainId {
        /// The raw value of the variable.
        value: String,
        /// Why it was rejected.
        reason: String,
    },
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE` has a value other than the four ROS 2 knows.
    #[error(
        "invalid ROS_AUTOMATIC_DISCOVERY_RANGE `{value}`: expected one of SUBNET, LOCALHOST, \
         OFF, SYSTEM_DEFAULT (or unset/empty for the default, SUBNET)"
    )]
    InvalidDiscoveryRange {
        /// The raw value of the variable.
        value: String,
    },
    /// `ROS_STATIC_PEERS` holds an entry that is no usable peer address.
    #[error("invalid ROS_STATIC_PEERS entry `{entry}`: {reason}")]
    InvalidStaticPeer {
        /// The entry (one of the `;`-separated addresses).
        entry: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The relay that announces this host's participants to `ROS_STATIC_PEERS` could not
    /// be started.
    #[error("ROS_STATIC_PEERS: {reason}")]
    StaticPeers {
        /// What failed.
        reason: String,
    },
    /// RustDDS could not create the participant, or ros2-client could not wrap it.
    #[error("creating the DDS participant for ROS domain {domain_id} failed: {source}")]
    Participant {
        /// The domain we tried to join.
        domain_id: u16,
        /// The underlying error.
        #[source]
        source: ros2_client::CreateError,
    },
    /// ros2-client refused to create a node.
    #[error("creating node `{node}` failed: {reason}")]
    Node {
        /// Fully qualified node name.
        node: String,
        /// ros2-client's message.
        reason: String,
    },
    /// Creating a topic, publisher, subscription or spinner failed.
    #[error("{what} failed: {source}")]
    Create {
        /// What we were creating, e.g. "subscription to /odom".
        what: String,
        /// The underlying error.
        #[source]
        source: ros2_client::CreateError,
    },
    /// A bounded wait (for a matching peer, for the first `/clock`, ...) ran out.
    #[error("timed out after {timeout:?} waiting for {what}")]
    Timeout {
        /// What we waited for.
        what: String,
        /// How long we waited.
        timeout: Duration,
    },
    /// A helper that needs a running `Spinner` was called on a node without one.
    #[error(
        "{what} needs the node's Spinner to be running (call node.spinner() and spawn its \
         spin() future first)"
    )]
    NoSpinner {
        /// The helper that was called.
        what: String,
    },
    /// Installing the SIGINT/SIGTERM handlers failed.
    #[error("installing the {signal} handler failed: {source}")]
    Signal {
        /// `SIGINT` or `SIGTERM`.
        signal: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Bad `--ros-args`.
    #[error(transparent)]
    Args(#[from] RosArgsError),
    /// Bad parameters or parameter files.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A node, namespace or topic name that ROS 2 would reject.
    #[error(transparent)]
    Name(#[from] NameError),
}
