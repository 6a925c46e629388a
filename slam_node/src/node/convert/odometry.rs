//! `nav_msgs/Odometry` (or the `odom → base` transform on `/tf`) in, and the motion input of
//! an interval from a measured twist.

use msgs::nav_msgs::Odometry;
use msgs::tf2_msgs::TFMessage;

use super::{finite_pose, stamp_ns};
use crate::config::MotionModelKind;
use crate::motion_model::MotionInput;
use crate::node::diagnostics::DropReason;

#[cfg(test)]
mod tests;

/// One odometry message, reduced to what the input queue needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySample {
    /// Stamp (ns).
    pub stamp_ns: i64,
    /// Pose `[x, y, yaw]` in the odometry frame.
    pub pose: [f64; 3],
    /// `twist.linear.x` (m/s).
    pub v_mps: f64,
    /// `twist.angular.z` (rad/s).
    pub omega_radps: f64,
}

/// Checks and converts an odometry message: `header.frame_id` must be `odom_frame`,
/// `child_frame_id` `base_frame`; the pose (position, quaternion), `twist.linear.x` and
/// `twist.angular.z` must be finite and the quaternion non-zero.
pub fn odometry_from_msg(
    msg: &Odometry,
    odom_frame: &str,
    base_frame: &str,
) -> Result<OdometrySample, DropReason> {
    if msg.header.frame_id != odom_frame || msg.child_frame_id != base_frame {
        return Err(DropReason::OdometryUnexpectedFrame);
    }
    let pose = &msg.pose.pose;
    let twist = &msg.twist.twist;
    if !(finite_pose(pose) && twist.linear.x.is_finite() && twist.angular.z.is_finite()) {
        return Err(DropReason::OdometryNonFinite);
    }
    Ok(OdometrySample {
        stamp_ns: stamp_ns(&msg.header.stamp),
        pose: [pose.position.x, pose.position.y, pose.orientation.yaw()],
        v_mps: twist.linear.x,
        omega_radps: twist.angular.z,
    })
}

/// The `odom_frame → base_frame` transforms of a `/tf` message as odometry samples (pose
/// only: `odometry_source: tf` takes pose deltas), in message order. Frame names compare
/// without a leading `/`, as tf2 does; non-finite transforms are skipped (the TF buffer
/// warns about them).
pub fn odometry_from_tf(
    msg: &TFMessage,
    odom_frame: &str,
    base_frame: &str,
) -> Vec<OdometrySample> {
    let bare = |f: &str| f.trim_start_matches('/').to_owned();
    let (odom, base) = (bare(odom_frame), bare(base_frame));
    msg.transforms
        .iter()
        .filter(|t| bare(&t.header.frame_id) == odom && bare(&t.child_frame_id) == base)
        .filter_map(|t| {
            let (p, q) = (&t.transform.translation, &t.transform.rotation);
            let pose = [p.x, p.y, q.yaw()];
            let norm = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
            (pose.iter().all(|v| v.is_finite()) && norm > 1e-12).then_some(OdometrySample {
                stamp_ns: stamp_ns(&t.header.stamp),
                pose,
                v_mps: 0.0,
                omega_radps: 0.0,
            })
        })
        .collect()
}

/// The filter's prediction input from a measured speed `v_mps` and turn rate
/// `omega_radps` held over `dt_s`, for the configured motion model:
///
/// * [`MotionModelKind::Velocity`]: `Velocity { v_mps, omega_radps, dt_s }` unchanged;
/// * [`MotionModelKind::Odometry`]: `Odometry { ds_m: v_mps·dt_s, dtheta_rad:
///   omega_radps·dt_s, dt_s }`.
///
/// The node (twist odometry) and the offline runner (the simulator's odometry) both call
/// this, and the simulator computes its own `ds_m` / `dtheta_rad` with the same single
/// multiplications, so a run over DDS feeds the filter bit-identical increments.
pub fn motion_input_from_twist(
    v_mps: f64,
    omega_radps: f64,
    dt_s: f64,
    model: MotionModelKind,
) -> MotionInput {
    match model {
        MotionModelKind::Velocity => MotionInput::Velocity {
            v_mps,
            omega_radps,
            dt_s,
        },
        MotionModelKind::Odometry => MotionInput::Odometry {
            ds_m: v_mps * dt_s,
            dtheta_rad: omega_radps * dt_s,
            dt_s,
        },
    }
}
