//! Joint-state EKF-SLAM: the ROS-free core and, with the `ros` feature, its ROS 2 node.
//!
//! The filter estimates `[x, y, θ, L1x, L1y, …]` with a joint covariance `P`. See
//! [`filter::EkfSlam`] for the entry point.

pub mod angle;
pub mod association;
pub mod bearing_only;
pub mod config;
pub mod covariance;
pub mod filter;
pub mod initialization;
pub mod map_management;
pub mod motion_model;
#[cfg(feature = "ros")]
pub mod node;
pub mod observation_model;
pub mod workload;

pub use config::FilterConfig;
pub use filter::{EkfSlam, Observation, ObservationOutcome, ScanReport};
pub use motion_model::MotionInput;
