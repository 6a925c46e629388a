use super::*;

/// One rejected and one updated detection, every array at its length.
fn two() -> UpdateDetails {
    let per = |k: usize| vec![f64::NAN; 2 * k];
    UpdateDetails {
        prior_state_rows: vec![0, 1, 2],
        prior_mean: vec![0.0; 3],
        prior_covariance: vec![0.0; 9],
        outcomes: vec![UpdateDetails::UPDATED, UpdateDetails::REJECTED],
        landmark_ids: vec![4, -1],
        reject_reasons: vec![String::new(), "innovation_gate".into()],
        measured: per(2),
        state_indices: vec![3, -1],
        fused_rows: vec![UpdateDetails::ROW_RANGE | UpdateDetails::ROW_BEARING, 0],
        predicted: per(2),
        innovation: per(2),
        innovation_covariance: per(4),
        measurement_noise: per(4),
        detection_nis: per(1),
        h_robot: per(6),
        h_landmark: per(4),
        gain_robot: per(6),
        gain_landmark: per(4),
        landmark_position: per(2),
        g_robot: per(6),
        g_measurement: per(4),
        robot_covariance: per(9),
        landmark_covariance: per(4),
        landmark_robot_covariance: per(6),
        ..Default::default()
    }
}

#[test]
fn validate_names_the_mismatch() {
    let mut d = two();
    assert_eq!(d.validate(), Ok(()));
    d.gain_robot.pop();
    assert!(d
        .validate()
        .unwrap_err()
        .contains("11 gain_robot (expected 12)"));
    let mut d = two();
    d.prior_covariance.pop();
    assert!(d.validate().unwrap_err().contains("8 prior_covariance"));
    let mut d = two();
    d.outcomes[1] = 7;
    assert!(d.validate().unwrap_err().contains("unknown outcome 7"));
    assert_eq!(UpdateDetails::default().validate(), Ok(()));
}
