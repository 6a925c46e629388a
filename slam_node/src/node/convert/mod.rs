//! Pure conversions between ROS messages and the filter's types (no DDS, no clock).
//!
//! * In: [`detections_from_msg`] (`mrpt_msgs/ObservationRangeBearing` → checked
//!   [`Observation`](crate::filter::Observation)s + [`SensorSetup`](crate::filter::SensorSetup)),
//!   [`odometry_from_msg`] (`nav_msgs/Odometry` → [`OdometrySample`]), and the motion of an
//!   interval from a twist, [`motion_input_from_twist`]. Anything unusable becomes a
//!   [`DropReason`](super::diagnostics::DropReason).
//! * Out: [`pose_msg`] (`PoseWithCovarianceStamped`), [`PathBuffer`] (`nav_msgs/Path`),
//!   [`landmark_markers`] (`MarkerArray`), [`slam_state`] (`ekf_slam_msgs/SlamState`),
//!   [`map_to_odom`] / [`tf_message`] (`/tf`), [`associations_msg`]
//!   (`ekf_slam_msgs/Associations`), [`update_details_msg`] (`ekf_slam_msgs/UpdateDetails`,
//!   from the filter's inspection).
//!
//! One module per direction and message family: `detections`, `odometry` (in), `pose`
//! (pose, path, TF), `markers`, `state` (joint state, associations), `update_details`.
//!
//! ## Pose covariance (6×6, row-major, x y z rotX rotY rotZ)
//!
//! The filter's 3×3 `[x, y, θ]` covariance goes to rows/columns 0, 1, 5. The robot is
//! planar, so z, roll and pitch are *known* (zero), not unknown: like robot_localization in
//! `two_d_mode` — which fuses z = roll = pitch = 0 as measurements with variance 1e-6 — we
//! publish [`PLANAR_VARIANCE`] = 1e-6 on those diagonal entries and zero cross terms. A large
//! value would claim the height is unknown (and make downstream fusion ignore our 2-D
//! estimate's certainty about it); an exact zero makes the matrix singular, which
//! robot_localization and other consumers reject or patch.
//! See `pose` for the code.

mod detections;
mod markers;
mod odometry;
mod pose;
mod state;
mod update_details;

use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::Pose;

pub use detections::{
    detections_from_msg, detections_from_msg_in_frame, ConvertedDetections, DetectionBatch,
    DetectionCheck,
};
pub use markers::{
    ellipse_mahalanobis_sq, ellipse_points, ellipse_segments_for, hypothesis_markers,
    landmark_markers, MarkerStyle, NS_ELLIPSES, NS_HYPOTHESES, NS_HYPOTHESIS_ELLIPSES, NS_LABELS,
    NS_MEANS,
};
pub use odometry::{motion_input_from_twist, odometry_from_msg, odometry_from_tf, OdometrySample};
pub use pose::{
    map_to_odom, planar_covariance, planar_pose_from_msg, pose_covariance_6x6, pose_msg,
    tf_message, PathBuffer, PLANAR_VARIANCE,
};
pub use state::{associations_msg, slam_state};
pub use update_details::update_details_msg;

/// A ROS time as integer nanoseconds.
pub fn stamp_ns(t: &Time) -> i64 {
    t.to_nanos()
}

/// Every coordinate finite and the quaternion not zero.
pub(crate) fn finite_pose(p: &Pose) -> bool {
    let q = &p.orientation;
    [p.position.x, p.position.y, p.position.z, q.x, q.y, q.z, q.w]
        .iter()
        .all(|v| v.is_finite())
        && (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) > 1e-12
}

/// A filter that has seen one motion and one scan of two landmarks (IDs 10 and 3).
#[cfg(test)]
fn test_filter() -> crate::filter::EkfSlam {
    let cfg = crate::node::params::default_filter_config();
    let mut f = crate::filter::EkfSlam::new(&cfg, [1.0, 2.0, 0.5]).unwrap();
    f.predict(&crate::motion_model::MotionInput::Odometry {
        ds_m: 0.5,
        dtheta_rad: 0.1,
        dt_s: 1.0,
    })
    .unwrap();
    f.update(&[
        crate::filter::Observation {
            range_m: 2.0,
            bearing_rad: 0.3,
            id: Some(10),
        },
        crate::filter::Observation {
            range_m: 3.0,
            bearing_rad: -0.6,
            id: Some(3),
        },
    ])
    .unwrap();
    f
}
