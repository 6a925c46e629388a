//! `mrpt_msgs/ObservationRangeBearing` in: message- and detection-level checks, the sensor
//! mount and noise, and the filter's observations.

use std::collections::HashMap;

use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};

use super::{finite_pose, stamp_ns};
use crate::config::{usable_std, ObservationNoiseStd};
use crate::filter::{Observation, SensorSetup};
use crate::node::diagnostics::DropReason;
use crate::node::tf_buffer::{planar, transform_from_parts, Transform3};
use crate::observation_model::SensorMount;

#[cfg(test)]
mod tests;

/// What [`detections_from_msg`] checks a message against.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionCheck {
    /// The robot's base frame: a message in it needs nothing else (the sensor's offset is
    /// `sensor_pose_on_robot`); a message in another frame needs that frame's pose in it.
    pub base_frame: String,
    /// Messages with more detections are dropped whole.
    pub max_detections: usize,
    /// Used instead of the message's `sensor_std_range` / `sensor_std_yaw` when set.
    pub noise_override: Option<ObservationNoiseStd>,
    /// Used when the message's σ is unusable (not [`usable_std`]: ≤ 0, not finite, or a variance that is not a normal float) and there is no override.
    pub fallback_noise: ObservationNoiseStd,
}

/// One detections message, checked and converted: what the input queue orders against
/// odometry.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionBatch {
    /// Stamp (ns).
    pub stamp_ns: i64,
    /// The detections that passed the checks.
    pub observations: Vec<Observation>,
    /// Mount and noise of the sensor.
    pub sensor: SensorSetup,
}

/// A detections message that passed the message-level checks.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvertedDetections {
    /// What goes to the queue.
    pub batch: DetectionBatch,
    /// Detections left out, by index in `sensed_data`, with the reason.
    pub dropped: Vec<(usize, DropReason)>,
    /// The message's σ was unusable and `fallback_noise` was used.
    pub noise_fallback: bool,
}

fn detection_problem(d: &SingleRangeBearingObservation) -> Option<DropReason> {
    if !(d.range.is_finite() && d.yaw.is_finite() && d.pitch.is_finite()) {
        Some(DropReason::NonFiniteDetection)
    } else if d.range < 0.0 {
        Some(DropReason::NegativeRange)
    } else if d.yaw.abs() > std::f64::consts::PI {
        Some(DropReason::BearingOutOfRange)
    } else if d.id < SingleRangeBearingObservation::INVALID_LANDMARK_ID {
        Some(DropReason::InvalidId)
    } else {
        None
    }
}

/// Checks and converts a detections message in `base_frame`: [`detections_from_msg_in_frame`]
/// without a transform, so any other frame is dropped.
pub fn detections_from_msg(
    msg: &ObservationRangeBearing,
    check: &DetectionCheck,
) -> Result<ConvertedDetections, DropReason> {
    detections_from_msg_in_frame(msg, check, None)
}

/// Checks and converts a detections message; `frame_in_base` is the pose of its
/// `header.frame_id` in `base_frame` (from TF), used when the frame is another one.
///
/// Whole-message drops (`Err`): more than `max_detections` detections, a `header.frame_id`
/// other than `base_frame` without `frame_in_base`, a non-finite or zero-quaternion
/// `sensor_pose_on_robot`. Per-detection drops (listed in [`ConvertedDetections::dropped`],
/// the rest is kept): NaN/∞ range, yaw or pitch, negative range, yaw outside [−π, π],
/// `id < −1`, and every copy of an `id` that occurs more than once in the message.
///
/// `sensor_pose_on_robot` is the sensor's pose in the message's frame. In `base_frame` it
/// gives the [`SensorMount`] directly: x, y and the yaw of its quaternion (z, roll and pitch
/// are ignored: the model is planar). In another frame the mount is `frame_in_base ∘
/// sensor_pose_on_robot`, composed in 3-D, then x, y and yaw of the result
/// ([`planar`]). `yaw` → `bearing_rad`, `range` → `range_m` (pitch is ignored, the range
/// is used as measured), `id` −1 → `None`.
pub fn detections_from_msg_in_frame(
    msg: &ObservationRangeBearing,
    check: &DetectionCheck,
    frame_in_base: Option<&Transform3>,
) -> Result<ConvertedDetections, DropReason> {
    if msg.sensed_data.len() > check.max_detections {
        return Err(DropReason::TooManyDetections);
    }
    let in_base = msg.header.frame_id == check.base_frame;
    if !in_base && frame_in_base.is_none() {
        return Err(DropReason::DetectionUnexpectedFrame);
    }
    let sp = &msg.sensor_pose_on_robot;
    if !finite_pose(sp) {
        return Err(DropReason::BadSensorPose);
    }
    let mount = match frame_in_base.filter(|_| !in_base) {
        None => SensorMount {
            x_m: sp.position.x,
            y_m: sp.position.y,
            yaw_rad: sp.orientation.yaw(),
        },
        Some(frame) => {
            let (p, q) = (&sp.position, &sp.orientation);
            let sensor = transform_from_parts([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
                .ok_or(DropReason::BadSensorPose)?;
            let [x_m, y_m, yaw_rad] = planar(&(frame * sensor));
            SensorMount { x_m, y_m, yaw_rad }
        }
    };
    let (noise, noise_fallback) = match check.noise_override {
        Some(n) => (n, false),
        None if usable_std(msg.sensor_std_range) && usable_std(msg.sensor_std_yaw) => (
            ObservationNoiseStd {
                range_m: msg.sensor_std_range,
                bearing_rad: msg.sensor_std_yaw,
            },
            false,
        ),
        None => (check.fallback_noise, true),
    };

    let mut problems: Vec<Option<DropReason>> =
        msg.sensed_data.iter().map(detection_problem).collect();
    let mut id_count: HashMap<i32, usize> = HashMap::new();
    for (d, p) in msg.sensed_data.iter().zip(&problems) {
        if p.is_none() && d.id >= 0 {
            *id_count.entry(d.id).or_default() += 1;
        }
    }
    for (d, p) in msg.sensed_data.iter().zip(problems.iter_mut()) {
        if p.is_none() && d.id >= 0 && id_count[&d.id] > 1 {
            *p = Some(DropReason::DuplicateId);
        }
    }
    let mut dropped = Vec::new();
    let mut observations = Vec::with_capacity(msg.sensed_data.len());
    for (i, (d, p)) in msg.sensed_data.iter().zip(problems).enumerate() {
        match p {
            Some(reason) => dropped.push((i, reason)),
            None => observations.push(Observation {
                range_m: d.range,
                bearing_rad: d.yaw,
                id: u32::try_from(d.id).ok(),
            }),
        }
    }
    Ok(ConvertedDetections {
        batch: DetectionBatch {
            stamp_ns: stamp_ns(&msg.header.stamp),
            observations,
            sensor: SensorSetup { mount, noise },
        },
        dropped,
        noise_fallback,
    })
}
