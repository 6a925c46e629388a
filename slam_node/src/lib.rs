//! Joint-state EKF-SLAM: the ROS-free core and, with the `ros` feature, its ROS 2 node.
//!
//! The filter estimates `[x, y, θ, L1x, L1y, …]` with a joint covariance `P`. See
//! [`filter::EkfSlam`] for the entry point.
//!
//! Modules, each depending only on those listed before it:
//! `slam_math` (angles, χ², SE(2), the motion steps; its own crate, shared with the
//! simulator and evaluator); [`motion_model`], [`observation_model`], [`initialization`],
//! [`dense`] (the linear-algebra kernels), [`covariance`] (models and storage);
//! [`bearing_only`] (the bearing-only models); [`config`];
//! `measurement` (a detection, the sensor, the reject reasons: re-exported by
//! [`filter`]) and `state` (the layout of the joint state); [`association`] and
//! [`map_management`], which decide and never touch the state; [`filter`], which owns
//! the state and applies their decisions; the ROS node on top.

pub mod association;
pub mod bearing_only;
pub mod config;
pub mod covariance;
pub mod dense;
pub mod filter;
pub mod initialization;
pub mod map_file;
pub mod map_management;
mod measurement;
pub mod motion_model;
#[cfg(feature = "ros")]
pub mod node;
pub mod observation_model;
mod state;
#[cfg(any(test, feature = "bench-fixtures"))]
pub mod workload;

pub use config::FilterConfig;
pub use filter::{EkfSlam, Observation, ObservationOutcome, ScanReport};
pub use motion_model::MotionInput;
