use nalgebra::DMatrix;

use super::super::test_support::{config, measure};
use crate::config::AssociationMode;
use crate::filter::{EkfSlam, ObservationOutcome};
use crate::motion_model::MotionInput;
use slam_math::angle::wrap_angle;

const LANDMARKS: [[f64; 2]; 3] = [[4.0, 1.0], [2.0, -3.0], [6.0, 4.0]];

fn moved(f: &mut EkfSlam) {
    f.predict(&MotionInput::Odometry {
        ds_m: 0.8,
        dtheta_rad: 0.15,
        dt_s: 1.0,
    })
    .unwrap();
}

/// A filter that has mapped landmarks 0 and 1, then moved.
fn mapped() -> EkfSlam {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.1]).unwrap();
    moved(&mut f);
    let pose = f.pose();
    f.update(&[
        measure(pose, LANDMARKS[0], Some(0)),
        measure(pose, LANDMARKS[1], Some(1)),
    ])
    .unwrap();
    moved(&mut f);
    f
}

/// Slightly off readings of landmarks 0 and 1 (re-observations) and 2 (new).
fn scan(f: &EkfSlam) -> Vec<crate::filter::Observation> {
    let pose = f.pose();
    let mut z: Vec<_> = (0..3)
        .map(|i| measure(pose, LANDMARKS[i], Some(i as u32)))
        .collect();
    z[0].range_m += 0.07;
    z[1].bearing_rad -= 0.01;
    z
}

#[test]
fn gain_innovation_and_s_agree_with_a_recomputation_from_the_prior() {
    let mut f = mapped();
    let prior = f.clone();
    let z = scan(&f);
    f.set_inspection(true);
    let report = f.update(&z).unwrap();
    let ins = f.take_inspection().expect("inspection recorded");
    assert_eq!(ins.detections.len(), 3);
    assert_eq!(ins.prior_pose, prior.pose());
    assert_eq!(ins.nis, report.nis);

    // H (m × n), R and ν of the batch from the recorded blocks, against the prior P.
    let p = prior.covariance_matrix();
    let n = p.nrows();
    let fused: Vec<_> = ins
        .detections
        .iter()
        .filter_map(|d| d.fused.as_ref())
        .collect();
    assert_eq!(fused.len(), 2);
    let m = 2 * fused.len();
    let mut h = DMatrix::zeros(m, n);
    let mut nu = nalgebra::DVector::zeros(m);
    let noise = f.config().observation_noise_std;
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        m,
        (0..fused.len()).flat_map(|_| [noise.range_m.powi(2), noise.bearing_rad.powi(2)]),
    ));
    for (j, d) in fused.iter().enumerate() {
        for a in 0..2 {
            for b in 0..3 {
                h[(2 * j + a, b)] = d.h_robot[(a, b)];
            }
            for b in 0..2 {
                h[(2 * j + a, d.state_index + b)] = d.h_landmark[(a, b)];
            }
            nu[2 * j + a] = d.innovation[a];
        }
    }
    let s = &h * &p * h.transpose() + &r;
    let k = &p * h.transpose() * s.clone().try_inverse().unwrap();
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() <= 1e-9, "{what}: {a} vs {b}");
    };
    for (j, d) in fused.iter().enumerate() {
        let c = 2 * j;
        // Innovation and prediction from the prior mean.
        let x = prior.pose();
        let l = [prior.mean()[d.state_index], prior.mean()[d.state_index + 1]];
        let expected = measure(x, l, None);
        let o = &z[ins
            .detections
            .iter()
            .position(|e| e.fused.as_ref() == Some(*d))
            .unwrap()];
        close(d.predicted[0], expected.range_m, "predicted range");
        close(d.predicted[1], expected.bearing_rad, "predicted bearing");
        close(
            d.innovation[0],
            o.range_m - expected.range_m,
            "range innovation",
        );
        close(
            d.innovation[1],
            wrap_angle(o.bearing_rad - expected.bearing_rad),
            "bearing innovation",
        );
        for a in 0..2 {
            for b in 0..2 {
                close(d.s[(a, b)], s[(c + a, c + b)], "S");
                close(
                    d.gain_landmark[(a, b)],
                    k[(d.state_index + a, c + b)],
                    "K landmark",
                );
            }
            for b in 0..3 {
                close(d.gain_robot[(b, a)], k[(b, c + a)], "K robot");
            }
        }
        let sj = s.view((c, c), (2, 2)).into_owned();
        let nuj = nu.rows(c, 2).into_owned();
        close(
            d.nis,
            (nuj.transpose() * sj.try_inverse().unwrap() * &nuj)[(0, 0)],
            "NIS",
        );
    }
    close(
        ins.nis.unwrap(),
        (nu.transpose() * s.try_inverse().unwrap() * &nu)[(0, 0)],
        "batch NIS",
    );
    // The recorded prior: robot, then the fused landmarks, exactly the filter's.
    let mut rows = vec![0, 1, 2];
    for d in &fused {
        rows.extend([d.state_index, d.state_index + 1]);
        for a in 0..2 {
            assert_eq!(d.r[(a, a)], r[(a, a)], "R");
        }
        assert_eq!(d.r[(0, 1)], 0.0);
    }
    assert_eq!(ins.prior_rows, rows);
    for (a, &i) in rows.iter().enumerate() {
        assert_eq!(ins.prior_mean[a], prior.mean()[i]);
        for (b, &j) in rows.iter().enumerate() {
            assert_eq!(ins.prior_covariance[(a, b)], p[(i, j)]);
        }
    }
}

#[test]
fn a_new_landmark_records_its_jacobians_and_created_covariance() {
    let mut f = mapped();
    let z = scan(&f);
    f.set_inspection(true);
    f.update(&z).unwrap();
    let ins = f.take_inspection().unwrap();
    let d = &ins.detections[2];
    assert_eq!(
        d.outcome,
        ObservationOutcome::Initialized { landmark_id: 2 }
    );
    assert!(d.fused.is_none());
    let n = d.created.as_ref().expect("created");
    // Placed from the corrected pose: the blocks are what the filter now holds.
    let p = f.covariance_matrix();
    let i = n.state_index;
    assert_eq!([f.mean()[i], f.mean()[i + 1]], n.position);
    for a in 0..2 {
        for b in 0..2 {
            assert!((n.covariance[(a, b)] - p[(i + a, i + b)]).abs() <= 1e-12);
        }
        for b in 0..3 {
            assert!((n.cross_robot[(a, b)] - p[(i + a, b)]).abs() <= 1e-12);
        }
    }
    // G_r P_rr G_rᵀ + G_z R G_zᵀ with the recorded Jacobians.
    let noise = f.config().observation_noise_std;
    let r = nalgebra::Matrix2::new(noise.range_m.powi(2), 0.0, 0.0, noise.bearing_rad.powi(2));
    let prr = f.pose_covariance();
    assert_eq!(n.robot_covariance, prr);
    assert_eq!(n.r, r);
    let expected =
        n.g_robot * prr * n.g_robot.transpose() + n.g_measurement * r * n.g_measurement.transpose();
    assert!((expected - n.covariance).abs().max() <= 1e-12);
    for d in &ins.detections[..2] {
        assert!(matches!(d.outcome, ObservationOutcome::Updated { .. }));
        assert!(d.created.is_none());
    }
}

#[test]
fn nothing_is_recorded_unless_asked_and_the_estimate_is_the_same() {
    let mut plain = mapped();
    let mut inspected = plain.clone();
    let z = scan(&plain);
    inspected.set_inspection(true);
    plain.update(&z).unwrap();
    inspected.update(&z).unwrap();
    assert!(plain.take_inspection().is_none());
    assert_eq!(plain.mean(), inspected.mean());
    assert_eq!(plain.covariance_matrix(), inspected.covariance_matrix());
}
