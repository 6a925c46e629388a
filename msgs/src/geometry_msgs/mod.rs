//! `geometry_msgs`: points, vectors, quaternions, poses, twists and transforms.

mod covariance;
mod primitives;

pub use covariance::{PoseWithCovariance, PoseWithCovarianceStamped, TwistWithCovariance};
pub use primitives::{
    Point, Pose, PoseStamped, Quaternion, Transform, TransformStamped, Twist, Vector3,
};
