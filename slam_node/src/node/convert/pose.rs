//! The pose estimate out: `geometry_msgs/PoseWithCovarianceStamped` (covariance layout in
//! the parent module's documentation), `nav_msgs/Path`, and `map → odom` on `/tf`.

use std::collections::VecDeque;

use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{
    Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion, Transform,
    TransformStamped, Vector3,
};
use msgs::nav_msgs::Path;
use msgs::std_msgs::Header;
use msgs::tf2_msgs::TFMessage;
use nalgebra::Matrix3;

use crate::filter::EkfSlam;
use slam_math::se2;

#[cfg(test)]
mod tests;

/// Variance published for z, roll and pitch (see the module documentation).
pub const PLANAR_VARIANCE: f64 = 1e-6;

/// The 6×6 row-major pose covariance (x y z rotX rotY rotZ) of a planar `[x, y, θ]`
/// covariance: rows/columns 0, 1, 5, and [`PLANAR_VARIANCE`] for z, roll, pitch.
pub fn pose_covariance_6x6(p: &Matrix3<f64>) -> [f64; 36] {
    const AT: [usize; 3] = [0, 1, 5];
    let mut out = [0.0; 36];
    for i in 0..3 {
        for j in 0..3 {
            out[AT[i] * 6 + AT[j]] = p[(i, j)];
        }
    }
    for k in [2, 3, 4] {
        out[k * 6 + k] = PLANAR_VARIANCE;
    }
    out
}

/// The planar `[x, y, θ]` covariance of a 6×6 row-major pose covariance: the inverse of
/// [`pose_covariance_6x6`] (z, roll and pitch are ignored).
pub fn planar_covariance(c: &[f64; 36]) -> Matrix3<f64> {
    const AT: [usize; 3] = [0, 1, 5];
    Matrix3::from_fn(|i, j| c[AT[i] * 6 + AT[j]])
}

/// A pose given to the node (`/initialpose`, `~/set_pose`) as `([x, y, θ], covariance)`,
/// if it is in `frame` and finite; otherwise why not.
pub fn planar_pose_from_msg(
    msg: &PoseWithCovarianceStamped,
    frame: &str,
) -> Result<([f64; 3], Matrix3<f64>), String> {
    if msg.header.frame_id != frame {
        return Err(format!(
            "pose in frame `{}`, expected `{frame}`",
            msg.header.frame_id
        ));
    }
    let p = &msg.pose.pose;
    if !super::finite_pose(p) {
        return Err("the pose is not finite or its quaternion is zero".into());
    }
    Ok((
        [p.position.x, p.position.y, p.orientation.yaw()],
        planar_covariance(&msg.pose.covariance),
    ))
}

/// The robot pose estimate as `geometry_msgs/PoseWithCovarianceStamped` in `frame`.
pub fn pose_msg(filter: &EkfSlam, stamp: Time, frame: &str) -> PoseWithCovarianceStamped {
    let [x, y, theta] = filter.pose();
    PoseWithCovarianceStamped {
        header: Header::new(stamp, frame),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(x, y, theta),
            covariance: pose_covariance_6x6(&filter.pose_covariance()),
        },
    }
}

/// The last `max_len` estimated poses, for `nav_msgs/Path`.
#[derive(Debug, Clone)]
pub struct PathBuffer {
    max_len: usize,
    poses: VecDeque<PoseStamped>,
}

impl PathBuffer {
    /// An empty path keeping at most `max_len` (≥ 1) poses.
    pub fn new(max_len: usize) -> PathBuffer {
        PathBuffer {
            max_len: max_len.max(1),
            poses: VecDeque::new(),
        }
    }

    /// Appends a pose (dropping the oldest beyond `max_len`); a pose with the same stamp as
    /// the last one replaces it.
    pub fn push(&mut self, stamp: Time, frame: &str, pose: [f64; 3]) {
        let p = PoseStamped {
            header: Header::new(stamp, frame),
            pose: Pose::from_xy_yaw(pose[0], pose[1], pose[2]),
        };
        if self.poses.back().is_some_and(|b| b.header.stamp == stamp) {
            self.poses.pop_back();
        }
        self.poses.push_back(p);
        while self.poses.len() > self.max_len {
            self.poses.pop_front();
        }
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// No pose yet?
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// The message, stamped with the newest pose's stamp.
    pub fn to_msg(&self, frame: &str) -> Path {
        let stamp = self.poses.back().map_or(Time::ZERO, |p| p.header.stamp);
        Path {
            header: Header::new(stamp, frame),
            poses: self.poses.iter().cloned().collect(),
        }
    }
}

/// REP-105 `map → odom` from the estimated `map → base` pose and the odometry's
/// `odom → base` pose at the same time: `T_map_odom = T_map_base · T_odom_base⁻¹`.
pub fn map_to_odom(map_base: [f64; 3], odom_base: [f64; 3]) -> [f64; 3] {
    se2::compose(map_base, se2::inverse(odom_base))
}

/// A `/tf` message with the one transform `parent → child` = `pose`.
pub fn tf_message(stamp: Time, parent: &str, child: &str, pose: [f64; 3]) -> TFMessage {
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(stamp, parent),
            child_frame_id: child.to_owned(),
            transform: Transform {
                translation: Vector3::new(pose[0], pose[1], 0.0),
                rotation: Quaternion::from_yaw(pose[2]),
            },
        }],
    }
}
