//! The node's logic without DDS: messages in, filter calls, messages out. The async shell
//! ([`super::run_slam_node`]) only moves messages between DDS and this.
//!
//! # Overload
//!
//! A scan update costs O(n²) in the map size, odometry O(1); when updates take longer than
//! the scan period, detection messages pile up. The rule, applied by the live node's loop
//! (and by [`super::offline::OfflineSlamNode`] when its caller says a message arrived
//! while the node was busy):
//!
//! * every detections message the subscription has received joins a **backlog** at once
//!   ([`Core::receive_detections`]), so that none is left in the DDS reader, whose history
//!   would overwrite the oldest without a trace;
//! * the backlog holds at most `max_detection_backlog` messages (default 100): beyond,
//!   the **oldest are dropped** and counted as
//!   [`DropReason::DetectionOverload`] (a rate-limited warning, the `/diagnostics` drops);
//! * before each update the node takes **all odometry** that has arrived
//!   ([`Core::apply_backlogged`] is called after it), so the prediction and the published
//!   pose keep the odometry rate as far as updates let them; a backlogged message whose
//!   stamp is then more than `max_detection_latency_s` behind the odometry is dropped as
//!   [`DropReason::DetectionTooOld`] before its update is computed, which bounds the
//!   latency of an overloaded node's corrections; a newer one is applied late, with its
//!   sensor mount moved back along the motion since its stamp (see [`super::input_queue`]).
//!
//! What this does not do: an update, once started, runs to its end on the node's loop, so
//! odometry that arrives during it waits in the reader (`odom_qos_depth`, 1000 messages)
//! for as long as that one update takes, and so do detections (`detections_qos_depth`,
//! 1000). A message is lost without a count only when more than that depth arrives during
//! a single update (at 1 kHz, an update of over a second). A node that keeps up never has more than the message
//! being applied in the backlog, and applies exactly what it did without the rule.

use std::collections::{BTreeMap, VecDeque};
use std::time::Instant;

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::{Associations, SlamState, UpdateDetails};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;

use super::convert::{self, DetectionCheck, MarkerStyle, PathBuffer};
use super::diagnostics::status::UpdateTimes;
use super::diagnostics::{Counters, DropReason};
use super::input_queue::{InputQueue, OdometrySource, QueueConfig, QueueError, Release, Step};
use super::params::SlamNodeSettings;
use super::tf_buffer::TfBuffer;
use super::FilterEvent;
use crate::filter::{EkfSlam, FilterError, NisTest, ObservationOutcome};

mod time_jump;
pub(crate) use time_jump::{TimeJumpRule, TimeStep};

/// A warning for the rate-limited log: `(key, message)`; the key of a drop is
/// [`DropReason::as_str`].
pub(crate) type Warning = (&'static str, String);

fn fmt_stamp(ns: i64) -> String {
    format!(
        "{}.{:09}",
        ns.div_euclid(1_000_000_000),
        ns.rem_euclid(1_000_000_000)
    )
}

/// How long a prediction-only pose change waits for a detection at the same stamp before
/// it is published anyway (s). Checked on the node's 50 ms tick.
pub const POSE_SETTLE_S: f64 = 0.02;

/// An input held by the time-jump rule.
enum HeldInput {
    Odometry(Box<Odometry>),
    Detections(ObservationRangeBearing, f64),
}

/// Filter, ordering queue, counters and output state.
pub(crate) struct Core {
    pub settings: SlamNodeSettings,
    pub filter: EkfSlam,
    pub queue: InputQueue,
    pub counters: Counters,
    /// Filter rejections by reason (`RejectReason::as_str`), e.g. `missing_id`.
    pub rejected_by_filter: BTreeMap<&'static str, u64>,
    /// The filter's windowed NIS test after the last applied scan.
    pub nis_test: Option<NisTest>,
    /// Wall time of the filter's update calls, for `/diagnostics` only (it takes them).
    pub update_times: UpdateTimes,
    /// Stamp (ns) of the newest detections message the queue accepted.
    pub newest_detections_ns: Option<i64>,
    check: DetectionCheck,
    path: PathBuffer,
    marker_count: usize,
    /// Whether the last `slam/landmarks` carried bearing-only hypotheses.
    hypotheses_shown: bool,
    /// The estimate changed since the last pose publication.
    pub pose_dirty: bool,
    /// Estimate stamp (ns) at which the last scan was applied.
    scan_at_ns: Option<i64>,
    /// Stamp (ns) of the last `slam/pose` and map → odom published.
    last_pose_ns: Option<i64>,
    /// When (monotonic s) the unpublished pose change was first seen.
    pose_pending_since_s: Option<f64>,
    /// The path changed since its last publication.
    pub path_dirty: bool,
    /// The map changed since the last `slam/landmarks` publication.
    pub markers_dirty: bool,
    /// The state changed since the last `slam/state` publication.
    pub state_dirty: bool,
    warnings: Vec<Warning>,
    events: Option<tokio::sync::mpsc::UnboundedSender<FilterEvent>>,
    /// `slam/associations` of the scans applied since the last `take_associations`.
    associations: Vec<Associations>,
    /// `slam/update` of the scans applied since the last `take_updates` (only while
    /// inspecting).
    updates: Vec<UpdateDetails>,
    /// The filter records each update's inspection (someone listens on `slam/update`).
    inspecting: bool,
    /// Detections are ignored (counted) while paused; odometry still moves the estimate.
    pub paused: bool,
    /// `/tf_static` and `/tf`: the pose of a detection's frame in `base_frame`.
    pub tf: TfBuffer,
    /// Detects jumps back in time of the input stamps.
    time_jump: TimeJumpRule,
    /// The input the rule holds.
    held: Option<HeldInput>,
    /// Detection messages received and not yet applied, oldest first, with their arrival
    /// times (see the module documentation: overload).
    backlog: VecDeque<(ObservationRangeBearing, f64)>,
}

fn queue_config(settings: &SlamNodeSettings) -> QueueConfig {
    let n = &settings.node;
    QueueConfig {
        source: n.odometry_source,
        model: settings.filter.motion_model,
        max_pending: n.max_pending_detections,
        max_wait_s: n.max_detection_wait_s,
        max_latency_s: n.max_detection_latency_s,
    }
}

impl Core {
    pub fn new(
        settings: SlamNodeSettings,
        events: Option<tokio::sync::mpsc::UnboundedSender<FilterEvent>>,
    ) -> Result<Core, FilterError> {
        let n = &settings.node;
        let mut filter = EkfSlam::new(&settings.filter, n.initial_pose)?;
        filter.set_map_fixed(n.localization_only);
        let queue = InputQueue::new(queue_config(&settings));
        let check = DetectionCheck {
            base_frame: n.base_frame.clone(),
            max_detections: n.max_detections_per_message,
            noise_override: n.sensor_noise_override,
            fallback_noise: settings.filter.observation_noise_std,
        };
        let path = PathBuffer::new(n.path_max_length);
        let time_jump = TimeJumpRule::new(n.time_jump_reset_s);
        Ok(Core {
            settings,
            filter,
            queue,
            counters: Counters::default(),
            rejected_by_filter: BTreeMap::new(),
            nis_test: None,
            update_times: UpdateTimes::default(),
            newest_detections_ns: None,
            check,
            path,
            marker_count: 0,
            hypotheses_shown: false,
            pose_dirty: false,
            scan_at_ns: None,
            last_pose_ns: None,
            pose_pending_since_s: None,
            path_dirty: false,
            markers_dirty: false,
            state_dirty: false,
            warnings: Vec::new(),
            events,
            associations: Vec::new(),
            updates: Vec::new(),
            inspecting: false,
            paused: false,
            tf: TfBuffer::default(),
            time_jump,
            held: None,
            backlog: VecDeque::new(),
        })
    }

    /// A new core for `settings` (a managed node's configure and cleanup): a new filter,
    /// queue and path; what the node has counted and the transforms it knows are kept.
    pub fn rebuilt(&self, settings: SlamNodeSettings) -> Result<Core, FilterError> {
        let mut core = Core::new(settings, self.events.clone())?;
        core.counters = self.counters.clone();
        core.rejected_by_filter = self.rejected_by_filter.clone();
        core.tf = self.tf.clone();
        core.set_inspection(self.inspecting);
        Ok(core)
    }

    /// Takes settings changed at run time (only the keys of `params::runtime::RUNTIME`
    /// differ): the filter's noise and gates, the fallback sensor noise.
    pub fn retune(&mut self, settings: SlamNodeSettings) -> Result<(), FilterError> {
        self.filter.retune(&settings.filter)?;
        self.check.fallback_noise = settings.filter.observation_noise_std;
        self.settings = settings;
        Ok(())
    }

    /// Starts over: an empty map at `initial_pose`, and the next odometry sets the time
    /// origin again (no prediction across the reset). Counters keep counting, and no stamp
    /// already published goes out again. Returns what was cleared.
    pub fn reset(&mut self) -> Result<String, String> {
        let filter = EkfSlam::new(&self.settings.filter, self.settings.node.initial_pose)
            .map_err(|e| format!("reset failed, the estimate is unchanged: {e}"))?;
        let landmarks = self.filter.landmark_count();
        let pending = self.queue.pending();
        self.filter = filter;
        self.filter
            .set_map_fixed(self.settings.node.localization_only);
        self.filter.set_inspection(self.inspecting);
        self.queue = InputQueue::new(queue_config(&self.settings));
        self.path = PathBuffer::new(self.settings.node.path_max_length);
        self.nis_test = None;
        self.scan_at_ns = None;
        self.pose_pending_since_s = None;
        self.associations.clear();
        self.updates.clear();
        self.pose_dirty = true;
        self.path_dirty = true;
        self.markers_dirty = true;
        self.state_dirty = true;
        Ok(format!(
            "reset: {landmarks} landmarks and {pending} pending detection messages cleared; \
             the estimate restarts at initial_pose {:?} with the next odometry",
            self.settings.node.initial_pose
        ))
    }

    /// Runs an input's stamp through the time-jump rule; `true` = process the input now
    /// (after whatever the rule released), `false` = it is held.
    fn admit(&mut self, stamp_ns: i64, hold: impl FnOnce() -> HeldInput) -> bool {
        let newest = self.time_jump.newest_ns;
        match self.time_jump.observe(stamp_ns) {
            TimeStep::Take => {}
            TimeStep::Hold => {
                self.held = Some(hold());
                return false;
            }
            TimeStep::Release => self.replay_held(),
            TimeStep::Jump(back_ns) => {
                self.start_over_after_jump(back_ns, newest);
                self.replay_held();
            }
        }
        true
    }

    fn replay_held(&mut self) {
        match self.held.take() {
            Some(HeldInput::Odometry(m)) => self.process_odometry(&m),
            Some(HeldInput::Detections(m, now_s)) => self.process_detections(&m, now_s),
            None => {}
        }
    }

    /// Time jumped back `back_ns` from `newest_ns`: start over as `~/reset` does. Unlike
    /// `~/reset`, the outputs' stamps restart too: the new run's stamps are older than the
    /// ones published, and suppressing them would silence the node.
    fn start_over_after_jump(&mut self, back_ns: i64, newest_ns: Option<i64>) {
        let cleared = match self.reset() {
            Ok(m) => m,
            Err(e) => {
                self.warnings.push(("time_jump", e));
                return;
            }
        };
        self.last_pose_ns = None;
        self.newest_detections_ns = None;
        self.counters.time_jump_resets += 1;
        let newest = newest_ns.unwrap_or_default();
        self.warnings.push((
            "time_jump",
            format!(
                "time jumped back {:.3} s (input stamped {} after {}; time_jump_reset_s = {}): \
                 {cleared}",
                back_ns as f64 * 1e-9,
                fmt_stamp(newest - back_ns),
                fmt_stamp(newest),
                self.settings.node.time_jump_reset_s
            ),
        ));
    }

    /// Writes the map to `filename` (`~/save_map`; the format of [`crate::map_file`]).
    pub fn save_map(&self, filename: &str) -> Result<String, String> {
        if filename.is_empty() {
            return Err("no filename given".into());
        }
        let map = self.filter.map_file(&self.settings.node.map_frame);
        map.write(std::path::Path::new(filename))?;
        Ok(format!("saved {} landmarks to {filename}", map.len()))
    }

    /// Replaces the map with the one in `filename` (`~/load_map`), keeping the robot's pose;
    /// refused (map unchanged) when the file cannot be read, is not a valid map, or is in
    /// another frame than `map_frame`.
    pub fn load_map(&mut self, filename: &str) -> Result<String, String> {
        let map = crate::map_file::MapFile::read(std::path::Path::new(filename))?;
        let frame = &self.settings.node.map_frame;
        if &map.frame != frame {
            return Err(format!(
                "{filename}: the map is in frame `{}`, this node's map_frame is `{frame}`",
                map.frame
            ));
        }
        let n = self
            .filter
            .load_map(&map)
            .map_err(|e| format!("{filename}: {e}"))?;
        self.associations.clear();
        self.pose_dirty = self.has_time();
        self.markers_dirty = true;
        self.state_dirty = true;
        Ok(format!("loaded {n} landmarks from {filename}"))
    }

    /// Puts the robot at the pose of `msg` (`/initialpose`, `~/set_pose`), keeping the map;
    /// refused (state unchanged) when it is not in `map_frame`, not finite, or its
    /// covariance is not symmetric PSD.
    pub fn set_pose(&mut self, msg: &PoseWithCovarianceStamped) -> Result<String, String> {
        let (pose, cov) = convert::planar_pose_from_msg(msg, &self.settings.node.map_frame)?;
        self.filter
            .set_pose(pose, &cov)
            .map_err(|e| format!("pose refused: {e}"))?;
        self.pose_dirty = self.has_time();
        self.path_dirty = true;
        self.markers_dirty = true;
        self.state_dirty = true;
        Ok(format!(
            "pose set to x {:.3} m, y {:.3} m, θ {:.4} rad in `{}` (σ {:.3} m, {:.3} m, {:.4} \
             rad); the map is kept",
            pose[0],
            pose[1],
            pose[2],
            self.settings.node.map_frame,
            cov[(0, 0)].sqrt(),
            cov[(1, 1)].sqrt(),
            cov[(2, 2)].sqrt()
        ))
    }

    /// Pauses (`true`) or resumes mapping: while paused, detection messages are counted and
    /// ignored, and odometry keeps the pose estimate going.
    pub fn set_paused(&mut self, paused: bool) -> Result<String, String> {
        match (self.paused, paused) {
            (true, true) => Err("already paused".into()),
            (false, false) => Err("not paused".into()),
            (false, true) => {
                self.paused = true;
                Ok(
                    "paused: detections are ignored until resume; odometry still moves the \
                    estimate"
                        .into(),
                )
            }
            (true, false) => {
                self.paused = false;
                Ok("resumed: detections are applied again".into())
            }
        }
    }

    fn drop_msg(&mut self, reason: DropReason, detail: String) {
        self.counters.drop(reason);
        self.warnings.push((reason.as_str(), detail));
    }

    /// `slam/associations` of the scans applied since the last call, in order.
    pub fn take_associations(&mut self) -> Vec<Associations> {
        std::mem::take(&mut self.associations)
    }

    /// Turns the filter's per-update inspection (`slam/update`) on or off; off, the update
    /// path records nothing.
    pub fn set_inspection(&mut self, on: bool) {
        if on != self.inspecting {
            self.inspecting = on;
            self.filter.set_inspection(on);
            if !on {
                self.updates.clear();
            }
        }
    }

    /// `slam/update` of the scans applied since the last call, in order.
    pub fn take_updates(&mut self) -> Vec<UpdateDetails> {
        std::mem::take(&mut self.updates)
    }

    /// Warnings produced since the last call.
    pub fn take_warnings(&mut self) -> Vec<Warning> {
        std::mem::take(&mut self.warnings)
    }

    /// A message that could not be decoded.
    pub fn on_undecodable(&mut self, topic: &str, error: String) {
        self.drop_msg(
            DropReason::Undecodable,
            format!("dropped a message on {topic} that could not be decoded: {error}"),
        );
    }

    /// One odometry message.
    pub fn on_odometry(&mut self, msg: &Odometry) {
        if self.settings.node.odometry_source != OdometrySource::Tf
            && !self.admit(convert::stamp_ns(&msg.header.stamp), || {
                HeldInput::Odometry(Box::new(msg.clone()))
            })
        {
            return;
        }
        self.process_odometry(msg);
    }

    fn process_odometry(&mut self, msg: &Odometry) {
        self.counters.odometry_received += 1;
        let n = &self.settings.node;
        if n.odometry_source == OdometrySource::Tf {
            self.warnings.push((
                "odometry_topic_ignored",
                format!(
                    "ignored a message on the odometry topic: odometry_source is tf (the \
                     {} → {} transform on /tf)",
                    n.odom_frame, n.base_frame
                ),
            ));
            return;
        }
        let sample = match convert::odometry_from_msg(msg, &n.odom_frame, &n.base_frame) {
            Ok(s) => s,
            Err(reason) => {
                let detail = match reason {
                    DropReason::OdometryUnexpectedFrame => format!(
                        "dropped odometry: frames `{}` → `{}`, expected `{}` → `{}`",
                        msg.header.frame_id, msg.child_frame_id, n.odom_frame, n.base_frame
                    ),
                    _ => "dropped odometry: non-finite pose/twist or zero quaternion".to_owned(),
                };
                self.drop_msg(reason, detail);
                return;
            }
        };
        self.accept_odometry(sample);
    }

    fn accept_odometry(&mut self, sample: convert::OdometrySample) {
        match self.queue.push_odometry(sample) {
            Ok(steps) => {
                self.counters.odometry_accepted += 1;
                self.apply(steps);
                self.pose_dirty = true;
            }
            Err(e) => self.queue_error(e),
        }
    }

    /// A detections message received at `now_s` (monotonic seconds) that waits for
    /// [`Core::apply_backlogged`]: the overload rule of the module documentation. Beyond
    /// `max_detection_backlog` waiting messages the oldest are dropped.
    pub fn receive_detections(&mut self, msg: ObservationRangeBearing, now_s: f64) {
        self.backlog.push_back((msg, now_s));
        let max = self.settings.node.max_detection_backlog.max(1);
        while self.backlog.len() > max {
            let Some((old, _)) = self.backlog.pop_front() else {
                break;
            };
            self.counters.detection_messages_received += 1;
            self.drop_msg(
                DropReason::DetectionOverload,
                format!(
                    "dropped the detections at {}: more than max_detection_backlog = {max} \
                     messages waited while the filter was busy (the oldest go first)",
                    fmt_stamp(convert::stamp_ns(&old.header.stamp))
                ),
            );
        }
        let waiting = self.backlog.len() as u64;
        self.counters.backlog_high_water = self.counters.backlog_high_water.max(waiting);
    }

    /// Applies the oldest message of the backlog ([`Core::receive_detections`]) as
    /// [`Core::on_detections`] does; `false` when none waits.
    pub fn apply_backlogged(&mut self) -> bool {
        let Some((msg, now_s)) = self.backlog.pop_front() else {
            return false;
        };
        self.on_detections(&msg, now_s);
        true
    }

    /// Detection messages in the backlog.
    pub fn backlog(&self) -> usize {
        self.backlog.len()
    }

    /// One detections message, received at `now_s` (monotonic seconds).
    pub fn on_detections(&mut self, msg: &ObservationRangeBearing, now_s: f64) {
        if !self.admit(convert::stamp_ns(&msg.header.stamp), || {
            HeldInput::Detections(msg.clone(), now_s)
        }) {
            return;
        }
        self.process_detections(msg, now_s);
    }

    fn process_detections(&mut self, msg: &ObservationRangeBearing, now_s: f64) {
        self.counters.detection_messages_received += 1;
        if self.paused {
            self.counters.ignored_while_paused += 1;
            return;
        }
        let frame = &msg.header.frame_id;
        let use_tf = self.settings.node.use_tf_for_detections && *frame != self.check.base_frame;
        let frame_in_base = use_tf.then(|| {
            let stamp = convert::stamp_ns(&msg.header.stamp);
            self.tf.lookup(&self.check.base_frame, frame, stamp)
        });
        let converted = match convert::detections_from_msg_in_frame(
            msg,
            &self.check,
            frame_in_base.as_ref().and_then(|r| r.as_ref().ok()),
        ) {
            Ok(c) => c,
            Err(reason) => {
                let detail = match reason {
                    DropReason::TooManyDetections => format!(
                        "dropped a detections message with {} detections (more than \
                         max_detections_per_message = {})",
                        msg.sensed_data.len(),
                        self.check.max_detections
                    ),
                    DropReason::DetectionUnexpectedFrame => match frame_in_base {
                        Some(Err(e)) => format!(
                            "dropped detections in frame `{frame}` at {}: no transform {} → \
                             {frame} on /tf_static or /tf ({e})",
                            fmt_stamp(convert::stamp_ns(&msg.header.stamp)),
                            self.check.base_frame
                        ),
                        _ => format!(
                            "dropped detections in frame `{frame}`: expected `{}` (the \
                             sensor's offset goes in sensor_pose_on_robot; \
                             use_tf_for_detections is off)",
                            self.check.base_frame
                        ),
                    },
                    _ => "dropped detections: sensor_pose_on_robot is not finite or has a zero \
                          quaternion"
                        .to_owned(),
                };
                self.drop_msg(reason, detail);
                return;
            }
        };
        for &(i, reason) in &converted.dropped {
            self.counters.drop(reason);
            let d = &msg.sensed_data[i];
            self.warnings.push((
                reason.as_str(),
                format!(
                    "dropped detection {i} (range {}, yaw {}, pitch {}, id {}) at {}: {}",
                    d.range,
                    d.yaw,
                    d.pitch,
                    d.id,
                    fmt_stamp(converted.batch.stamp_ns),
                    reason
                ),
            ));
        }
        if converted.noise_fallback {
            self.counters.sensor_noise_fallbacks += 1;
            self.warnings.push((
                "sensor_noise_fallback",
                format!(
                    "detections message has unusable sensor_std_range/sensor_std_yaw ({}, {}); \
                     using observation_noise_std",
                    msg.sensor_std_range, msg.sensor_std_yaw
                ),
            ));
        }
        let stamp_ns = converted.batch.stamp_ns;
        match self.queue.push_detections(converted.batch, now_s) {
            Ok(steps) => {
                self.newest_detections_ns = self.newest_detections_ns.max(Some(stamp_ns));
                let pending = self.queue.pending() as u64;
                self.counters.pending_high_water = self.counters.pending_high_water.max(pending);
                self.apply(steps)
            }
            Err(e) => self.queue_error(e),
        }
    }

    /// One `TFMessage` from `/tf_static` (`is_static`) or `/tf`.
    pub fn on_tf(&mut self, msg: &TFMessage, is_static: bool) {
        match is_static {
            true => self.counters.static_transform_messages += 1,
            false => self.counters.transform_messages += 1,
        }
        for e in self.tf.insert_msg(msg, is_static) {
            let topic = if is_static { "/tf_static" } else { "/tf" };
            self.warnings.push((
                "bad_transform",
                format!("ignored a transform on {topic}: {e}"),
            ));
        }
        if !is_static && self.settings.node.odometry_source == OdometrySource::Tf {
            for sample in convert::odometry_from_tf(
                msg,
                &self.settings.node.odom_frame,
                &self.settings.node.base_frame,
            ) {
                self.counters.odometry_received += 1;
                self.accept_odometry(sample);
            }
        }
    }

    /// Timeouts of pending detections.
    pub fn on_tick(&mut self, now_s: f64) {
        let steps = self.queue.poll(now_s);
        self.apply(steps);
    }

    fn queue_error(&mut self, e: QueueError) {
        let reason = match e {
            QueueError::OdometryStampNotIncreasing { .. } => DropReason::OdometryStampNotIncreasing,
            QueueError::DetectionStampBackwards { .. } => DropReason::DetectionStampBackwards,
            QueueError::DetectionTooOld { .. } => DropReason::DetectionTooOld,
        };
        self.drop_msg(reason, format!("dropped: {e}"));
    }

    fn apply(&mut self, steps: Vec<Step>) {
        for step in steps {
            match step {
                Step::Predict {
                    from_ns,
                    to_ns,
                    input,
                } => match self.filter.predict(&input) {
                    Ok(()) => {
                        self.counters.predictions += 1;
                        self.pose_dirty = true;
                        if let Some(tx) = &self.events {
                            let _ = tx.send(FilterEvent::Predicted {
                                from_ns,
                                to_ns,
                                input,
                            });
                        }
                    }
                    Err(e) => self.drop_msg(
                        DropReason::FilterError,
                        format!(
                            "the filter refused the motion {input:?} from {} to {}: {e}",
                            fmt_stamp(from_ns),
                            fmt_stamp(to_ns)
                        ),
                    ),
                },
                Step::Update { batch, release } => {
                    let started = Instant::now();
                    let result = self.filter.update_with(&batch.observations, &batch.sensor);
                    self.update_times.record(started.elapsed());
                    match result {
                        Ok(report) => {
                            self.counters.detection_messages_applied += 1;
                            self.counters.detections_applied += batch.observations.len() as u64;
                            match release {
                                Release::InOrder => {}
                                Release::Late => self.counters.applied_late += 1,
                                Release::Timeout | Release::Overflow => {
                                    self.counters.applied_without_odometry += 1
                                }
                            }
                            self.nis_test = report.nis_test.or(self.nis_test);
                            for o in &report.outcomes {
                                if let ObservationOutcome::Rejected { reason } = o {
                                    *self.rejected_by_filter.entry(reason.as_str()).or_default() +=
                                        1;
                                }
                            }
                            self.associations.push(convert::associations_msg(
                                &report,
                                self.filter.map_events(),
                                Time::from_nanos(batch.stamp_ns),
                                &self.settings.node.map_frame,
                            ));
                            // Only for slam/update: an offline caller that turned the
                            // filter's inspection on itself takes it from the filter.
                            let ins = self.inspecting.then(|| self.filter.take_inspection());
                            if let Some(ins) = ins.flatten() {
                                let estimator = crate::config::Estimator {
                                    jacobians: self.settings.filter.jacobians,
                                    update_iterations: self.settings.filter.update_iterations,
                                };
                                self.updates.push(convert::update_details_msg(
                                    &ins,
                                    &estimator.label(),
                                    Time::from_nanos(batch.stamp_ns),
                                    &self.settings.node.map_frame,
                                ));
                            }
                            self.pose_dirty = true;
                            self.scan_at_ns = Some(self.estimate_stamp(Time::ZERO).to_nanos());
                            self.markers_dirty = true;
                            self.state_dirty = true;
                            if let Some(tx) = &self.events {
                                let _ = tx.send(FilterEvent::Updated {
                                    stamp_ns: batch.stamp_ns,
                                    observations: batch.observations,
                                    release,
                                    report,
                                });
                            }
                        }
                        Err(e) => self.drop_msg(
                            DropReason::FilterError,
                            format!(
                                "the filter refused the detections at {}: {e}",
                                fmt_stamp(batch.stamp_ns)
                            ),
                        ),
                    }
                }
            }
        }
    }

    /// Whether the estimate has a stamp of its own (odometry arrived since the start or
    /// the last reset). Before that a pose would go out stamped with the node's clock, and
    /// every pose of data stamped earlier (a replayed recording) would then be suppressed
    /// as older: a pose set or a map loaded before any data goes out with the first
    /// odometry instead.
    fn has_time(&self) -> bool {
        self.queue.last_odometry().is_some() || self.queue.applied_ns().is_some()
    }

    /// The time the estimate refers to: the last odometry's stamp (the motion is integrated
    /// up to it), else the last applied detection's, else `fallback`.
    pub fn estimate_stamp(&self, fallback: Time) -> Time {
        match (self.queue.last_odometry(), self.queue.applied_ns()) {
            (Some(o), _) => Time::from_nanos(o.stamp_ns),
            (None, Some(a)) => Time::from_nanos(a),
            (None, None) => fallback,
        }
    }

    /// Whether `slam/pose` and map → odom are due now for the estimate at `stamp`.
    ///
    /// Each stamp goes out once, with the final estimate at it: tf2 listeners drop a
    /// transform whose stamp they already hold (`TF_REPEATED_DATA`), so publishing the
    /// prediction and then the correction at one stamp would lose the correction. A change
    /// is due when a scan was applied at `stamp` (its correction is in), when `force`, or once
    /// it has waited [`POSE_SETTLE_S`] (a prediction-only step; the next odometry also
    /// flushes it, see [`Core::pose_superseded_by`]). A change at a stamp already published
    /// (a late detection) goes out with the next stamp.
    pub fn pose_due(&mut self, stamp: Time, now_s: f64, force: bool) -> bool {
        if !self.pose_dirty {
            return false;
        }
        if self
            .last_pose_ns
            .is_some_and(|last| stamp.to_nanos() <= last)
        {
            return false;
        }
        let since = *self.pose_pending_since_s.get_or_insert(now_s);
        force || self.scan_at_ns == Some(stamp.to_nanos()) || now_s - since >= POSE_SETTLE_S
    }

    /// An odometry message stamped `stamp_ns` is about to be applied: the pending pose at
    /// the current stamp is final (no detection can join it any more without being late)
    /// and must go out before the estimate moves on.
    pub fn pose_superseded_by(&self, stamp_ns: i64) -> bool {
        self.pose_dirty
            && self
                .queue
                .last_odometry()
                .is_some_and(|o| o.stamp_ns < stamp_ns)
    }

    /// `slam/pose`, and appends it to the path.
    pub fn pose_output(&mut self, stamp: Time) -> PoseWithCovarianceStamped {
        let frame = &self.settings.node.map_frame;
        self.path.push(stamp, frame, self.filter.pose());
        self.path_dirty = true;
        self.pose_dirty = false;
        self.pose_pending_since_s = None;
        self.last_pose_ns = Some(stamp.to_nanos());
        convert::pose_msg(&self.filter, stamp, frame)
    }

    /// `/tf` map → odom, once odometry is known.
    pub fn tf_output(&self) -> Option<TFMessage> {
        let o = self.queue.last_odometry()?;
        let n = &self.settings.node;
        let t = convert::map_to_odom(self.filter.pose(), o.pose);
        Some(convert::tf_message(
            Time::from_nanos(o.stamp_ns),
            &n.map_frame,
            &n.odom_frame,
            t,
        ))
    }

    /// `slam/path`.
    pub fn path_output(&mut self) -> Path {
        self.path_dirty = false;
        self.path.to_msg(&self.settings.node.map_frame)
    }

    /// `slam/landmarks`.
    pub fn markers_output(&mut self, stamp: Time) -> MarkerArray {
        let n = &self.settings.node;
        let landmarks: Vec<_> = self.filter.landmarks().collect();
        let style = MarkerStyle {
            max_labels: n.max_landmark_labels,
            ellipse_segments: n.ellipse_segments,
            ellipse_point_budget: n.ellipse_point_budget,
        };
        let mut markers =
            convert::landmark_markers(&landmarks, stamp, &n.map_frame, &style, self.marker_count);
        self.marker_count = landmarks.len();
        let hypotheses = self.filter.hypotheses();
        markers.markers.extend(convert::hypothesis_markers(
            &hypotheses,
            stamp,
            &n.map_frame,
            &style,
            self.hypotheses_shown,
        ));
        self.hypotheses_shown = !hypotheses.is_empty();
        self.markers_dirty = false;
        markers
    }

    /// `slam/state`.
    pub fn state_output(&mut self, stamp: Time) -> SlamState {
        let n = &self.settings.node;
        self.state_dirty = false;
        convert::slam_state(
            &self.filter,
            stamp,
            &n.map_frame,
            n.state_full_covariance_max_landmarks,
        )
    }
}

#[cfg(test)]
mod tests;
