//! The node's logic driven by recorded messages instead of subscriptions: what
//! `ekf-slam run --bag` runs. Every message goes through the very checks, conversions
//! and stamp ordering of the live node (its `Core`), so a recording replayed here makes
//! the filter calls the node made when it received the same messages.

use tokio::sync::mpsc;

use std::collections::BTreeMap;

use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry;
use msgs::tf2_msgs::TFMessage;

use super::core::Core;
use super::diagnostics::Counters;
use super::params::{self, SlamNodeSettings};
use super::{FilterEvent, SlamNodeError, SlamNodeOptions};
use crate::filter::EkfSlam;

/// A slam node without DDS: feed it odometry and detections in the order they were
/// received, read the filter and its calls.
pub struct OfflineSlamNode {
    core: Core,
    events: mpsc::UnboundedReceiver<FilterEvent>,
}

impl OfflineSlamNode {
    /// The node with the settings `options` resolve to (defaults < the program's values <
    /// params files < `-p`), as [`run_slam_node`](super::run_slam_node) would resolve them.
    pub fn new(options: &SlamNodeOptions) -> Result<OfflineSlamNode, SlamNodeError> {
        let args = &options.args;
        let identity =
            args.node_identity(&options.default_node_name, &options.default_namespace)?;
        let (settings, _) =
            params::resolve_settings(args, &identity.fully_qualified_name(), &options.params)?;
        Ok(Self::with_settings(settings)?)
    }

    /// The node with resolved settings.
    pub fn with_settings(
        settings: SlamNodeSettings,
    ) -> Result<OfflineSlamNode, crate::filter::FilterError> {
        let (tx, events) = mpsc::unbounded_channel();
        Ok(OfflineSlamNode {
            core: Core::new(settings, Some(tx))?,
            events,
        })
    }

    /// One odometry message.
    pub fn on_odometry(&mut self, msg: &Odometry) {
        self.core.on_odometry(msg);
    }

    /// One detections message, received at `now_s` (seconds on any monotonic clock, e.g.
    /// a recording's receive time: detections wait for covering odometry against it).
    pub fn on_detections(&mut self, msg: &ObservationRangeBearing, now_s: f64) {
        self.core.on_detections(msg, now_s);
    }

    /// A detections message that arrived at `now_s` while the node was busy with an update:
    /// it waits in the node's backlog until [`Self::apply_backlogged`], and beyond
    /// `max_detection_backlog` waiting messages the oldest are dropped (the live node's
    /// overload rule). [`Self::on_detections`] is a message that found the node idle.
    pub fn receive_detections(&mut self, msg: ObservationRangeBearing, now_s: f64) {
        self.core.receive_detections(msg, now_s);
    }

    /// The node is free again: applies the oldest backlogged message, as the live node
    /// does after taking the odometry that arrived meanwhile; `false` when none waits.
    pub fn apply_backlogged(&mut self) -> bool {
        self.core.apply_backlogged()
    }

    /// Detection messages in the backlog.
    pub fn backlog(&self) -> usize {
        self.core.backlog()
    }

    /// One `TFMessage` from `/tf_static` (`is_static`) or `/tf`.
    pub fn on_tf(&mut self, msg: &TFMessage, is_static: bool) {
        self.core.on_tf(msg, is_static);
    }

    /// A message on `topic` whose bytes could not be decoded (counted as
    /// [`DropReason::Undecodable`](super::diagnostics::DropReason::Undecodable)).
    pub fn on_undecodable(&mut self, topic: &str, error: String) {
        self.core.on_undecodable(topic, error);
    }

    /// A pose from `initialpose` or `~/set_pose`: the service's answer (`Err` = refused,
    /// state unchanged).
    pub fn set_pose(&mut self, msg: &PoseWithCovarianceStamped) -> Result<String, String> {
        self.core.set_pose(msg)
    }

    /// `~/reset`.
    pub fn reset(&mut self) -> Result<String, String> {
        self.core.reset()
    }

    /// `~/pause` (`true`) or `~/resume` (`false`).
    pub fn set_paused(&mut self, paused: bool) -> Result<String, String> {
        self.core.set_paused(paused)
    }

    /// Settings changed at run time (`~/set_parameters`, as accepted by
    /// [`RuntimeParams`](super::params::runtime::RuntimeParams)).
    pub fn retune(&mut self, settings: SlamNodeSettings) -> Result<(), crate::filter::FilterError> {
        self.core.retune(settings)
    }

    /// Time passed without input (`now_s` as for [`Self::on_detections`]): releases
    /// detections that waited longer than `max_detection_wait_s`.
    pub fn on_tick(&mut self, now_s: f64) {
        self.core.on_tick(now_s);
    }

    /// The filter calls made since the last call, in order.
    pub fn take_events(&mut self) -> Vec<FilterEvent> {
        std::iter::from_fn(|| self.events.try_recv().ok()).collect()
    }

    /// The filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.core.filter
    }

    /// Records the inspection of every scan update from now on
    /// ([`EkfSlam::set_inspection`]).
    pub fn set_inspection(&mut self, on: bool) {
        self.core.filter.set_inspection(on);
    }

    /// The inspection of the last scan update, taken out.
    pub fn take_inspection(&mut self) -> Option<crate::filter::inspect::UpdateInspection> {
        self.core.filter.take_inspection()
    }

    /// The settings in force.
    pub fn settings(&self) -> &SlamNodeSettings {
        &self.core.settings
    }

    /// Input counters (drops by reason, applied messages).
    pub fn counters(&self) -> &Counters {
        &self.core.counters
    }

    /// Detection messages still waiting for covering odometry.
    pub fn pending_detections(&self) -> usize {
        self.core.queue.pending()
    }

    /// Filter rejections of single detections by reason (`RejectReason::as_str`).
    pub fn rejected_by_filter(&self) -> &BTreeMap<&'static str, u64> {
        &self.core.rejected_by_filter
    }

    /// As [`Self::take_warnings`], each with the key the live node rate-limits it under
    /// (a [`DropReason::as_str`](super::diagnostics::DropReason::as_str) for drops).
    pub fn take_keyed_warnings(&mut self) -> Vec<(&'static str, String)> {
        self.core.take_warnings()
    }

    /// The warnings the live node would have logged, since the last call.
    pub fn take_warnings(&mut self) -> Vec<String> {
        self.core
            .take_warnings()
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    }
}
