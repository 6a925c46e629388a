//! The replay's messages, step by step, as plain data: no DDS, no async, no pacing. The
//! replay node publishes exactly this sequence ([`super::run_replay_node`]), and a bag
//! export writes it, so both carry the same messages in the same order.

use msgs::builtin_interfaces::Time;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry as OdometryMsg;
use msgs::tf2_msgs::TFMessage;

use super::ReplayInput;
use crate::dataset::{DatasetError, DatasetSource};
use crate::node::convert::{self, DeadReckoning, Frames};

/// The messages of one step of the replay, or of its origin (the window's start).
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayFrame {
    /// 0 for the origin, `k` for step `k` of the window.
    pub step: u64,
    /// Seconds after the window's start (the step's end).
    pub time_s: f64,
    /// The dataset's clock at that instant (every message's stamp).
    pub stamp: Time,
    /// `odom`: the dead reckoning and the command over the step (zero twist at the origin).
    pub odom: OdometryMsg,
    /// `landmark_detections`, when a camera frame ends the step and some of its
    /// detections pass the image-edge gate.
    pub detections: Option<ObservationRangeBearing>,
    /// `/tf` (`odom` → `base_link`), after every step; none at the origin.
    pub tf: Option<TFMessage>,
}

/// One message of a [`ReplayFrame`], in publishing order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplayMessage<'a> {
    /// `/clock`, before the step's other messages.
    Clock(Time),
    /// `odom`.
    Odometry(&'a OdometryMsg),
    /// `landmark_detections`.
    Detections(&'a ObservationRangeBearing),
    /// `/tf`.
    Tf(&'a TFMessage),
}

impl ReplayFrame {
    /// The frame's messages in the order the replay publishes them: `/clock`, `odom`,
    /// `landmark_detections` (if any), `/tf` (if any).
    pub fn messages(&self) -> impl Iterator<Item = ReplayMessage<'_>> {
        [
            Some(ReplayMessage::Clock(self.stamp)),
            Some(ReplayMessage::Odometry(&self.odom)),
            self.detections.as_ref().map(ReplayMessage::Detections),
            self.tf.as_ref().map(ReplayMessage::Tf),
        ]
        .into_iter()
        .flatten()
    }

    /// The number of landmark detections published in this frame.
    pub fn detection_count(&self) -> usize {
        self.detections.as_ref().map_or(0, |d| d.sensed_data.len())
    }
}

/// The replay of `input` as [`ReplayFrame`]s: the origin, then one frame per step.
#[derive(Debug, Clone)]
pub struct ReplayMessages<'a> {
    input: &'a ReplayInput,
    source: DatasetSource<'a>,
    frames: Frames,
    dr: DeadReckoning,
    max_range_m: f64,
    next_step: u64,
}

impl<'a> ReplayMessages<'a> {
    /// The replay of `input` with the node's frame names `frames`.
    pub fn new(input: &'a ReplayInput, frames: Frames) -> Result<Self, DatasetError> {
        let source = DatasetSource::new(&input.log, input.window)?;
        // The detections' maximum range is the longest landmark range in the whole log.
        let max_range_m = input
            .log
            .scans
            .iter()
            .flat_map(|s| s.landmarks.iter().map(|d| d.range_m))
            .fold(0.0, f64::max);
        Ok(ReplayMessages {
            input,
            source,
            frames,
            dr: DeadReckoning::new([0.0; 3], input.odometry_noise_std),
            max_range_m,
            next_step: 0,
        })
    }

    /// The window's start on the dataset's clock, ns (the origin's stamp).
    pub fn start_ns(&self) -> i64 {
        self.source.start_ns()
    }

    /// The number of steps of the window (frames after the origin).
    pub fn total_steps(&self) -> u64 {
        self.source.clone().count() as u64
    }
}

impl Iterator for ReplayMessages<'_> {
    type Item = ReplayFrame;

    fn next(&mut self) -> Option<ReplayFrame> {
        if self.next_step == 0 {
            self.next_step = 1;
            let stamp = Time::from_nanos(self.source.start_ns());
            return Some(ReplayFrame {
                step: 0,
                time_s: 0.0,
                stamp,
                odom: convert::odometry_msg(stamp, &self.frames, &self.dr, 0.0, 0.0),
                detections: None,
                tf: None,
            });
        }
        let step = self.source.next()?;
        let k = self.next_step;
        self.next_step += 1;
        let stamp = Time::from_nanos(step.stamp_ns);
        self.dr.advance(&step.odometry);
        let (v, w) = (step.odometry.v_mps, step.odometry.omega_radps);
        let odom = convert::odometry_msg(stamp, &self.frames, &self.dr, v, w);
        let detections = step
            .usable_scan(self.input.max_abs_bearing_rad)
            .filter(|(scan, _)| !scan.detections.is_empty())
            .map(|(scan, _)| {
                convert::range_bearing_msg(
                    stamp,
                    &self.frames,
                    &scan,
                    [0.0, self.max_range_m],
                    self.input.sensor_noise_std,
                )
            });
        let tf = Some(convert::odom_tf_msg(stamp, &self.frames, &self.dr));
        Some(ReplayFrame {
            step: k,
            time_s: step.time_s,
            stamp,
            odom,
            detections,
            tf,
        })
    }
}
