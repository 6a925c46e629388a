//! The filter's per-update inspection out: `ekf_slam_msgs/UpdateDetails` (`slam/update`),
//! from [`UpdateInspection`] with the layout of `msgs/msg/UpdateDetails.msg`.

use nalgebra::{Dim, Matrix, RawStorage};

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::UpdateDetails;
use msgs::std_msgs::Header;

use crate::filter::inspect::UpdateInspection;
use crate::filter::ObservationOutcome;

#[cfg(test)]
mod tests;

/// Appends `m` row-major.
fn push<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(out: &mut Vec<f64>, m: &Matrix<f64, R, C, S>) {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            out.push(m[(i, j)]);
        }
    }
}

fn nan(out: &mut Vec<f64>, k: usize) {
    out.extend(std::iter::repeat_n(f64::NAN, k));
}

fn index(i: usize) -> i32 {
    i32::try_from(i).unwrap_or(i32::MAX)
}

/// `slam/update` of one applied scan; `jacobians` names the filter's linearisation
/// (`Estimator::label`).
pub fn update_details_msg(
    ins: &UpdateInspection,
    jacobians: &str,
    stamp: Time,
    frame: &str,
) -> UpdateDetails {
    let n = ins.detections.len();
    let mut m = UpdateDetails {
        header: Header::new(stamp, frame),
        jacobians: jacobians.to_owned(),
        prior_pose: ins.prior_pose,
        prior_state_rows: ins.prior_rows.iter().map(|&r| index(r)).collect(),
        prior_mean: ins.prior_mean.iter().copied().collect(),
        prior_covariance: Vec::with_capacity(ins.prior_covariance.len()),
        outcomes: Vec::with_capacity(n),
        landmark_ids: Vec::with_capacity(n),
        reject_reasons: Vec::with_capacity(n),
        state_indices: Vec::with_capacity(n),
        fused_rows: Vec::with_capacity(n),
        ..Default::default()
    };
    push(&mut m.prior_covariance, &ins.prior_covariance);
    if let Some(nis) = ins.nis {
        m.nis_dof = u32::try_from(ins.nis_dof).unwrap_or(u32::MAX);
        m.nis = nis;
    }
    for d in &ins.detections {
        let (outcome, id, reason) = match d.outcome {
            ObservationOutcome::Updated { landmark_id } => {
                (UpdateDetails::UPDATED, landmark_id as i32, "")
            }
            ObservationOutcome::Initialized { landmark_id } => {
                (UpdateDetails::INITIALIZED, landmark_id as i32, "")
            }
            ObservationOutcome::Ignored { landmark_id } => {
                (UpdateDetails::IGNORED, landmark_id as i32, "")
            }
            ObservationOutcome::Rejected { reason } => {
                (UpdateDetails::REJECTED, -1, reason.as_str())
            }
        };
        m.outcomes.push(outcome);
        m.landmark_ids.push(id);
        m.reject_reasons.push(reason.to_owned());
        m.measured.extend(d.measured);
        let state_index = d
            .fused
            .as_ref()
            .map(|f| f.state_index)
            .or(d.created.as_ref().map(|c| c.state_index));
        m.state_indices.push(state_index.map_or(-1, index));
        match &d.fused {
            Some(f) => {
                m.fused_rows.push(f.rows.iter().fold(0, |bits, &r| match r {
                    0 => bits | UpdateDetails::ROW_RANGE,
                    _ => bits | UpdateDetails::ROW_BEARING,
                }));
                m.predicted.extend(f.predicted);
                m.innovation.extend(f.innovation);
                push(&mut m.innovation_covariance, &f.s);
                push(&mut m.measurement_noise, &f.r);
                m.detection_nis.push(f.nis);
                push(&mut m.h_robot, &f.h_robot);
                push(&mut m.h_landmark, &f.h_landmark);
                push(&mut m.gain_robot, &f.gain_robot);
                push(&mut m.gain_landmark, &f.gain_landmark);
            }
            None => {
                m.fused_rows.push(0);
                nan(&mut m.predicted, 2);
                nan(&mut m.innovation, 2);
                nan(&mut m.innovation_covariance, 4);
                if d.created.is_none() {
                    nan(&mut m.measurement_noise, 4);
                }
                nan(&mut m.detection_nis, 1);
                nan(&mut m.h_robot, 6);
                nan(&mut m.h_landmark, 4);
                nan(&mut m.gain_robot, 6);
                nan(&mut m.gain_landmark, 4);
            }
        }
        match &d.created {
            Some(c) => {
                if d.fused.is_none() {
                    push(&mut m.measurement_noise, &c.r);
                }
                m.landmark_position.extend(c.position);
                push(&mut m.g_robot, &c.g_robot);
                push(&mut m.g_measurement, &c.g_measurement);
                push(&mut m.robot_covariance, &c.robot_covariance);
                push(&mut m.landmark_covariance, &c.covariance);
                push(&mut m.landmark_robot_covariance, &c.cross_robot);
            }
            None => {
                nan(&mut m.landmark_position, 2);
                nan(&mut m.g_robot, 6);
                nan(&mut m.g_measurement, 4);
                nan(&mut m.robot_covariance, 9);
                nan(&mut m.landmark_covariance, 4);
                nan(&mut m.landmark_robot_covariance, 6);
            }
        }
    }
    m
}
