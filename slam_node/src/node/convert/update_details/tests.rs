use super::*;
use crate::config::{
    AssociationMode, FilterConfig, MotionModelKind, MotionNoiseStd, ObservationNoiseStd,
};
use crate::filter::{EkfSlam, Observation};
use crate::motion_model::MotionInput;

fn obs(pose: [f64; 3], l: [f64; 2], id: Option<u32>) -> Observation {
    let (dx, dy) = (l[0] - pose[0], l[1] - pose[1]);
    Observation {
        range_m: dx.hypot(dy) + 0.03,
        bearing_rad: slam_math::angle::wrap_angle(dy.atan2(dx) - pose[2]) - 0.01,
        id,
    }
}

/// A scan of one re-observed landmark, one first sighting and one detection without an ID
/// (rejected with known IDs), inspected.
fn inspected() -> UpdateInspection {
    let config = FilterConfig {
        association: AssociationMode::Known,
        ..FilterConfig::new(
            MotionModelKind::Odometry,
            MotionNoiseStd {
                v_mps: 0.1,
                omega_radps: 0.05,
            },
            ObservationNoiseStd {
                range_m: 0.1,
                bearing_rad: 0.02,
            },
        )
    };
    let mut f = EkfSlam::new(&config, [0.0, 0.0, 0.1]).unwrap();
    f.update(&[obs(f.pose(), [4.0, 1.0], Some(0))]).unwrap();
    f.predict(&MotionInput::Odometry {
        ds_m: 0.8,
        dtheta_rad: 0.15,
        dt_s: 1.0,
    })
    .unwrap();
    f.set_inspection(true);
    let pose = f.pose();
    f.update(&[
        obs(pose, [4.0, 1.0], Some(0)),
        obs(pose, [2.0, -3.0], Some(5)),
        obs(pose, [6.0, 4.0], None),
    ])
    .unwrap();
    f.take_inspection().unwrap()
}

#[test]
fn every_array_has_its_entries_and_nan_where_nothing_applies() {
    let ins = inspected();
    let m = update_details_msg(&ins, "invariant", Time::from_nanos(1_500_000_000), "map");
    m.validate().unwrap();
    assert_eq!(m.header.frame_id, "map");
    assert_eq!(m.jacobians, "invariant");
    assert_eq!(
        m.outcomes,
        [
            UpdateDetails::UPDATED,
            UpdateDetails::INITIALIZED,
            UpdateDetails::REJECTED
        ]
    );
    assert_eq!(m.landmark_ids, [0, 5, -1]);
    assert_eq!(m.reject_reasons[2], "missing_id");
    assert_eq!(m.prior_pose, ins.prior_pose);
    assert_eq!(m.prior_state_rows, [0, 1, 2, 3, 4]);
    assert_eq!(m.nis_dof, 2);
    assert_eq!(Some(m.nis), ins.nis);

    // The fused detection, row-major.
    let f = ins.detections[0].fused.as_ref().unwrap();
    assert_eq!(m.state_indices[0], 3);
    assert_eq!(
        m.fused_rows[0],
        UpdateDetails::ROW_RANGE | UpdateDetails::ROW_BEARING
    );
    assert_eq!(
        m.h_robot[..6],
        [0, 1, 2, 3, 4, 5].map(|k| f.h_robot[(k / 3, k % 3)])
    );
    assert_eq!(
        m.gain_robot[..6],
        [0, 1, 2, 3, 4, 5].map(|k| f.gain_robot[(k / 2, k % 2)])
    );
    assert_eq!(
        m.innovation_covariance[..4],
        [f.s[(0, 0)], f.s[(0, 1)], f.s[(1, 0)], f.s[(1, 1)]]
    );
    assert_eq!(m.prior_covariance[1], ins.prior_covariance[(0, 1)]);
    assert_eq!(m.prior_covariance[5 * 3 + 4], ins.prior_covariance[(3, 4)]);
    assert!(m.landmark_position[..2].iter().all(|v| v.is_nan()));

    // The new landmark: placement filled, fusion NaN, R given.
    let c = ins.detections[1].created.as_ref().unwrap();
    assert_eq!(m.state_indices[1], 5);
    assert_eq!(m.fused_rows[1], 0);
    assert_eq!(m.landmark_position[2..4], c.position);
    assert_eq!(m.landmark_robot_covariance[6 + 5], c.cross_robot[(1, 2)]);
    assert_eq!(m.robot_covariance[9 + 4], c.robot_covariance[(1, 1)]);
    assert_eq!(m.measurement_noise[4 + 3], c.r[(1, 1)]);
    assert!(m.gain_robot[6..12].iter().all(|v| v.is_nan()));

    // The rejected one: only the measurement.
    assert_eq!(m.state_indices[2], -1);
    assert!(m.measured[4..6].iter().all(|v| v.is_finite()));
    for a in [
        &m.predicted[4..],
        &m.measurement_noise[8..],
        &m.g_robot[12..],
    ] {
        assert!(a.iter().all(|v| v.is_nan()));
    }
}
