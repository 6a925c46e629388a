//! Why input was dropped, and the counters the node keeps about it.
//!
//! Every rejected input has a [`DropReason`]. The node logs one rate-limited `/rosout`
//! warning per reason (the key of its [`ros_runtime::RateLimitedLog`] is
//! [`DropReason::as_str`]) and counts it in [`Counters`], which it reports
//!
//! * in a periodic `info` line (`diagnostics_period_s`, only when something changed), which
//!   also carries the filter's windowed NIS test ([`nis_test_line`]),
//! * in the final [`crate::node::SlamNodeSummary`] and the live [`crate::node::SlamProgress`],
//! * on `/diagnostics` ([`status`]), with the input rates and the filter's health.

use std::collections::BTreeMap;
use std::fmt;

use crate::filter::{NisTest, NisVerdict};

/// What made the node drop a message or a single detection. Nothing dropped reaches the
/// filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DropReason {
    /// Odometry: a non-finite pose, orientation or twist value, or a zero quaternion.
    OdometryNonFinite,
    /// Odometry: `header.frame_id` is not `odom_frame` or `child_frame_id` is not `base_frame`.
    OdometryUnexpectedFrame,
    /// Odometry: stamp not after the previous odometry's stamp.
    OdometryStampNotIncreasing,
    /// Detections: more than `max_detections_per_message` in one message.
    TooManyDetections,
    /// Detections: `header.frame_id` is not `base_frame`, and no transform `base_frame →
    /// frame_id` is known at the stamp (or `use_tf_for_detections` is off).
    DetectionUnexpectedFrame,
    /// Detections: `sensor_pose_on_robot` is not finite or its quaternion is zero.
    BadSensorPose,
    /// Detections: stamp older than the last detection already applied to the filter.
    DetectionStampBackwards,
    /// Detections: arrived more than `max_detection_latency_s` behind the odometry.
    DetectionTooOld,
    /// Detections: more than `max_detection_backlog` messages waited while the filter was
    /// busy with an update; the oldest were dropped (the node's overload rule, documented
    /// in its `core` module and the README's `max_detection_backlog`).
    DetectionOverload,
    /// One detection: range or bearing (or pitch) is NaN or ∞.
    NonFiniteDetection,
    /// One detection: negative range.
    NegativeRange,
    /// One detection: bearing (`yaw`) outside [−π, π].
    BearingOutOfRange,
    /// One detection: `id` below −1 (−1 means "unknown").
    InvalidId,
    /// Detections: the same `id` more than once in one message (all copies are dropped).
    DuplicateId,
    /// The filter refused the input (numerical failure); its state is unchanged.
    FilterError,
    /// A message whose bytes could not be decoded as its type.
    Undecodable,
}

impl DropReason {
    /// Every reason, in a fixed order.
    pub const ALL: [DropReason; 16] = [
        DropReason::OdometryNonFinite,
        DropReason::OdometryUnexpectedFrame,
        DropReason::OdometryStampNotIncreasing,
        DropReason::TooManyDetections,
        DropReason::DetectionUnexpectedFrame,
        DropReason::BadSensorPose,
        DropReason::DetectionStampBackwards,
        DropReason::DetectionTooOld,
        DropReason::DetectionOverload,
        DropReason::NonFiniteDetection,
        DropReason::NegativeRange,
        DropReason::BearingOutOfRange,
        DropReason::InvalidId,
        DropReason::DuplicateId,
        DropReason::FilterError,
        DropReason::Undecodable,
    ];

    /// Short snake_case name (log keys, counter names).
    pub fn as_str(self) -> &'static str {
        match self {
            DropReason::OdometryNonFinite => "odometry_non_finite",
            DropReason::OdometryUnexpectedFrame => "odometry_unexpected_frame",
            DropReason::OdometryStampNotIncreasing => "odometry_stamp_not_increasing",
            DropReason::TooManyDetections => "too_many_detections",
            DropReason::DetectionUnexpectedFrame => "detection_unexpected_frame",
            DropReason::BadSensorPose => "bad_sensor_pose",
            DropReason::DetectionStampBackwards => "detection_stamp_backwards",
            DropReason::DetectionTooOld => "detection_too_old",
            DropReason::DetectionOverload => "detection_overload",
            DropReason::NonFiniteDetection => "non_finite_detection",
            DropReason::NegativeRange => "negative_range",
            DropReason::BearingOutOfRange => "bearing_out_of_range",
            DropReason::InvalidId => "invalid_id",
            DropReason::DuplicateId => "duplicate_id",
            DropReason::FilterError => "filter_error",
            DropReason::Undecodable => "undecodable",
        }
    }

    /// Does this reason drop a whole message (rather than one detection of it)?
    pub fn is_whole_message(self) -> bool {
        !matches!(
            self,
            DropReason::NonFiniteDetection
                | DropReason::NegativeRange
                | DropReason::BearingOutOfRange
                | DropReason::InvalidId
                | DropReason::DuplicateId
        )
    }
}

impl fmt::Display for DropReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What the node has done with its input so far.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Counters {
    /// Odometry messages received (valid or not).
    pub odometry_received: u64,
    /// Odometry messages that reached the queue (the first one only sets the time origin).
    pub odometry_accepted: u64,
    /// Detection messages received (valid or not).
    pub detection_messages_received: u64,
    /// Detection messages applied to the filter (possibly with some detections removed).
    pub detection_messages_applied: u64,
    /// Single detections passed to the filter.
    pub detections_applied: u64,
    /// Detection messages applied before odometry covering their stamp had arrived
    /// (`max_detection_wait_s` ran out or the pending buffer was full): applied at the
    /// estimate of the last odometry.
    pub applied_without_odometry: u64,
    /// Detection messages that arrived after newer odometry and were applied with their
    /// sensor mount moved back along the motion since their stamp.
    pub applied_late: u64,
    /// Detection messages whose own sensor σ was unusable (≤ 0, not finite, or squaring to 0 or ∞), so the
    /// filter's `observation_noise_std` was used instead.
    pub sensor_noise_fallbacks: u64,
    /// Prediction steps run (one odometry interval may be split at detection stamps).
    pub predictions: u64,
    /// Detection messages ignored because mapping was paused (`~/pause`).
    pub ignored_while_paused: u64,
    /// Input messages (odometry, detections, `/tf`, `initialpose`) dropped because the
    /// managed node was not active (`managed: true`); `/tf_static` is kept meanwhile.
    pub ignored_while_inactive: u64,
    /// `TFMessage`s received on `/tf_static` (with `use_tf_for_detections`).
    pub static_transform_messages: u64,
    /// `TFMessage`s received on `/tf` (with `use_tf_for_detections`; the node's own map →
    /// odom among them).
    pub transform_messages: u64,
    /// Filter resets because an input's stamp jumped back in time (`time_jump_reset_s`).
    pub time_jump_resets: u64,
    /// The most detection messages that ever waited in the stamp-ordering buffer at once
    /// (bounded by `max_pending_detections`).
    pub pending_high_water: u64,
    /// The most detection messages that ever waited at once while the filter was busy
    /// (bounded by `max_detection_backlog`).
    pub backlog_high_water: u64,
    /// Drops per reason (messages for whole-message reasons, detections otherwise).
    pub dropped: BTreeMap<DropReason, u64>,
}

impl Counters {
    /// Counts one drop.
    pub fn drop(&mut self, reason: DropReason) {
        self.drop_n(reason, 1);
    }

    /// Counts `n` drops.
    pub fn drop_n(&mut self, reason: DropReason, n: u64) {
        if n > 0 {
            *self.dropped.entry(reason).or_default() += n;
        }
    }

    /// Drops for `reason` so far.
    pub fn dropped(&self, reason: DropReason) -> u64 {
        self.dropped.get(&reason).copied().unwrap_or(0)
    }

    /// All drops, whatever the reason.
    pub fn dropped_total(&self) -> u64 {
        self.dropped.values().sum()
    }

    /// One line for the log, e.g.
    /// `odometry 120/121, detections 30/31 messages (88 detections), dropped: negative_range=2`.
    pub fn summary_line(&self) -> String {
        let mut line = format!(
            "odometry {}/{} accepted, detection messages {}/{} applied ({} detections, {} late, \
             {} without odometry, {} with fallback noise), {} predictions",
            self.odometry_accepted,
            self.odometry_received,
            self.detection_messages_applied,
            self.detection_messages_received,
            self.detections_applied,
            self.applied_late,
            self.applied_without_odometry,
            self.sensor_noise_fallbacks,
            self.predictions,
        );
        if self.ignored_while_paused > 0 {
            line.push_str(&format!(
                ", {} detection messages ignored while paused",
                self.ignored_while_paused
            ));
        }
        if self.ignored_while_inactive > 0 {
            line.push_str(&format!(
                ", {} input messages ignored while not active",
                self.ignored_while_inactive
            ));
        }
        if self.time_jump_resets > 0 {
            line.push_str(&format!(", {} time-jump resets", self.time_jump_resets));
        }
        if self.dropped.is_empty() {
            line.push_str(", nothing dropped");
        } else {
            line.push_str(", dropped:");
            for (reason, n) in &self.dropped {
                line.push_str(&format!(" {reason}={n}"));
            }
        }
        line
    }
}

/// The windowed NIS test for the periodic status line, e.g. `NIS window: overconfident
/// (Σ NIS 312.4 > 87.2, 60 dof over 30 scans)`.
pub fn nis_test_line(test: Option<&NisTest>) -> String {
    let Some(t) = test else {
        return "NIS window: nothing fused yet".into();
    };
    let relation = match t.verdict {
        NisVerdict::Overconfident => format!("> {:.1}", t.upper),
        NisVerdict::Pessimistic => format!("< {:.1}", t.lower),
        NisVerdict::Consistent => format!("in [{:.1}, {:.1}]", t.lower, t.upper),
    };
    format!(
        "NIS window: {} (Σ NIS {:.1} {relation}, {} dof over {} scans)",
        t.verdict.as_str(),
        t.nis_sum,
        t.dof,
        t.scans
    )
}

pub mod status;

#[cfg(test)]
mod tests;
