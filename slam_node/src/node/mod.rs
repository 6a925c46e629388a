//! The slam_node ROS 2 node (feature `ros`): a thin async shell around the filter.
//!
//! | module | what | DDS? |
//! |---|---|---|
//! | [`convert`] | messages ↔ filter types (detections, odometry, pose, path, markers, state, TF) | no |
//! | [`input_queue`] | orders odometry and detections by stamp into filter calls | no |
//! | [`params`] | parameters: filter keys + node keys, defaults < embedder < files < `-p` | no |
//! | [`diagnostics`] | drop reasons and counters | no |
//! | this module | [`run_slam_node`]: subscriptions, publishers, the event loop | yes |
//!
//! # Topics (relative names resolve in the node's namespace and can be remapped)
//!
//! | topic | type | direction | QoS |
//! |---|---|---|---|
//! | `odom` | `nav_msgs/msg/Odometry` | in | reliable, volatile, keep last `odom_qos_depth` (1000) |
//! | `landmark_detections` | `mrpt_msgs/msg/ObservationRangeBearing` | in | reliable, volatile, keep last `detections_qos_depth` (100) |
//! | `/clock` | `rosgraph_msgs/msg/Clock` | in, only with `use_sim_time` | best effort, keep last 1 |
//! | `slam/pose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | out, once per odometry stamp with the final estimate at it (see `Core::pose_due`) | reliable, volatile, keep last 1000 |
//! | `slam/path` | `nav_msgs/msg/Path` | out, ≤ `path_publish_rate_hz` | reliable, volatile, keep last 10 |
//! | `slam/landmarks` | `visualization_msgs/msg/MarkerArray` | out, ≤ `map_publish_rate_hz` | reliable, transient local, keep last 1 |
//! | `slam/state` | `ekf_slam_msgs/msg/SlamState` | out, ≤ `map_publish_rate_hz` | reliable, transient local, keep last 1 |
//! | `/tf` | `tf2_msgs/msg/TFMessage` (`map → odom`) | out, with every pose once odometry is known | reliable, volatile, keep last 100 |
//! | `slam/associations` | `ekf_slam_msgs/msg/Associations` | out, one per applied detections message: each detection's outcome and landmark | reliable, volatile, keep last 1000 |
//!
//! Every output is stamped with the time the estimate refers to: the stamp of the last
//! odometry applied (before any odometry: the last detection's). The throttled outputs
//! (`slam/path`, `slam/landmarks`, `slam/state`) are published again within one period
//! after the last change, and once more at shutdown, so their last sample is always the
//! final estimate.
//!
//! # Bad input
//!
//! Every rejected message or detection is counted under a
//! [`DropReason`](diagnostics::DropReason) and logged as a `/rosout` warning rate-limited
//! to one per reason per second (the message names the reason). The counters appear in a
//! periodic `info` line, in [`SlamProgress`] and in [`SlamNodeSummary`].
//!
//! # Embedding
//!
//! ```no_run
//! # async fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! use msgs::runtime::{make_context, ContextSettings, RosArgs};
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
pub mod params;

use std::collections::BTreeMap;
use std::future::Future;
use std::time::{Duration, Instant};

use futures::StreamExt;
use ros2_client::{Context, NodeOptions, Publisher};
use serde::Serialize;
use serde_yaml_ng::Value;
use tokio::sync::{mpsc, watch};

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::{Associations, SlamState};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path};
use msgs::runtime::names::NameError;
use msgs::runtime::{
    clock, pubsub, qos, RateLimitedLog, RosArgs, RosArgsError, RosClock, Rosout, RuntimeError,
};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;

use self::core::Core;
use self::diagnostics::Counters;
use self::input_queue::Release;
use self::params::{SettingsError, SlamNodeSettings};
use crate::config::FilterConfig;
use crate::filter::{EkfSlam, FilterError, Observation, ScanReport};
use crate::motion_model::MotionInput;

/// The node's default name.
pub const DEFAULT_NODE_NAME: &str = "slam_node";

/// Relative topic names (before namespace and remapping).
pub mod topics {
    /// Odometry in.
    pub const ODOM: &str = "odom";
    /// Detections in.
    pub const DETECTIONS: &str = "landmark_detections";
    /// Pose estimate out.
    pub const POSE: &str = "slam/pose";
    /// Trajectory out.
    pub const PATH: &str = "slam/path";
    /// Map markers out.
    pub const LANDMARKS: &str = "slam/landmarks";
    /// Joint state out.
    pub const STATE: &str = "slam/state";
    /// `map → odom` out.
    pub const TF: &str = "/tf";
    /// Data association of every applied scan out.
    pub const ASSOCIATIONS: &str = "slam/associations";
}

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
}

/// Returned by [`run_slam_node`] at shutdown.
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

struct Outputs {
    pose: Publisher<PoseWithCovarianceStamped>,
    path: Publisher<Path>,
    landmarks: Publisher<MarkerArray>,
    state: Publisher<SlamState>,
    associations: Publisher<Associations>,
    tf: Publisher<TFMessage>,
}

/// Wall-clock throttle: `rate_hz = 0` lets everything through.
struct Throttle {
    period: Option<Duration>,
    last: Option<Instant>,
}

impl Throttle {
    fn new(rate_hz: f64) -> Throttle {
        Throttle {
            period: (rate_hz > 0.0).then(|| Duration::from_secs_f64(1.0 / rate_hz)),
            last: None,
        }
    }

    fn ready(&mut self, now: Instant) -> bool {
        match (self.period, self.last) {
            (Some(p), Some(last)) if now.duration_since(last) < p => false,
            _ => {
                self.last = Some(now);
                true
            }
        }
    }
}

struct Shell<'a> {
    node: &'a ros2_client::Node,
    topics: SlamNodeTopics,
    core: Core,
    out: Outputs,
    rosout: Rosout,
    limiter: RateLimitedLog,
    clock: RosClock,
    start: Instant,
    path_throttle: Throttle,
    map_throttle: Throttle,
    diag_period: Option<Duration>,
    last_diag: Instant,
    last_diag_counters: Counters,
    progress: Option<watch::Sender<SlamProgress>>,
    base_progress: SlamProgress,
    published_state_ns: Option<i64>,
}

impl Shell<'_> {
    fn now_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn flush_warnings(&mut self) {
        for (key, msg) in self.core.take_warnings() {
            self.limiter.warn_rosout(&self.rosout, key, || msg);
        }
    }

    fn publish_failed(&self, topic: &str, e: impl std::fmt::Display) {
        self.limiter
            .warn_rosout(&self.rosout, &format!("publish:{topic}"), || {
                format!("publishing on {topic} failed: {e}")
            });
    }

    /// Is some reader subscribed to `topic`? RustDDS keeps up to 8192 samples of a reliable
    /// writer that has no reader to acknowledge them (and hands them all to a late
    /// transient-local joiner), so the large outputs are only published while someone
    /// listens; they stay "dirty" meanwhile and go out within one tick of a reader
    /// appearing, which is what latching promises.
    fn wanted(&self, topic: &str) -> bool {
        self.node.subscription_count(topic) > 0
    }

    /// Publishes the pending pose (and map → odom) before the estimate moves to a later
    /// stamp.
    fn publish_pose_now(&mut self) {
        let stamp = self.core.estimate_stamp(self.clock.now());
        if self.core.pose_due(stamp, self.now_s(), true) {
            self.publish_pose(stamp);
        }
    }

    fn publish_pose(&mut self, stamp: Time) {
        let pose = self.core.pose_output(stamp);
        if let Err(e) = self.out.pose.publish(pose) {
            self.publish_failed(topics::POSE, e);
        }
        if self.core.settings.node.publish_tf {
            if let Some(tf) = self.core.tf_output() {
                if let Err(e) = self.out.tf.publish(tf) {
                    self.publish_failed(topics::TF, e);
                }
            }
        }
    }

    /// Publishes what is due; `force` ignores the throttles (shutdown).
    fn publish(&mut self, force: bool) {
        let now = Instant::now();
        let stamp = self.core.estimate_stamp(self.clock.now());
        if self.core.pose_due(stamp, self.now_s(), force) {
            self.publish_pose(stamp);
        }
        if self.core.path_dirty
            && self.wanted(&self.topics.path)
            && (force || self.path_throttle.ready(now))
        {
            let path = self.core.path_output();
            if let Err(e) = self.out.path.publish(path) {
                self.publish_failed(topics::PATH, e);
            }
        }
        // One throttle for both map outputs: each goes out when due and listened to.
        let markers_due = self.core.markers_dirty && self.wanted(&self.topics.landmarks);
        let state_due = self.core.state_dirty && self.wanted(&self.topics.state);
        if (markers_due || state_due) && (force || self.map_throttle.ready(now)) {
            if markers_due {
                let markers = self.core.markers_output(stamp);
                if let Err(e) = self.out.landmarks.publish(markers) {
                    self.publish_failed(topics::LANDMARKS, e);
                }
            }
            if state_due {
                let state = self.core.state_output(stamp);
                if let Err(e) = self.out.state.publish(state) {
                    self.publish_failed(topics::STATE, e);
                } else {
                    self.published_state_ns = Some(stamp.to_nanos());
                }
            }
        }
    }

    fn diagnostics(&mut self) {
        let Some(period) = self.diag_period else {
            return;
        };
        if self.last_diag.elapsed() >= period && self.core.counters != self.last_diag_counters {
            self.last_diag = Instant::now();
            self.last_diag_counters = self.core.counters.clone();
            self.rosout.info(&format!(
                "{} landmarks; {}",
                self.core.filter.landmark_count(),
                self.core.counters.summary_line()
            ));
        }
    }

    fn report_progress(&self) {
        if let Some(tx) = &self.progress {
            let p = SlamProgress {
                last_odometry_ns: self.core.queue.last_odometry().map(|o| o.stamp_ns),
                applied_ns: self.core.queue.applied_ns(),
                pending_detections: self.core.queue.pending(),
                landmarks: self.core.filter.landmark_count(),
                counters: self.core.counters.clone(),
                published_state_ns: self.published_state_ns,
                ..self.base_progress.clone()
            };
            tx.send_replace(p);
        }
    }

    fn after_input(&mut self) {
        self.flush_warnings();
        // One per applied scan, before the pose and state that include it; only while
        // somebody listens (nothing is replayed on a volatile topic anyway).
        let scans = self.core.take_associations();
        if !scans.is_empty() && self.wanted(&self.topics.associations) {
            for a in scans {
                if let Err(e) = self.out.associations.publish(a) {
                    self.publish_failed(topics::ASSOCIATIONS, e);
                }
            }
        }
        self.publish(false);
        self.report_progress();
    }
}

/// A parameter value as it is written in a params file (`odometry_only`, `pose_delta`).
fn param_text<T: Serialize>(v: &T) -> String {
    match serde_yaml_ng::to_value(v) {
        Ok(Value::String(s)) => s,
        Ok(other) => format!("{other:?}"),
        Err(e) => format!("<{e}>"),
    }
}

/// Runs the node on `context` until `shutdown` completes; returns the final state.
///
/// The parameters come from the built-in defaults, [`SlamNodeOptions::params`], then
/// `options.args` (params files, `-p`); the name and namespace from
/// `options.default_node_name` / `default_namespace` after `__node` / `__ns` remaps. The
/// node is dropped (and its spinner awaited) before this returns; the context stays the
/// caller's.
pub async fn run_slam_node(
    context: &Context,
    options: SlamNodeOptions,
    shutdown: impl Future<Output = ()>,
) -> Result<SlamNodeSummary, SlamNodeError> {
    let args = &options.args;
    let identity = args.node_identity(&options.default_node_name, &options.default_namespace)?;
    let fqn = identity.fully_qualified_name();
    let (settings, all_params) = params::resolve_settings(args, &fqn, &options.params)?;
    let warnings = params::settings_warnings(&settings);
    let core = Core::new(settings.clone(), options.events.clone())?;
    let n = &settings.node;

    let node_options =
        all_params.declare_on(NodeOptions::new().enable_rosout(options.enable_rosout));
    let mut node = context
        .new_node(identity.to_node_name()?, node_options)
        .map_err(|e| RuntimeError::Node {
            node: fqn.clone(),
            reason: format!("{e:?}"),
        })?;
    let spinner = tokio::spawn(
        node.spinner()
            .map_err(|source| RuntimeError::Create {
                what: "the node's spinner".into(),
                source,
            })?
            .spin(),
    );
    let clock = RosClock::new(settings.use_sim_time);
    let clock_task = clock::spawn_clock_follower(&mut node, &clock)?;

    let (odom_sub, odom_topic) = pubsub::create_subscription::<Odometry>(
        &mut node,
        args,
        topics::ODOM,
        &qos::sensor_reliable(n.odom_qos_depth),
    )?;
    let (det_sub, det_topic) = pubsub::create_subscription::<ObservationRangeBearing>(
        &mut node,
        args,
        topics::DETECTIONS,
        &qos::sensor_reliable(n.detections_qos_depth),
    )?;
    let (pose, pose_topic) = pubsub::create_publisher::<PoseWithCovarianceStamped>(
        &mut node,
        args,
        topics::POSE,
        &qos::sensor_reliable(1000),
    )?;
    let (path, path_topic) =
        pubsub::create_publisher::<Path>(&mut node, args, topics::PATH, &qos::default_qos())?;
    let (landmarks, landmarks_topic) = pubsub::create_publisher::<MarkerArray>(
        &mut node,
        args,
        topics::LANDMARKS,
        &qos::latched(),
    )?;
    let (state, state_topic) =
        pubsub::create_publisher::<SlamState>(&mut node, args, topics::STATE, &qos::latched())?;
    let (tf, tf_topic) =
        pubsub::create_publisher::<TFMessage>(&mut node, args, topics::TF, &qos::tf())?;
    let (associations, associations_topic) = pubsub::create_publisher::<Associations>(
        &mut node,
        args,
        topics::ASSOCIATIONS,
        &qos::sensor_reliable(1000),
    )?;
    let topics = SlamNodeTopics {
        odom: odom_topic,
        detections: det_topic,
        pose: pose_topic,
        path: path_topic,
        landmarks: landmarks_topic,
        state: state_topic,
        tf: tf_topic,
        associations: associations_topic,
    };

    let rosout = Rosout::new(&node, &identity, args.log_level);
    for w in &warnings {
        rosout.warn(w);
    }
    rosout.info(&format!(
        "{fqn}: {} filter ({} model, {} association), odometry from {} on {}, \
         detections on {}, publishing {}, {}, {}, {}{}",
        param_text(&settings.filter.mode),
        param_text(&settings.filter.motion_model),
        param_text(&settings.filter.association),
        param_text(&n.odometry_source),
        topics.odom,
        topics.detections,
        topics.pose,
        topics.path,
        topics.landmarks,
        topics.state,
        if n.publish_tf {
            format!(" and {} ({} → {})", topics.tf, n.map_frame, n.odom_frame)
        } else {
            String::new()
        }
    ));

    let base_progress = SlamProgress {
        ready: true,
        node: fqn.clone(),
        topics: topics.clone(),
        ..SlamProgress::default()
    };
    let mut shell = Shell {
        node: &node,
        topics: topics.clone(),
        core,
        out: Outputs {
            pose,
            path,
            landmarks,
            state,
            tf,
            associations,
        },
        rosout,
        limiter: RateLimitedLog::per_second(),
        clock,
        start: Instant::now(),
        path_throttle: Throttle::new(n.path_publish_rate_hz),
        map_throttle: Throttle::new(n.map_publish_rate_hz),
        diag_period: (n.diagnostics_period_s > 0.0)
            .then(|| Duration::from_secs_f64(n.diagnostics_period_s)),
        last_diag: Instant::now(),
        last_diag_counters: Counters::default(),
        progress: options.progress,
        base_progress,
        published_state_ns: None,
    };
    shell.report_progress();

    {
        let odom_stream = odom_sub.async_stream();
        let det_stream = det_sub.async_stream();
        futures::pin_mut!(odom_stream, det_stream, shutdown);
        let mut tick = tokio::time::interval(Duration::from_millis(50));
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        loop {
            tokio::select! {
                _ = &mut shutdown => break,
                Some(r) = odom_stream.next() => {
                    match r {
                        Ok((msg, _)) => {
                            if shell.core.pose_superseded_by(convert::stamp_ns(&msg.header.stamp)) {
                                shell.publish_pose_now();
                            }
                            shell.core.on_odometry(&msg)
                        }
                        Err(e) => shell.core.on_undecodable(&topics.odom, format!("{e:?}")),
                    }
                    shell.after_input();
                }
                Some(r) = det_stream.next() => {
                    let now = shell.now_s();
                    match r {
                        Ok((msg, _)) => shell.core.on_detections(&msg, now),
                        Err(e) => shell.core.on_undecodable(&topics.detections, format!("{e:?}")),
                    }
                    shell.after_input();
                }
                _ = tick.tick() => {
                    let now = shell.now_s();
                    shell.core.on_tick(now);
                    shell.after_input();
                    shell.diagnostics();
                }
            }
        }
    }

    // Final publication: the latched outputs end with the final estimate.
    shell.publish(true);
    shell.report_progress();
    let c = &shell.core;
    let pending = c.queue.pending();
    shell.rosout.info(&format!(
        "{fqn} shutting down: {} landmarks, pose {:?}; {}{}",
        c.filter.landmark_count(),
        c.filter.pose(),
        c.counters.summary_line(),
        if pending > 0 {
            format!("; {pending} detection messages still waited for odometry")
        } else {
            String::new()
        }
    ));
    let summary_core = shell.core;
    let summary = SlamNodeSummary {
        node: fqn,
        topics,
        last_odometry_ns: summary_core.queue.last_odometry().map(|o| o.stamp_ns),
        applied_ns: summary_core.queue.applied_ns(),
        pending_at_shutdown: pending,
        counters: summary_core.counters,
        rejected_by_filter: summary_core.rejected_by_filter,
        filter: summary_core.filter,
        settings,
        clean_shutdown: false,
    };
    if let Some(task) = clock_task {
        task.abort();
    }
    drop(shell.out);
    drop(shell.rosout);
    drop((odom_sub, det_sub));
    let clean = msgs::runtime::shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    Ok(SlamNodeSummary {
        clean_shutdown: clean,
        ..summary
    })
}
