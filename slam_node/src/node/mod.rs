//! The slam_node ROS 2 node (feature `ros`): a thin async shell around the filter.
//!
//! | module | what | DDS? |
//! |---|---|---|
//! | [`convert`] | messages ↔ filter types (detections, odometry, pose, path, markers, state, TF) | no |
//! | [`input_queue`] | orders odometry and detections by stamp into filter calls | no |
//! | [`params`] | parameters: filter keys + node keys, defaults < embedder < files < `-p` | no |
//! | [`diagnostics`] | drop reasons and counters; the `/diagnostics` statuses | no |
//! | [`tf_buffer`] | `/tf_static` and `/tf` kept, bounded: the pose of one frame in another, interpolated | no |
//! | [`lifecycle`] | the managed-node state machine (REP-2002) | no |
//! | `core` | the node's logic between messages and filter calls | no |
//! | `offline` | [`OfflineSlamNode`]: that logic fed from a recording | no |
//! | `record` | parameter `record_bag`: the node's inputs and outputs into a rosbag2 bag | no |
//! | `options` | how a program runs the node ([`SlamNodeOptions`]) and what it reports ([`SlamProgress`], [`SlamNodeSummary`]) | no |
//! | `managed` | `managed: true`: the lifecycle services and `~/transition_event` | yes |
//! | `run` | [`run_slam_node`]: subscriptions, publishers, the event loop (`shell`: publishing what is due) | yes |
//! | `spawn` | [`spawn_slam_node`]: the node on a task of its own, with its own participant | yes |
//!
//! # Topics (relative names resolve in the node's namespace and can be remapped)
//!
//! | topic | type | direction | QoS |
//! |---|---|---|---|
//! | `odom` | `nav_msgs/msg/Odometry` | in | `input_reliability` (best effort by default: matches best-effort and reliable publishers), volatile, keep last `odom_qos_depth` (1000) |
//! | `landmark_detections` | `mrpt_msgs/msg/ObservationRangeBearing` | in | `input_reliability`, volatile, keep last `detections_qos_depth` (1000) |
//! | `/clock` | `rosgraph_msgs/msg/Clock` | in, only with `use_sim_time` | best effort, keep last 1 |
//! | `initialpose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | in: put the robot at this pose, keeping the map (as `~/set_pose`) | reliable, volatile, keep last 10 |
//! | `/tf_static` | `tf2_msgs/msg/TFMessage` | in, with `use_tf_for_detections` (default): the pose of a detection's frame in `base_frame` ([`tf_buffer`]) | reliable, transient local, keep last 100 (as tf2_ros) |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | in, with `use_tf_for_detections`: dynamic transforms, a bounded history (10 s) per edge | best effort, volatile, keep last 100 (a reliable reader would hold fast broadcasters back; [`ros_runtime::qos::tf_listener`]) |
//! | `slam/pose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | out, once per odometry stamp with the final estimate at it (see `Core::pose_due`) | reliable, volatile, keep last 1000 |
//! | `slam/path` | `nav_msgs/msg/Path` | out, ≤ `path_publish_rate_hz` | reliable, volatile, keep last 10 |
//! | `slam/landmarks` | `visualization_msgs/msg/MarkerArray` | out, ≤ `map_publish_rate_hz` | reliable, transient local, keep last 1 |
//! | `slam/state` | `ekf_slam_msgs/msg/SlamState` | out, ≤ `map_publish_rate_hz` | reliable, transient local, keep last 1 |
//! | `/tf` | `tf2_msgs/msg/TFMessage` (`map → odom`) | out, with every pose once odometry is known | reliable, volatile, keep last 100 |
//! | `slam/associations` | `ekf_slam_msgs/msg/Associations` | out, one per applied detections message: each detection's outcome and landmark | reliable, volatile, keep last 1000 |
//! | `slam/update` | `ekf_slam_msgs/msg/UpdateDetails` | out, one per applied detections message, only while subscribed (the filter records its inspection only then): per detection the prediction, innovation, `S`, `R`, NIS, `H` blocks and gain rows, or the placement Jacobians and created covariances, with the prior over the touched rows | reliable, volatile, keep last 1000 |
//! | `/diagnostics` | `diagnostic_msgs/msg/DiagnosticArray`: statuses `<node>: inputs`, `drops`, `filter` ([`diagnostics::status`]) | out, every `1 / diagnostics_rate_hz` s (1 Hz; 0 = off), stamped with the node's clock | reliable, volatile, keep last 1 (as diagnostic_updater) |
//!
//! Every output but `/diagnostics` is stamped with the time the estimate refers to: the
//! stamp of the last odometry applied (before any odometry: the last detection's). The
//! throttled outputs (`slam/path`, `slam/landmarks`, `slam/state`) are published again
//! within one period after the last change, and once more at shutdown, so their last sample
//! is always the final estimate.
//!
//! # Services
//!
//! `~/pause`, `~/resume`, `~/reset` (`std_srvs/srv/Trigger`) and `~/set_pose`
//! (`ekf_slam_msgs/srv/SetPose`); see `services.rs`.
//!
//! # QoS mismatches
//!
//! Once a second the node checks the discovered peers of its topics and warns once per
//! peer whose reliability or durability keeps it from matching
//! (`ros_runtime::qos::compat`).
//!
//! # Bad input
//!
//! Every rejected message or detection is counted under a
//! [`DropReason`](diagnostics::DropReason) and logged as a `/rosout` warning rate-limited
//! to one per reason per second (the message names the reason). The counters appear in a
//! periodic `info` line, on `/diagnostics`, in [`SlamProgress`] and in [`SlamNodeSummary`].
//!
//! # Embedding
//!
//! ```no_run
//! # async fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! use ros_runtime::{make_context, ContextSettings, RosArgs};
//! use slam_node::node::{run_slam_node, SlamNodeOptions, SlamProgress};
//!
//! let context = make_context(&ContextSettings::localhost(17))?;
//! let args = RosArgs::parse(["--ros-args", "-r", "__ns:=/baseline"])?;
//! let (progress_tx, mut progress) = tokio::sync::watch::channel(SlamProgress::default());
//! let options = SlamNodeOptions::new(args)
//!     .with_filter_config(&slam_node::node::params::default_filter_config())
//!     .with_param("mode", "odometry_only")?
//!     .with_param("odometry_source", "twist")?
//!     .with_progress(progress_tx);
//! let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
//! let node = tokio::spawn(async move {
//!     run_slam_node(&context, options, async { let _ = stop_rx.await; }).await
//! });
//! // ... publish odometry and detections up to t_end_ns, then:
//! # let t_end_ns = 0;
//! progress.wait_for(|p| p.last_odometry_ns >= Some(t_end_ns) && p.pending_detections == 0).await?;
//! let _ = stop_tx.send(());
//! let summary = node.await??;
//! println!("{} landmarks", summary.filter.landmark_count());
//! # Ok(()) }
//! ```

pub mod convert;
mod core;
pub mod diagnostics;
pub mod input_queue;
pub mod lifecycle;
mod managed;
mod offline;
mod options;
pub mod params;
mod record;
mod run;
mod services;
mod shell;
mod spawn;
pub mod tf_buffer;

pub use offline::OfflineSlamNode;
pub use options::{
    FilterEvent, SlamNodeError, SlamNodeOptions, SlamNodeSummary, SlamNodeTopics, SlamProgress,
};
pub use run::run_slam_node;
pub use spawn::{spawn_slam_node, SpawnedSlamNode};

/// The node's default name.
pub const DEFAULT_NODE_NAME: &str = "slam_node";

/// Relative topic names (before namespace and remapping).
pub mod topics {
    /// Odometry in.
    pub const ODOM: &str = "odom";
    /// Detections in.
    pub const DETECTIONS: &str = "landmark_detections";
    /// Input: a pose to put the robot at, as RViz's "2D Pose Estimate" publishes it.
    pub const INITIALPOSE: &str = "initialpose";
    /// Pose estimate out.
    pub const POSE: &str = "slam/pose";
    /// Trajectory out.
    pub const PATH: &str = "slam/path";
    /// Map markers out.
    pub const LANDMARKS: &str = "slam/landmarks";
    /// Joint state out.
    pub const STATE: &str = "slam/state";
    /// `map → odom` out; with `use_tf_for_detections`, dynamic transforms in as well.
    pub const TF: &str = "/tf";
    /// Static transforms in (with `use_tf_for_detections`).
    pub const TF_STATIC: &str = "/tf_static";
    /// Data association of every applied scan out.
    pub const ASSOCIATIONS: &str = "slam/associations";
    /// What every applied scan update computed, out while subscribed.
    pub const UPDATE: &str = "slam/update";
    /// The node's health out (absolute, like every node's).
    pub const DIAGNOSTICS: &str = "/diagnostics";
}
