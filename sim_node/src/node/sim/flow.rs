//! How the simulator node never drops a sample: reliable sends that wait while the send
//! window is full, waiting for subscribers before the first sample, and following the
//! stamps of the estimators' outputs (flow control; see the parent module).

use std::time::Duration;

use futures::StreamExt;
use ros2_client::{MessageInfo, Node, Publisher, Subscription, WriteError};
use serde::Serialize;

use ros_runtime::logging::{RateLimitedLog, Rosout};
use ros_runtime::{pubsub, qos, RosArgs, RuntimeError};

use super::SimNodeError;
use crate::node::convert::format_stamp;
use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::SlamState;
use msgs::geometry_msgs::PoseWithCovarianceStamped;

/// The reliable publishers of one node, with `WouldBlock` retries.
pub(in crate::node) struct Out<M: Serialize> {
    pub(in crate::node) publisher: Publisher<M>,
    pub(in crate::node) topic: String,
}

impl<M: Serialize> Out<M> {
    pub(in crate::node) fn new(publisher: Publisher<M>, topic: String) -> Self {
        Out { publisher, topic }
    }

    /// Publishes `msg`, waiting while the send window is full; counts the retries.
    pub(in crate::node) async fn send(
        &self,
        mut msg: M,
        retries: &mut u64,
        warn: &RateLimitedLog,
        rosout: &Rosout,
    ) -> Result<(), SimNodeError> {
        loop {
            match self.publisher.async_publish(msg).await {
                Ok(()) => return Ok(()),
                Err(WriteError::WouldBlock { data }) => {
                    *retries += 1;
                    warn.warn_rosout(rosout, &format!("would-block {}", self.topic), || {
                        format!(
                            "{}: send window full (a subscriber is not acknowledging); \
                             waiting, nothing is dropped",
                            self.topic
                        )
                    });
                    msg = data;
                    tokio::time::sleep(Duration::from_millis(5)).await;
                }
                Err(e) => {
                    return Err(SimNodeError::Publish {
                        topic: self.topic.clone(),
                        reason: e.to_string(),
                    })
                }
            }
        }
    }
}

/// Follows the stamps of one estimator output topic (flow control).
pub(in crate::node) struct StampWatch<M: 'static> {
    pub(in crate::node) topic: String,
    pub(in crate::node) subscription: Subscription<M>,
    stamp_ns: fn(&M) -> i64,
    latest_ns: Option<i64>,
    /// Stamps above this are ignored (`None`: none are): see [`StampWatch::only_up_to`].
    ceiling_ns: Option<i64>,
    /// Wall-clock time (ns since the epoch) the watch was made: messages written before
    /// it (by their DDS source timestamp) are an earlier run's, see [`StampWatch::note`].
    since_ns: i64,
}

impl<M: msgs::RosMessage + serde::de::DeserializeOwned + 'static> StampWatch<M> {
    /// One watch per topic (reliable, keep last `depth`), reading stamps with `stamp_ns`.
    pub(in crate::node) fn subscribe(
        node: &mut Node,
        args: &RosArgs,
        topics: &[String],
        depth: usize,
        stamp_ns: fn(&M) -> i64,
    ) -> Result<Vec<StampWatch<M>>, RuntimeError> {
        topics
            .iter()
            .map(|topic| {
                let (subscription, topic) = pubsub::create_subscription::<M>(
                    node,
                    args,
                    topic,
                    &qos::sensor_reliable(depth),
                )?;
                Ok(StampWatch {
                    topic,
                    subscription,
                    stamp_ns,
                    latest_ns: None,
                    ceiling_ns: None,
                    since_ns: wall_clock_ns(),
                })
            })
            .collect()
    }

    /// From now on, ignore stamps above `ns`, the newest stamp the publishing node has sent
    /// (`i64::MIN` before its first): an estimator's output stamped later cannot answer
    /// this run's data. It comes from an earlier run (a latched topic's history after the
    /// publisher restarted) and would otherwise release the flow control at once.
    pub(in crate::node) fn only_up_to(&mut self, ns: i64) {
        self.ceiling_ns = Some(ns);
    }

    /// Takes the stamp of `msg`, unless it cannot answer this run's data: stamped later
    /// than anything published yet, or written before the watch existed. RustDDS hands a
    /// new reader a latched writer's history even when the reader is volatile, and after
    /// the publishing node restarts that history is the previous run's outputs. (The second
    /// rule compares the writer's clock with ours: across machines it assumes synchronized
    /// clocks, else the first answers of a run are missed and the pacing waits them out.)
    fn note(&mut self, msg: &M, info: &MessageInfo) {
        let ns = (self.stamp_ns)(msg);
        if self.ceiling_ns.is_some_and(|c| ns > c)
            || info
                .source_timestamp()
                .is_some_and(|t| t.to_nanos() < self.since_ns)
        {
            return;
        }
        self.latest_ns = Some(self.latest_ns.map_or(ns, |l| l.max(ns)));
    }

    /// Takes everything queued; returns the latest stamp seen so far.
    pub(in crate::node) fn drain(&mut self) -> Option<i64> {
        while let Ok(Some((msg, info))) = self.subscription.take() {
            self.note(&msg, &info);
        }
        self.latest_ns
    }

    /// Is anybody publishing on the topic (or has anybody)?
    pub(in crate::node) fn active(&mut self, node: &Node) -> bool {
        self.drain().is_some() || node.publisher_count(&self.topic) > 0
    }

    /// Waits until the latest stamp is ≥ `target_ns`; `false` on timeout.
    pub(in crate::node) async fn wait_for(
        &mut self,
        target_ns: i64,
        timeout: Option<Duration>,
    ) -> bool {
        let deadline = timeout.map(|t| tokio::time::Instant::now() + t);
        loop {
            if self.drain().is_some_and(|l| l >= target_ns) {
                return true;
            }
            let slice = Duration::from_millis(50);
            let slice = match deadline {
                Some(d) => {
                    let now = tokio::time::Instant::now();
                    if now >= d {
                        return false;
                    }
                    slice.min(d - now)
                }
                None => slice,
            };
            let msg = {
                let stream = self.subscription.async_stream();
                futures::pin_mut!(stream);
                tokio::time::timeout(slice, stream.next()).await
            };
            if let Ok(Some(Ok((msg, info)))) = msg {
                self.note(&msg, &info);
            }
        }
    }

    /// Waits (if the topic is active) until it reports `target_ns`; returns
    /// `(waited, timed_out)`.
    pub(in crate::node) async fn pace(
        &mut self,
        node: &Node,
        target_ns: i64,
        timeout: Option<Duration>,
    ) -> (bool, bool) {
        if !self.active(node) || self.drain().is_some_and(|l| l >= target_ns) {
            return (false, false);
        }
        (true, !self.wait_for(target_ns, timeout).await)
    }
}

fn wall_clock_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

pub(in crate::node) fn secs(s: f64) -> Option<Duration> {
    (s > 0.0).then(|| Duration::from_secs_f64(s))
}

/// Waits until `publisher` has at least `n` matched subscribers.
pub(in crate::node) async fn wait_for_subscribers<M: Serialize>(
    node: &Node,
    out: &Out<M>,
    n: u64,
    timeout: Option<Duration>,
) -> Result<(), RuntimeError> {
    if n == 0 {
        return Ok(());
    }
    let forever = Duration::from_secs(365 * 24 * 3600);
    let started = tokio::time::Instant::now();
    pubsub::wait_for_subscriber(node, &out.publisher, &out.topic, timeout.unwrap_or(forever))
        .await?;
    // The first match is known; now the count is meaningful (no error log).
    loop {
        if out.publisher.get_subscription_count(node) as u64 >= n {
            return Ok(());
        }
        if let Some(t) = timeout {
            if started.elapsed() >= t {
                return Err(RuntimeError::Timeout {
                    what: format!("{n} subscribers on {}", out.topic),
                    timeout: t,
                });
            }
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The flow control of a publishing node (the simulator or a dataset replay): its
/// estimators' output topics and how long to wait for them.
pub(in crate::node) struct Pacing<'a> {
    pub(in crate::node) node: &'a Node,
    pub(in crate::node) state_watches: &'a mut [StampWatch<SlamState>],
    pub(in crate::node) pose_watches: &'a mut [StampWatch<PoseWithCovarianceStamped>],
    pub(in crate::node) timeout: Option<Duration>,
}

impl Pacing<'_> {
    /// Before the next step: the scan at `last_scan_ns` (if any) must have been applied by
    /// every estimator (the state topics report it), and every pose topic must have reached
    /// `window_ns` (if any). Returns whether it waited; counts the timeouts in `timeouts`.
    pub(in crate::node) async fn before_step(
        &mut self,
        last_scan_ns: Option<i64>,
        window_ns: Option<i64>,
        timeouts: &mut u64,
        warn: &RateLimitedLog,
        rosout: &Rosout,
    ) -> bool {
        let mut waited = false;
        let waited_for = self.timeout.unwrap_or_default();
        let stamp = |ns: i64| format_stamp(Time::from_nanos(ns));
        if let Some(scan_ns) = last_scan_ns {
            for w in self.state_watches.iter_mut() {
                let (w1, t1) = w.pace(self.node, scan_ns, self.timeout).await;
                waited |= w1;
                if t1 {
                    *timeouts += 1;
                    warn.warn_rosout(rosout, &format!("flow {}", w.topic), || {
                        format!(
                            "{} has not reported the scan at t = {} s after {waited_for:?}; going \
                             on (the estimator may refuse it as out of order)",
                            w.topic,
                            stamp(scan_ns),
                        )
                    });
                }
            }
        }
        if let Some(target) = window_ns {
            for w in self.pose_watches.iter_mut() {
                let (w1, t1) = w.pace(self.node, target, self.timeout).await;
                waited |= w1;
                if t1 {
                    *timeouts += 1;
                    warn.warn_rosout(rosout, &format!("flow {}", w.topic), || {
                        format!(
                            "{} has not reached t = {} s after {waited_for:?}; going on (its \
                             subscriber may lose samples if it stays behind by more than \
                             qos_depth)",
                            w.topic,
                            stamp(target),
                        )
                    });
                }
            }
        }
        waited
    }

    /// After the last step at `last_ns`: waits until every estimator has applied the last
    /// scan and reported the last step; returns the topics that did not in time.
    pub(in crate::node) async fn after_run(
        &mut self,
        last_scan_ns: Option<i64>,
        last_ns: i64,
    ) -> Vec<String> {
        let mut behind = Vec::new();
        if let Some(scan_ns) = last_scan_ns {
            for w in self.state_watches.iter_mut() {
                if w.pace(self.node, scan_ns, self.timeout).await.1 {
                    behind.push(w.topic.clone());
                }
            }
        }
        for w in self.pose_watches.iter_mut() {
            if w.pace(self.node, last_ns, self.timeout).await.1 {
                behind.push(w.topic.clone());
            }
        }
        behind
    }
}
