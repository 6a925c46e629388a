//! The running node's outputs: what is due for publication after each input, the
//! throttles of the large outputs, diagnostics and progress reports.

use std::time::{Duration, Instant};

use ros2_client::{MessageInfo, Publisher, ReadResult};
use tokio::sync::watch;

use msgs::builtin_interfaces::Time;
use msgs::diagnostic_msgs::DiagnosticArray;
use msgs::ekf_slam_msgs::{Associations, SlamState, UpdateDetails};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use ros2_client::dds::rustdds::DomainParticipant;
use ros_runtime::qos::compat::QosWatch;
use ros_runtime::{RateLimitedLog, RosClock, Rosout};

use super::core::Core;
use super::diagnostics::status::{NodeState, StatusWindow};
use super::diagnostics::{nis_test_line, Counters};
use super::record::NodeRecorder;
use super::{convert, topics, SlamNodeTopics, SlamProgress};

pub(super) struct Outputs {
    pub(super) pose: Publisher<PoseWithCovarianceStamped>,
    pub(super) path: Publisher<Path>,
    pub(super) landmarks: Publisher<MarkerArray>,
    pub(super) state: Publisher<SlamState>,
    pub(super) associations: Publisher<Associations>,
    pub(super) update: Publisher<UpdateDetails>,
    pub(super) tf: Publisher<TFMessage>,
    /// `None` when `diagnostics_rate_hz` is 0.
    pub(super) diagnostics: Option<Publisher<DiagnosticArray>>,
}

/// Wall-clock throttle: `rate_hz = 0` lets everything through.
pub(super) struct Throttle {
    period: Option<Duration>,
    last: Option<Instant>,
}

impl Throttle {
    pub(super) fn new(rate_hz: f64) -> Throttle {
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

pub(super) struct Shell<'a> {
    pub(super) node: &'a ros2_client::Node,
    pub(super) topics: SlamNodeTopics,
    pub(super) core: Core,
    pub(super) out: Outputs,
    pub(super) rosout: Rosout,
    pub(super) limiter: RateLimitedLog,
    pub(super) clock: RosClock,
    pub(super) start: Instant,
    pub(super) path_throttle: Throttle,
    pub(super) map_throttle: Throttle,
    pub(super) diag_period: Option<Duration>,
    pub(super) last_diag: Instant,
    pub(super) last_diag_counters: Counters,
    /// The `/diagnostics` schedule and window (`None` when off); its times are
    /// [`Shell::now_s`].
    pub(super) status: Option<StatusWindow>,
    pub(super) progress: Option<watch::Sender<SlamProgress>>,
    pub(super) base_progress: SlamProgress,
    pub(super) published_state_ns: Option<i64>,
    /// `record_bag`: what the node receives and publishes.
    pub(super) recorder: Option<NodeRecorder>,
    /// The endpoints whose discovered peers are checked for QoS mismatches.
    pub(super) qos_watch: QosWatch,
    pub(super) participant: DomainParticipant,
    pub(super) last_qos_check: Option<Instant>,
    /// Writes that failed, on every output (each also logged, rate-limited).
    pub(super) publish_failures: std::cell::Cell<u64>,
    /// Inputs are processed and outputs published: always, unless a managed node is not
    /// in its `active` state.
    pub(super) active: bool,
    /// The lifecycle state's label of a managed node, for `/diagnostics`.
    pub(super) lifecycle: Option<&'static str>,
}

/// How often discovery is checked for peers whose QoS cannot match.
const QOS_CHECK_PERIOD: Duration = Duration::from_secs(1);

impl Shell<'_> {
    /// Records `msg` on the topic `which` picks, when recording.
    pub(super) fn rec<M: msgs::RosMessage + serde::Serialize>(
        &mut self,
        which: fn(&SlamNodeTopics) -> &String,
        msg: &M,
    ) {
        let Some(r) = self.recorder.as_mut() else {
            return;
        };
        if let Err(e) = r.record(which(&self.topics), msg) {
            self.limiter.warn_rosout(&self.rosout, "record_bag", || {
                format!("recording stopped: {e}")
            });
        }
    }

    pub(super) fn now_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn flush_warnings(&mut self) {
        for (key, msg) in self.core.take_warnings() {
            self.limiter.warn_rosout(&self.rosout, key, || msg);
        }
    }

    fn publish_failed(&self, topic: &str, e: impl std::fmt::Display) {
        self.publish_failures.set(self.publish_failures.get() + 1);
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
    pub(super) fn publish_pose_now(&mut self) {
        if !self.active {
            return;
        }
        let stamp = self.core.estimate_stamp(self.clock.now());
        if self.core.pose_due(stamp, self.now_s(), true) {
            self.publish_pose(stamp);
        }
    }

    fn publish_pose(&mut self, stamp: Time) {
        let pose = self.core.pose_output(stamp);
        self.rec(|t| &t.pose, &pose);
        if let Err(e) = self.out.pose.publish(pose) {
            self.publish_failed(topics::POSE, e);
        }
        if self.core.settings.node.publish_tf {
            if let Some(tf) = self.core.tf_output() {
                self.rec(|t| &t.tf, &tf);
                if let Err(e) = self.out.tf.publish(tf) {
                    self.publish_failed(topics::TF, e);
                }
            }
        }
    }

    /// Publishes what is due (nothing while not active); `force` ignores the throttles
    /// (shutdown).
    pub(super) fn publish(&mut self, force: bool) {
        if !self.active {
            return;
        }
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
            self.rec(|t| &t.path, &path);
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
                self.rec(|t| &t.landmarks, &markers);
                if let Err(e) = self.out.landmarks.publish(markers) {
                    self.publish_failed(topics::LANDMARKS, e);
                }
            }
            if state_due {
                let state = self.core.state_output(stamp);
                self.rec(|t| &t.state, &state);
                if let Err(e) = self.out.state.publish(state) {
                    self.publish_failed(topics::STATE, e);
                } else {
                    self.published_state_ns = Some(stamp.to_nanos());
                }
            }
        }
    }

    /// Takes parameters changed at run time: the throttles and the filter's tunables.
    pub(super) fn apply_settings(&mut self, settings: super::params::SlamNodeSettings) {
        let n = &settings.node;
        self.path_throttle = Throttle::new(n.path_publish_rate_hz);
        self.map_throttle = Throttle::new(n.map_publish_rate_hz);
        if let Err(e) = self.core.retune(settings) {
            self.rosout
                .warn(&format!("a parameter change could not be applied: {e}"));
        }
    }

    /// Warns once about each discovered peer whose QoS keeps it from matching.
    pub(super) fn check_qos(&mut self) {
        if self
            .last_qos_check
            .is_some_and(|t| t.elapsed() < QOS_CHECK_PERIOD)
        {
            return;
        }
        self.last_qos_check = Some(Instant::now());
        for w in self.qos_watch.check(&self.participant) {
            self.rosout.warn(&w);
        }
    }

    pub(super) fn diagnostics(&mut self) {
        self.check_qos();
        let Some(period) = self.diag_period else {
            return;
        };
        if self.last_diag.elapsed() >= period && self.core.counters != self.last_diag_counters {
            self.last_diag = Instant::now();
            self.last_diag_counters = self.core.counters.clone();
            self.rosout.info(&format!(
                "{} landmarks; {}; {}",
                self.core.filter.landmark_count(),
                self.core.counters.summary_line(),
                nis_test_line(self.core.nis_test.as_ref())
            ));
        }
    }

    /// Publishes `/diagnostics` when due; on every tick otherwise notes when odometry
    /// arrived.
    pub(super) fn publish_status(&mut self) {
        let now_s = self.now_s();
        let Some(window) = self.status.as_mut() else {
            return;
        };
        let c = &mut self.core;
        if !window.due(now_s) {
            window.observe(&c.counters, now_s);
            return;
        }
        let state = NodeState {
            now: self.clock.now(),
            counters: &c.counters,
            newest_odometry_ns: c.queue.last_odometry().map(|o| o.stamp_ns),
            newest_detections_ns: c.newest_detections_ns,
            pending_detections: c.queue.pending(),
            max_pending_detections: c.settings.node.max_pending_detections,
            max_detection_backlog: c.settings.node.max_detection_backlog,
            paused: c.paused,
            lifecycle: self.lifecycle,
            landmarks: c.filter.landmark_count(),
            update_times: c.update_times.take(),
            nis_test: c.nis_test.as_ref(),
            rejected_by_filter: &c.rejected_by_filter,
        };
        let array = window.build(&state, now_s);
        self.rec(|t| &t.diagnostics, &array);
        if let Some(p) = &self.out.diagnostics {
            if let Err(e) = p.publish(array) {
                self.publish_failed(topics::DIAGNOSTICS, e);
            }
        }
    }

    pub(super) fn report_progress(&self) {
        if let Some(tx) = &self.progress {
            let p = SlamProgress {
                last_odometry_ns: self.core.queue.last_odometry().map(|o| o.stamp_ns),
                applied_ns: self.core.queue.applied_ns(),
                pending_detections: self.core.queue.pending(),
                landmarks: self.core.filter.landmark_count(),
                counters: self.core.counters.clone(),
                published_state_ns: self.published_state_ns,
                associations_readers: self.node.subscription_count(&self.topics.associations),
                ..self.base_progress.clone()
            };
            tx.send_replace(p);
        }
    }

    /// One sample of the odometry subscription: applied at once (it is cheap).
    pub(super) fn on_odometry_sample(&mut self, r: ReadResult<(Odometry, MessageInfo)>) {
        if !self.active {
            self.core.counters.ignored_while_inactive += 1;
            return;
        }
        match r {
            Ok((msg, _)) => {
                self.rec(|t| &t.odom, &msg);
                if self
                    .core
                    .pose_superseded_by(convert::stamp_ns(&msg.header.stamp))
                {
                    self.publish_pose_now();
                }
                self.core.on_odometry(&msg)
            }
            Err(e) => self
                .core
                .on_undecodable(&self.topics.odom, format!("{e:?}")),
        }
        self.after_input();
    }

    /// One sample of the detections subscription: it joins the backlog (the overload rule
    /// of [`super::core`]), to be applied by [`Shell::apply_backlogged`].
    pub(super) fn on_detections_sample(
        &mut self,
        r: ReadResult<(ObservationRangeBearing, MessageInfo)>,
    ) {
        if !self.active {
            self.core.counters.ignored_while_inactive += 1;
            return;
        }
        let now = self.now_s();
        match r {
            Ok((msg, _)) => {
                self.rec(|t| &t.detections, &msg);
                self.core.receive_detections(msg, now);
            }
            Err(e) => self
                .core
                .on_undecodable(&self.topics.detections, format!("{e:?}")),
        }
        self.flush_warnings();
    }

    /// Applies the oldest backlogged detections message, then publishes what is due.
    pub(super) fn apply_backlogged(&mut self) {
        if self.core.apply_backlogged() {
            self.after_input();
        }
    }

    pub(super) fn after_input(&mut self) {
        self.flush_warnings();
        // One per applied scan, before the pose and state that include it; only while
        // somebody listens (nothing is replayed on a volatile topic anyway).
        let scans = self.core.take_associations();
        if self.active && !scans.is_empty() && self.wanted(&self.topics.associations) {
            for a in scans {
                self.rec(|t| &t.associations, &a);
                if let Err(e) = self.out.associations.publish(a) {
                    self.publish_failed(topics::ASSOCIATIONS, e);
                }
            }
        }
        let updates = self.core.take_updates();
        if self.active && !updates.is_empty() {
            for u in updates {
                if let Err(e) = self.out.update.publish(u) {
                    self.publish_failed(topics::UPDATE, e);
                }
            }
        }
        // The filter inspects the next updates only while somebody listens, so that the
        // update path costs nothing otherwise; a new reader gets the scans from the next one.
        let inspect = self.active && self.wanted(&self.topics.update);
        self.core.set_inspection(inspect);
        self.publish(false);
        self.report_progress();
    }
}
