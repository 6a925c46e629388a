//! How a program runs the node, and what the node reports back while it runs and when it
//! ends.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_yaml_ng::Value;
use tokio::sync::{mpsc, watch};

use ros_runtime::names::NameError;
use ros_runtime::{RosArgs, RosArgsError, RuntimeError};

use super::diagnostics::Counters;
use super::input_queue::Release;
use super::params::{self, SettingsError, SlamNodeSettings};
use super::DEFAULT_NODE_NAME;
use crate::config::FilterConfig;
use crate::filter::{EkfSlam, FilterError, Observation, ScanReport};
use crate::motion_model::MotionInput;

/// How to run the node in a program: its command-line ROS arguments (remaps, namespace,
/// node name, `-p`, params files) and parameter values set by the program itself.
#[derive(Debug)]
pub struct SlamNodeOptions {
    /// `--ros-args` (remaps incl. `__ns` / `__node`, `-p`, `--params-file`, `--log-level`).
    pub args: RosArgs,
    /// Node name before `__node` remapping.
    pub default_node_name: String,
    /// Namespace before `__ns` remapping.
    pub default_namespace: String,
    /// Parameter values from the embedding program: over the built-in defaults, under
    /// params files and `-p`.
    pub params: Vec<(String, Value)>,
    /// Publish log messages on `/rosout` too.
    pub enable_rosout: bool,
    /// Receives a [`SlamProgress`] after every handled message.
    pub progress: Option<watch::Sender<SlamProgress>>,
    /// Receives every filter call as it happens.
    pub events: Option<mpsc::UnboundedSender<FilterEvent>>,
}

impl SlamNodeOptions {
    /// Options with these arguments, name `slam_node` in `/`, rosout on.
    pub fn new(args: RosArgs) -> SlamNodeOptions {
        SlamNodeOptions {
            args,
            default_node_name: DEFAULT_NODE_NAME.to_owned(),
            default_namespace: "/".to_owned(),
            params: Vec::new(),
            enable_rosout: true,
            progress: None,
            events: None,
        }
    }

    /// Sets a parameter (dotted name, e.g. `motion_noise_std.v_mps`) from the program.
    pub fn with_param(
        mut self,
        name: &str,
        value: impl Serialize,
    ) -> Result<SlamNodeOptions, serde_yaml_ng::Error> {
        self.params
            .push((name.to_owned(), serde_yaml_ng::to_value(value)?));
        Ok(self)
    }

    /// Sets every filter parameter from `filter` (e.g. a scenario's `filter:` section).
    pub fn with_filter_config(mut self, filter: &FilterConfig) -> SlamNodeOptions {
        self.params.extend(params::filter_config_params(filter));
        self
    }

    /// Reports progress on `tx`.
    pub fn with_progress(mut self, tx: watch::Sender<SlamProgress>) -> SlamNodeOptions {
        self.progress = Some(tx);
        self
    }

    /// Reports every filter call on `tx`.
    pub fn with_events(mut self, tx: mpsc::UnboundedSender<FilterEvent>) -> SlamNodeOptions {
        self.events = Some(tx);
        self
    }
}

/// One filter call made by the node.
#[derive(Debug, Clone, PartialEq)]
pub enum FilterEvent {
    /// `predict(input)` from `from_ns` to `to_ns`.
    Predicted {
        /// Start of the interval (ns).
        from_ns: i64,
        /// End of the interval (ns).
        to_ns: i64,
        /// The motion.
        input: MotionInput,
    },
    /// `update_with(observations, ..)` for the detections stamped `stamp_ns`.
    Updated {
        /// Stamp of the detections (ns).
        stamp_ns: i64,
        /// What the filter got.
        observations: Vec<Observation>,
        /// In order, or applied without covering odometry.
        release: Release,
        /// The filter's report.
        report: ScanReport,
    },
}

/// Resolved (absolute) topic names.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SlamNodeTopics {
    /// Odometry in.
    pub odom: String,
    /// Detections in.
    pub detections: String,
    /// Pose out.
    pub pose: String,
    /// Path out.
    pub path: String,
    /// Markers out.
    pub landmarks: String,
    /// State out.
    pub state: String,
    /// TF out.
    pub tf: String,
    /// Associations out.
    pub associations: String,
    /// Per-update inspection out.
    pub update: String,
    /// Diagnostics out (empty when `diagnostics_rate_hz` is 0).
    pub diagnostics: String,
}

/// What the node has processed so far (sent after every handled message).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlamProgress {
    /// Subscriptions and publishers exist (set once, before any input is read).
    pub ready: bool,
    /// Fully qualified node name.
    pub node: String,
    /// Resolved topics.
    pub topics: SlamNodeTopics,
    /// Stamp of the last odometry applied (ns).
    pub last_odometry_ns: Option<i64>,
    /// Latest stamp applied to the filter (ns).
    pub applied_ns: Option<i64>,
    /// Detection messages waiting for odometry.
    pub pending_detections: usize,
    /// Landmarks in the map.
    pub landmarks: usize,
    /// Counters.
    pub counters: Counters,
    /// Stamp of the last `slam/state` published (ns).
    pub published_state_ns: Option<i64>,
    /// Readers the `slam/associations` writer has matched. It publishes only while it has
    /// one, and a reader matched later misses the scans before (the topic is volatile), so
    /// a collector that needs every scan waits for this before the data flows.
    pub associations_readers: usize,
}

/// Returned by [`run_slam_node`](super::run_slam_node) at shutdown.
#[derive(Debug, Clone)]
pub struct SlamNodeSummary {
    /// Fully qualified node name.
    pub node: String,
    /// Resolved topics.
    pub topics: SlamNodeTopics,
    /// The settings in force.
    pub settings: SlamNodeSettings,
    /// The final filter (pose, map, covariance).
    pub filter: EkfSlam,
    /// Input counters.
    pub counters: Counters,
    /// Output writes that failed (a blocked or closed writer), all topics.
    pub publish_failures: u64,
    /// Detections the filter itself rejected, by `RejectReason::as_str`.
    pub rejected_by_filter: BTreeMap<&'static str, u64>,
    /// Stamp of the last odometry applied (ns).
    pub last_odometry_ns: Option<i64>,
    /// Latest stamp applied (ns).
    pub applied_ns: Option<i64>,
    /// Detection messages still waiting for odometry at shutdown (not applied).
    pub pending_at_shutdown: usize,
    /// The spinner stopped within its timeout.
    pub clean_shutdown: bool,
}

/// Why the node could not start.
#[derive(Debug, thiserror::Error)]
pub enum SlamNodeError {
    /// Bad `--ros-args`.
    #[error(transparent)]
    Args(#[from] RosArgsError),
    /// Bad node name or namespace.
    #[error(transparent)]
    Name(#[from] NameError),
    /// Bad parameters.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// DDS / ros2-client set-up.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The filter refused its configuration.
    #[error(transparent)]
    Filter(#[from] FilterError),
}
