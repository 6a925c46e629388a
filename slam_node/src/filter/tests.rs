use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

use super::*;
use crate::config::{
    default_jcbb_max_nodes, AssociationMode, FilterMode, MotionModelKind, MotionNoiseStd,
    ObservationNoiseStd, PoseStd, SensorMountConfig,
};
use crate::initialization::inverse_observation;
use crate::motion_model::MotionInput;
use crate::observation_model::{predict, SensorMount};
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, Normal};
use slam_math::angle::wrap_angle;

fn config(association: AssociationMode) -> FilterConfig {
    FilterConfig {
        preset: crate::config::Preset::Course,
        motion_model: MotionModelKind::Velocity,
        motion_noise_std: MotionNoiseStd {
            v_mps: 0.1,
            omega_radps: 0.05,
        },
        observation_noise_std: ObservationNoiseStd {
            range_m: 0.1,
            bearing_rad: 0.02,
        },
        initial_pose_std: PoseStd::default(),
        association,
        mahalanobis_threshold: 9.0,
        sensor_mount: SensorMountConfig::default(),
        mode: FilterMode::Slam,
        jacobians: crate::config::JacobianPoint::Standard,
        update_iterations: 1,
        measurement: crate::config::MeasurementKind::RangeBearing,
        bearing_only: crate::bearing_only::BearingOnlyConfig::default(),
        new_landmark_threshold: None,
        innovation_gate_probability: None,
        jcbb_max_nodes: default_jcbb_max_nodes(),
        confirm_count: 1,
        confirm_window_scans: None,
        loop_closure_min_support: 1,
        loop_closure_innovation_ratio: 4.0,
        motion_noise_scaling: crate::config::MotionNoiseScaling::default(),
        range_noise_fraction: 0.0,
        kernel: crate::dense::Kernel::default(),
        kernel_threads: 0,
        // These tests pin the arithmetic of the linearised update, some with deliberately
        // wide priors: the linearity test (tested in `linearity/tests.rs`) is off.
        linearity_threshold: f64::INFINITY,
        nis_window: crate::config::default_nis_window(),
        nis_test_probability: crate::config::default_nis_test_probability(),
    }
}

fn obs(range_m: f64, bearing_rad: f64, id: u32) -> Observation {
    Observation {
        range_m,
        bearing_rad,
        id: Some(id),
    }
}

fn sensor(range_m: f64, bearing_rad: f64) -> SensorSetup {
    SensorSetup {
        mount: SensorMount::default(),
        noise: ObservationNoiseStd {
            range_m,
            bearing_rad,
        },
    }
}

#[test]
fn update_matches_hand_worked_example() {
    // Robot known exactly at the origin; landmark placed at (2, 0) with P_LL = diag(0.5, 0.5)
    // (σr² = 0.5, r²σβ² = 4 · 0.125).
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    f.update_with(&[obs(2.0, 0.0, 7)], &sensor(0.5f64.sqrt(), 0.125f64.sqrt()))
        .unwrap();
    let l = f.landmark(7).unwrap();
    assert!((l.x_m - 2.0).abs() < 1e-12 && l.y_m.abs() < 1e-12);
    assert!(
        (l.covariance - Matrix2::new(0.5, 0.0, 0.0, 0.5))
            .abs()
            .max()
            < 1e-12
    );

    // z = (2.1, 0.05), R = diag(0.01, 0.01). H_L = [[1, 0], [0, 1/2]],
    // S = diag(0.51, 0.135), K_L = diag(0.5/0.51, 0.25/0.135), ν = (0.1, 0.05).
    let report = f
        .update_with(&[obs(2.1, 0.05, 7)], &sensor(0.1, 0.1))
        .unwrap();
    assert_eq!(
        report.outcomes,
        vec![ObservationOutcome::Updated { landmark_id: 7 }]
    );
    let l = f.landmark(7).unwrap();
    assert!((l.x_m - (2.0 + 0.5 / 0.51 * 0.1)).abs() < 1e-12);
    assert!((l.y_m - (0.25 / 0.135 * 0.05)).abs() < 1e-12);
    assert!((l.covariance[(0, 0)] - 0.5 * 0.01 / 0.51).abs() < 1e-12);
    assert!((l.covariance[(1, 1)] - (1.0 - 0.25 / 0.135 * 0.5) * 0.5).abs() < 1e-12);
    assert!(l.covariance[(0, 1)].abs() < 1e-12);
    // NIS = 0.1²/0.51 + 0.05²/0.135
    let nis = report.nis.unwrap();
    assert!((nis - (0.01 / 0.51 + 0.0025 / 0.135)).abs() < 1e-12);
    assert_eq!(report.nis_dof, 2);
    // The robot was known exactly and stays so.
    assert_eq!(f.pose(), [0.0, 0.0, 0.0]);
}

fn exercised_filter(seed: u64) -> EkfSlam {
    let mut cfg = config(AssociationMode::Known);
    cfg.initial_pose_std = PoseStd {
        x_m: 0.1,
        y_m: 0.2,
        theta_rad: 0.05,
    };
    let mut f = EkfSlam::new(&cfg, [0.5, -0.3, 0.4]).unwrap();
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.05).unwrap();
    for (id, (r, b)) in [(2.0, 0.3), (3.0, -1.0), (4.0, 2.0), (2.5, -2.8)]
        .into_iter()
        .enumerate()
    {
        f.update(&[obs(r, b, id as u32)]).unwrap();
        f.predict(&MotionInput::Velocity {
            v_mps: 0.5 + noise.sample(&mut rng),
            omega_radps: 0.2,
            dt_s: 0.5,
        })
        .unwrap();
    }
    f
}

/// Dense reference: the full H and the literal Joseph form.
fn dense_update(f: &EkfSlam, observations: &[Observation]) -> (DVector<f64>, DMatrix<f64>) {
    dense_joseph(f, observations, false)
}

/// The literal Joseph form for the optimal gain, or with `robot_only` for the gain with
/// every row but the robot's zeroed (Schmidt–Kalman: the landmarks as consider states).
fn dense_joseph(
    f: &EkfSlam,
    observations: &[Observation],
    robot_only: bool,
) -> (DVector<f64>, DMatrix<f64>) {
    let n = f.mean().len();
    let x = DVector::from_column_slice(f.mean());
    let p = f.covariance_matrix();
    let m = 2 * observations.len();
    let mut h = DMatrix::zeros(m, n);
    let mut nu = DVector::zeros(m);
    let sensor = f.default_sensor();
    let r1 = Matrix2::new(
        sensor.noise.range_m.powi(2),
        0.0,
        0.0,
        sensor.noise.bearing_rad.powi(2),
    );
    let mut r = DMatrix::zeros(m, m);
    for (k, o) in observations.iter().enumerate() {
        let slot = f.by_id[&o.id.unwrap()];
        let off = f.slots[slot].offset;
        let pred = predict(
            &Vector3::new(x[0], x[1], x[2]),
            &Vector2::new(x[off], x[off + 1]),
            &sensor.mount,
        )
        .unwrap();
        h.view_mut((2 * k, 0), (2, 3)).copy_from(&pred.h_robot);
        h.view_mut((2 * k, off), (2, 2)).copy_from(&pred.h_landmark);
        nu[2 * k] = o.range_m - pred.range_m;
        nu[2 * k + 1] = wrap_angle(o.bearing_rad - pred.bearing_rad);
        r.view_mut((2 * k, 2 * k), (2, 2)).copy_from(&r1);
    }
    let s = &h * &p * h.transpose() + &r;
    let mut k = &p * h.transpose() * s.try_inverse().unwrap();
    if robot_only {
        k.rows_mut(3, n - 3).fill(0.0);
    }
    let i_kh = DMatrix::identity(n, n) - &k * &h;
    let p_new = &i_kh * &p * i_kh.transpose() + &k * &r * k.transpose();
    let mut x_new = x + &k * nu;
    x_new[2] = wrap_angle(x_new[2]);
    (x_new, p_new)
}

#[test]
fn batched_sparse_update_equals_dense_joseph() {
    let mut f = exercised_filter(3);
    let scan = [obs(2.2, 0.1, 0), obs(3.4, -0.8, 2), obs(1.9, 2.9, 3)];
    let (x_ref, p_ref) = dense_update(&f, &scan);
    f.update(&scan).unwrap();
    let x = DVector::from_column_slice(f.mean());
    assert!((x - x_ref).abs().max() < 1e-10);
    assert!((f.covariance_matrix() - p_ref).abs().max() < 1e-10);
}

#[test]
fn a_fixed_map_is_a_consider_update_that_never_moves_a_landmark() {
    let mut f = exercised_filter(5);
    f.set_map_fixed(true);
    let map_before = f.mean()[3..].to_vec();
    let p_before = f.covariance_matrix();
    let scan = [obs(2.2, 0.1, 0), obs(3.4, -0.8, 2)];
    let (x_ref, p_ref) = dense_joseph(&f, &scan, true);
    let rep = f.update(&scan).unwrap();
    assert!(rep
        .outcomes
        .iter()
        .all(|o| matches!(o, ObservationOutcome::Updated { .. })));
    let x = DVector::from_column_slice(f.mean());
    assert!((&x - &x_ref).abs().max() < 1e-10);
    assert!((f.covariance_matrix() - &p_ref).abs().max() < 1e-10);
    // The landmarks' means do not move at all, their block only by rounding, and the
    // robot is corrected.
    assert_eq!(&f.mean()[3..], &map_before[..]);
    let n = p_before.nrows();
    let p = f.covariance_matrix();
    let block = |m: &DMatrix<f64>| m.view((3, 3), (n - 3, n - 3)).into_owned();
    assert!((block(&p) - block(&p_before)).abs().max() < 1e-14);
    assert!(p[(0, 0)] < p_before[(0, 0)] && p[(1, 1)] < p_before[(1, 1)]);
    assert!(min_eigenvalue(&p) > 0.0);
    // Nothing is added to a fixed map, and nothing is fused after letting SLAM go on
    // differently from an unfixed filter.
    let rep = f.update(&[obs(2.0, 1.0, 42)]).unwrap();
    assert_eq!(
        rep.outcomes,
        vec![ObservationOutcome::Rejected {
            reason: RejectReason::NotInFixedMap
        }]
    );
    assert_eq!(f.landmark_count(), 4);
    f.set_map_fixed(false);
    let (x_ref, _) = dense_update(&f, &scan);
    f.update(&scan).unwrap();
    assert!((DVector::from_column_slice(f.mean()) - x_ref).abs().max() < 1e-10);
}

#[test]
fn initialization_cross_covariance_is_the_linearised_formula() {
    let mut f = exercised_filter(5);
    let p_before = f.covariance_matrix();
    let pose = Vector3::new(f.mean()[0], f.mean()[1], f.mean()[2]);
    let (r, b) = (3.3, -0.7);
    f.update(&[obs(r, b, 42)]).unwrap();
    let n = p_before.nrows();
    let inv = inverse_observation(&pose, r, b, &SensorMount::default());
    // Full Jacobian of the augmentation [x; g(x_r, z)] with respect to [x; z].
    let mut jx = DMatrix::zeros(n + 2, n);
    jx.view_mut((0, 0), (n, n)).fill_with_identity();
    jx.view_mut((n, 0), (2, 3)).copy_from(&inv.g_robot);
    let mut jz = DMatrix::zeros(n + 2, 2);
    jz.view_mut((n, 0), (2, 2)).copy_from(&inv.g_measurement);
    let rz = DMatrix::from_diagonal(&DVector::from_vec(vec![0.1f64.powi(2), 0.02f64.powi(2)]));
    let expected = &jx * &p_before * jx.transpose() + &jz * rz * jz.transpose();
    assert!((f.covariance_matrix() - expected).abs().max() < 1e-12);
    let l = f.landmark(42).unwrap();
    assert!((l.x_m - inv.landmark.x).abs() < 1e-12);
}

#[test]
fn first_sighting_is_not_reused_as_a_correction() {
    let mut f = exercised_filter(9);
    let before = f.pose_covariance();
    let rep = f.update(&[obs(2.0, 0.5, 99)]).unwrap();
    assert_eq!(
        rep.outcomes,
        vec![ObservationOutcome::Initialized { landmark_id: 99 }]
    );
    assert!(rep.nis.is_none());
    assert_eq!(f.pose_covariance(), before);
}

fn min_eigenvalue(p: &DMatrix<f64>) -> f64 {
    p.clone().symmetric_eigen().eigenvalues.min()
}

#[test]
fn covariance_stays_symmetric_and_psd_over_thousands_of_steps() {
    let landmarks: Vec<(f64, f64)> = (0..12)
        .map(|k| {
            let a = k as f64 * 0.52;
            (
                (6.0 + (k % 3) as f64) * a.cos(),
                (6.0 + (k % 3) as f64) * a.sin(),
            )
        })
        .collect();
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [6.0, 0.0, 1.57]).unwrap();
    let mut truth: Vector3<f64> = Vector3::new(6.0, 0.0, 1.57);
    let mut rng = StdRng::seed_from_u64(11);
    let nv = Normal::new(0.0, 0.1).unwrap();
    let nw = Normal::new(0.0, 0.05).unwrap();
    let nr = Normal::new(0.0, 0.1).unwrap();
    let nb = Normal::new(0.0, 0.02).unwrap();
    let (v, w, dt) = (1.0, 1.0 / 6.0, 0.1);
    for step in 0..3000 {
        truth = Vector3::new(
            truth[0] + v * dt * truth[2].cos(),
            truth[1] + v * dt * truth[2].sin(),
            wrap_angle(truth[2] + w * dt),
        );
        f.predict(&MotionInput::Velocity {
            v_mps: v + nv.sample(&mut rng),
            omega_radps: w + nw.sample(&mut rng),
            dt_s: dt,
        })
        .unwrap();
        if step % 5 == 0 {
            let scan: Vec<Observation> = landmarks
                .iter()
                .enumerate()
                .filter_map(|(id, &(lx, ly))| {
                    let (dx, dy) = (lx - truth[0], ly - truth[1]);
                    let r = (dx * dx + dy * dy).sqrt();
                    (r < 8.0).then(|| {
                        obs(
                            r + nr.sample(&mut rng),
                            wrap_angle(dy.atan2(dx) - truth[2] + nb.sample(&mut rng)),
                            id as u32,
                        )
                    })
                })
                .collect();
            f.update(&scan).unwrap();
        }
    }
    let p = f.covariance_matrix();
    let scale = p.diagonal().max();
    assert!(
        min_eigenvalue(&p) > -1e-12 * scale,
        "{}",
        min_eigenvalue(&p)
    );
    assert!(f.mean().iter().all(|v| v.is_finite()));
    assert_eq!(f.landmark_count(), 12);
}

#[test]
fn bad_observations_are_rejected_and_leave_the_state_untouched() {
    let mut f = exercised_filter(13);
    let mean = f.mean().to_vec();
    let p = f.covariance_matrix();
    let bad = [
        obs(f64::NAN, 0.0, 0),
        obs(2.0, f64::INFINITY, 1),
        obs(-1.0, 0.0, 2),
        obs(2.0, 4.0, 3),
        Observation {
            range_m: 2.0,
            bearing_rad: 0.1,
            id: None,
        },
        obs(2.0, 0.1, 77),
        obs(2.1, 0.1, 77),
    ];
    let rep = f.update(&bad).unwrap();
    let reasons: Vec<_> = rep
        .outcomes
        .iter()
        .map(|o| match o {
            ObservationOutcome::Rejected { reason } => Some(*reason),
            _ => None,
        })
        .collect();
    assert_eq!(
        reasons,
        vec![
            Some(RejectReason::NonFinite),
            Some(RejectReason::NonFinite),
            Some(RejectReason::NegativeRange),
            Some(RejectReason::BearingOutOfRange),
            Some(RejectReason::MissingId),
            Some(RejectReason::DuplicateId),
            Some(RejectReason::DuplicateId),
        ]
    );
    assert_eq!(f.mean(), &mean[..]);
    assert_eq!(f.covariance_matrix(), p);
    assert!(f
        .predict(&MotionInput::Odometry {
            ds_m: f64::NAN,
            dtheta_rad: 0.0,
            dt_s: 0.1
        })
        .is_err());
    assert_eq!(f.mean(), &mean[..]);
}

#[test]
fn nearest_neighbour_reassociates_and_creates() {
    let mut f = EkfSlam::new(&config(AssociationMode::NearestNeighbour), [0.0, 0.0, 0.0]).unwrap();
    let anon = |r: f64, b: f64| Observation {
        range_m: r,
        bearing_rad: b,
        id: None,
    };
    let rep = f.update(&[anon(3.0, 0.0), anon(3.0, 1.5)]).unwrap();
    assert_eq!(f.landmark_count(), 2);
    assert!(matches!(
        rep.outcomes[0],
        ObservationOutcome::Initialized { .. }
    ));
    // Re-sighting both, slightly perturbed, plus one far from both.
    let rep = f
        .update(&[anon(3.05, 1.49), anon(2.98, 0.01), anon(5.0, -2.0)])
        .unwrap();
    let ids: Vec<_> = f.landmark_ids().collect();
    assert_eq!(
        rep.outcomes[0],
        ObservationOutcome::Updated {
            landmark_id: ids[1]
        }
    );
    assert_eq!(
        rep.outcomes[1],
        ObservationOutcome::Updated {
            landmark_id: ids[0]
        }
    );
    assert!(matches!(
        rep.outcomes[2],
        ObservationOutcome::Initialized { .. }
    ));
    assert_eq!(f.landmark_count(), 3);
}

#[test]
fn odometry_only_ignores_reobservations() {
    let mut cfg = config(AssociationMode::Known);
    cfg.mode = FilterMode::OdometryOnly;
    let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
    f.update(&[obs(2.0, 0.0, 1)]).unwrap();
    let before = f.mean().to_vec();
    let rep = f.update(&[obs(2.5, 0.1, 1)]).unwrap();
    assert_eq!(
        rep.outcomes,
        vec![ObservationOutcome::Ignored { landmark_id: 1 }]
    );
    assert_eq!(f.mean(), &before[..]);
}

#[test]
fn sensor_mount_is_honoured() {
    let mut cfg = config(AssociationMode::Known);
    cfg.sensor_mount = SensorMountConfig {
        x_m: 0.5,
        y_m: 0.0,
        yaw_rad: std::f64::consts::FRAC_PI_2,
    };
    let mut f = EkfSlam::new(&cfg, [1.0, 1.0, 0.0]).unwrap();
    // Sensor at (1.5, 1) looking along +y: a landmark 2 m straight ahead of it is at (1.5, 3).
    f.update(&[obs(2.0, 0.0, 5)]).unwrap();
    let l = f.landmark(5).unwrap();
    assert!((l.x_m - 1.5).abs() < 1e-12 && (l.y_m - 3.0).abs() < 1e-12);
}

#[test]
fn runs_are_deterministic() {
    let a = exercised_filter(21);
    let b = exercised_filter(21);
    assert_eq!(a.mean(), b.mean());
    assert_eq!(a.covariance_matrix(), b.covariance_matrix());
}

#[test]
fn removing_a_landmark_marginalises_it() {
    let mut f = exercised_filter(17);
    let p = f.covariance_matrix();
    let x = f.mean().to_vec();
    assert!(f.remove_landmark(1));
    assert!(!f.remove_landmark(1));
    let keep: Vec<usize> = (0..p.nrows()).filter(|i| !(5..7).contains(i)).collect();
    let expected = DMatrix::from_fn(keep.len(), keep.len(), |i, j| p[(keep[i], keep[j])]);
    assert!((f.covariance_matrix() - expected).abs().max() < 1e-15);
    let xk: Vec<f64> = keep.iter().map(|&i| x[i]).collect();
    assert_eq!(f.mean(), &xk[..]);
    assert_eq!(f.landmark_ids().collect::<Vec<_>>(), vec![0, 2, 3]);
    // The map still works after the shift.
    let rep = f.update(&[obs(3.0, 0.2, 3), obs(2.0, 0.1, 1)]).unwrap();
    assert!(matches!(
        rep.outcomes[0],
        ObservationOutcome::Updated { landmark_id: 3 }
    ));
    assert!(matches!(
        rep.outcomes[1],
        ObservationOutcome::Initialized { landmark_id: 1 }
    ));
}

#[test]
fn iterated_update_reaches_the_map_estimate() {
    // One strongly nonlinear observation: a close landmark with a wide prior. The iterated
    // update must make the gradient of the MAP cost
    //   J(x) = (x − x̂)ᵀ P⁻¹ (x − x̂) + (z − h(x))ᵀ R⁻¹ (z − h(x))
    // vanish on the touched state, which the single linearisation does not.
    let gradient_norm = |iterations: u32| {
        let mut cfg = config(AssociationMode::Known);
        cfg.initial_pose_std = PoseStd {
            x_m: 0.3,
            y_m: 0.3,
            theta_rad: 0.2,
        };
        cfg.update_iterations = iterations;
        let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
        f.update_with(&[obs(1.5, 0.3, 4)], &sensor(0.4, 0.5))
            .unwrap();
        let prior = DVector::from_column_slice(f.mean());
        let p = f.covariance_matrix();
        f.update_with(&[obs(1.0, 0.9, 4)], &sensor(0.02, 0.01))
            .unwrap();
        let x = DVector::from_column_slice(f.mean());
        let pred = predict(
            &Vector3::new(x[0], x[1], x[2]),
            &Vector2::new(x[3], x[4]),
            &SensorMount::default(),
        )
        .unwrap();
        let mut h = DMatrix::zeros(2, 5);
        h.view_mut((0, 0), (2, 3)).copy_from(&pred.h_robot);
        h.view_mut((0, 3), (2, 2)).copy_from(&pred.h_landmark);
        let nu = DVector::from_vec(vec![1.0 - pred.range_m, wrap_angle(0.9 - pred.bearing_rad)]);
        let r_inv = DMatrix::from_diagonal(&DVector::from_vec(vec![
            1.0 / 0.02f64.powi(2),
            1.0 / 0.01f64.powi(2),
        ]));
        let mut dx = &x - &prior;
        dx[2] = wrap_angle(dx[2]);
        let g = p.try_inverse().unwrap() * dx - h.transpose() * r_inv * nu;
        // Relative to the size of the measurement term.
        g.norm() / (1.0 / 0.01)
    };
    let plain = gradient_norm(1);
    let iterated = gradient_norm(10);
    assert!(iterated < 1e-6, "iterated gradient {iterated}");
    assert!(
        plain > 100.0 * iterated,
        "plain {plain} vs iterated {iterated}"
    );
}

#[test]
fn first_estimates_jacobians_change_nothing_without_corrections() {
    // Between corrections the prior is the posterior, so FEJ's propagation Jacobian is the
    // standard one; it differs only once an update has moved the estimate.
    let run = |jacobians: crate::config::JacobianPoint, correct: bool| {
        let mut cfg = config(AssociationMode::Known);
        cfg.initial_pose_std = PoseStd {
            x_m: 0.1,
            y_m: 0.1,
            theta_rad: 0.05,
        };
        cfg.jacobians = jacobians;
        let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.3]).unwrap();
        f.update(&[obs(3.0, 0.2, 1)]).unwrap();
        for k in 0..5 {
            f.predict(&MotionInput::Velocity {
                v_mps: 1.0,
                omega_radps: 0.2,
                dt_s: 0.1,
            })
            .unwrap();
            if correct && k == 2 {
                f.update(&[obs(2.6, 0.25, 1)]).unwrap();
            }
        }
        f.covariance_matrix()
    };
    use crate::config::JacobianPoint::{FirstEstimates, Standard};
    // Equal up to rounding: −v·dt·sinθ and −(ŷ_{k+1|k} − ŷ_{k|k}) are the same number.
    assert!(
        (run(Standard, false) - run(FirstEstimates, false))
            .abs()
            .max()
            < 1e-15
    );
    assert!(
        (run(Standard, true) - run(FirstEstimates, true))
            .abs()
            .max()
            > 1e-9
    );
}

#[test]
fn update_iterations_are_validated() {
    let mut cfg = config(AssociationMode::Known);
    cfg.update_iterations = 0;
    let err = EkfSlam::new(&cfg, [0.0; 3]).unwrap_err();
    assert!(err.to_string().contains("update_iterations"), "{err}");
}

#[test]
fn set_pose_moves_the_robot_keeps_the_map_and_forgets_the_cross_covariance() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.5,
    })
    .unwrap();
    f.update_with(&[obs(2.0, 0.3, 1), obs(3.0, -0.5, 2)], &sensor(0.1, 0.05))
        .unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.5,
    })
    .unwrap();
    let map_before: Vec<f64> = f.mean()[3..].to_vec();
    let p_before = f.covariance_matrix();
    let cov = Matrix3::new(0.25, 0.01, 0.0, 0.01, 0.25, 0.0, 0.0, 0.0, 0.07);

    f.set_pose([4.0, -1.0, 7.0], &cov).unwrap();
    assert_eq!(&f.pose()[..2], &[4.0, -1.0]);
    assert!((f.pose()[2] - wrap_angle(7.0)).abs() < 1e-15);
    assert_eq!(&f.mean()[3..], &map_before[..]);
    let p = f.covariance_matrix();
    assert!((p.fixed_view::<3, 3>(0, 0) - cov).abs().max() < 1e-15);
    let n = p.nrows();
    assert_eq!(p.view((0, 3), (3, n - 3)).abs().max(), 0.0);
    assert_eq!(
        p.view((3, 3), (n - 3, n - 3)),
        p_before.view((3, 3), (n - 3, n - 3))
    );
    assert!(p.symmetric_eigen().eigenvalues.min() >= -1e-12);

    // Refused, and the state unchanged.
    let before = (f.mean().to_vec(), f.covariance_matrix());
    let not_psd = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(f.set_pose([0.0, 0.0, 0.0], &not_psd).is_err());
    assert!(f.set_pose([f64::NAN, 0.0, 0.0], &cov).is_err());
    let asym = Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(f.set_pose([0.0, 0.0, 0.0], &asym).is_err());
    assert_eq!((f.mean().to_vec(), f.covariance_matrix()), before);
}

/// A pose covariance near the largest float is stored finite or refused: its
/// symmetrization must not overflow.
#[test]
fn set_pose_near_the_largest_float_keeps_the_covariance_finite() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    let big = f64::MAX;
    for cov in [
        Matrix3::from_diagonal(&Vector3::new(big, big, 1.0)),
        Matrix3::new(big, big * 0.9, 0.0, big * 0.9, big, 0.0, 0.0, 0.0, big),
    ] {
        let _ = f.set_pose([1.0, 2.0, 0.3], &cov);
        let p = f.covariance_matrix();
        assert!(p.iter().all(|v| v.is_finite()), "{p}");
        assert!((0..p.nrows()).all(|i| p[(i, i)] >= 0.0), "{p}");
    }
}

/// A measurement vastly more confident than a huge prior would leave the posterior
/// variance to rounding (it could come out negative): the correction is refused and the
/// state is unchanged. The same measurement against an ordinary prior is applied.
#[test]
fn a_correction_that_loses_a_variance_to_rounding_is_refused() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    f.update_with(&[obs(2.0, 0.3, 1)], &sensor(0.1, 0.05))
        .unwrap();
    f.set_pose(
        [0.0, 0.0, 0.0],
        &Matrix3::from_diagonal(&Vector3::new(1e30, 1e30, 1.0)),
    )
    .unwrap();
    let before = (f.mean().to_vec(), f.covariance_matrix());
    let err = f
        .update_with(&[obs(2.0, 0.3, 1)], &sensor(1e-9, 1e-9))
        .unwrap_err();
    assert!(matches!(err, FilterError::Numerical(_)), "{err}");
    assert!(err.to_string().contains("rounding"), "{err}");
    assert_eq!((f.mean().to_vec(), f.covariance_matrix()), before);

    f.set_pose(
        [0.0, 0.0, 0.0],
        &Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.1)),
    )
    .unwrap();
    f.update_with(&[obs(2.0, 0.3, 1)], &sensor(1e-3, 1e-3))
        .unwrap();
    let p = f.covariance_matrix();
    assert!((0..p.nrows()).all(|i| p[(i, i)] >= 0.0), "{p}");
}

/// A filter retuned to new noise and gates predicts and gates as one built with them, and
/// keeps its estimate; an invalid configuration is refused and changes nothing.
#[test]
fn retune_takes_noise_and_gates_and_keeps_the_estimate() {
    let old = config(AssociationMode::NearestNeighbour);
    let mut new = old.clone();
    new.motion_noise_std.v_mps = 0.4;
    new.mahalanobis_threshold = 4.0;
    let step = MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.5,
    };
    let predicted = |f: &mut EkfSlam| {
        f.predict(&step).unwrap();
        f.covariance_matrix()
    };
    let mut retuned = EkfSlam::new(&old, [1.0, 2.0, 0.3]).unwrap();
    let mut bad = new.clone();
    bad.mahalanobis_threshold = -1.0;
    assert!(retuned.retune(&bad).is_err());
    assert_eq!(retuned.gates().mahalanobis_threshold, 9.0);
    retuned.retune(&new).unwrap();
    let built = predicted(&mut EkfSlam::new(&new, [1.0, 2.0, 0.3]).unwrap());
    let untouched = predicted(&mut EkfSlam::new(&old, [1.0, 2.0, 0.3]).unwrap());
    let p = predicted(&mut retuned);
    assert_eq!(p, built);
    assert_ne!(p, untouched);
    assert_eq!(retuned.gates().mahalanobis_threshold, 4.0);

    let before = (retuned.mean().to_vec(), retuned.covariance_matrix());
    retuned.retune(&old).unwrap();
    assert_eq!(
        (retuned.mean().to_vec(), retuned.covariance_matrix()),
        before
    );
    assert_eq!(retuned.gates().mahalanobis_threshold, 9.0);
}

/// A run over a ring of 100 landmarks, all in view of every scan (200
/// measurement rows: big enough for the fast kernel to block and use its threads), on
/// `kernel` and `jacobians`; returns the final mean and covariance.
fn dense_scan_run(
    kernel: crate::dense::DenseKernel,
    jacobians: crate::config::JacobianPoint,
) -> (Vec<f64>, DMatrix<f64>) {
    let landmarks: Vec<(f64, f64)> = (0..100)
        .map(|k| {
            let a = k as f64 * 0.0628;
            let r = 9.0 + (k % 4) as f64;
            (r * a.cos(), r * a.sin())
        })
        .collect();
    let mut cfg = config(AssociationMode::Known);
    cfg.kernel = kernel.kernel;
    cfg.kernel_threads = kernel.threads;
    cfg.jacobians = jacobians;
    let mut f = EkfSlam::new(&cfg, [2.0, 0.0, 1.57]).unwrap();
    let mut truth: Vector3<f64> = Vector3::new(2.0, 0.0, 1.57);
    let mut rng = StdRng::seed_from_u64(21);
    let nv = Normal::new(0.0, 0.1).unwrap();
    let nw = Normal::new(0.0, 0.05).unwrap();
    let nr = Normal::new(0.0, 0.1).unwrap();
    let nb = Normal::new(0.0, 0.02).unwrap();
    let (v, w, dt) = (1.0, 0.5, 0.1);
    for _ in 0..40 {
        truth = Vector3::new(
            truth[0] + v * dt * truth[2].cos(),
            truth[1] + v * dt * truth[2].sin(),
            wrap_angle(truth[2] + w * dt),
        );
        f.predict(&MotionInput::Velocity {
            v_mps: v + nv.sample(&mut rng),
            omega_radps: w + nw.sample(&mut rng),
            dt_s: dt,
        })
        .unwrap();
        let scan: Vec<Observation> = landmarks
            .iter()
            .enumerate()
            .filter_map(|(id, &(lx, ly))| {
                let (dx, dy) = (lx - truth[0], ly - truth[1]);
                let r = (dx * dx + dy * dy).sqrt();
                (r < 15.0).then(|| {
                    obs(
                        r + nr.sample(&mut rng),
                        wrap_angle(dy.atan2(dx) - truth[2] + nb.sample(&mut rng)),
                        id as u32,
                    )
                })
            })
            .collect();
        f.update(&scan).unwrap();
    }
    assert_eq!(f.landmark_count(), 100);
    (f.mean().to_vec(), f.covariance_matrix())
}

#[test]
fn the_fast_kernel_gives_the_reference_estimate_to_rounding() {
    use crate::config::JacobianPoint;
    use crate::dense::{DenseKernel, Kernel};
    for jacobians in [JacobianPoint::Standard, JacobianPoint::Invariant] {
        let (x_ref, p_ref) = dense_scan_run(DenseKernel::REFERENCE, jacobians);
        let p_scale = p_ref.amax();
        let x_scale = x_ref.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for threads in [1, 2] {
            let fast = DenseKernel {
                kernel: Kernel::Fast,
                threads,
            };
            let (x, p) = dense_scan_run(fast, jacobians);
            let dx = x
                .iter()
                .zip(&x_ref)
                .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
            let dp = (&p - &p_ref).amax();
            eprintln!(
                "{jacobians:?}, {threads} threads: max |Δx| {dx:e} (max |x| {x_scale}), \
                 max |ΔP| {dp:e} (max |P| {p_scale:e})"
            );
            assert!(
                dx <= 1e-9 * x_scale && dp <= 1e-9 * p_scale,
                "{jacobians:?}, {threads} threads: mean differs by {dx:e}, P by {dp:e}"
            );
            // Rounding differs, the results do not coincide by construction.
            assert!(dp > 0.0, "{jacobians:?}: the fast kernel did not run");
            assert_eq!(p, p.transpose(), "the copy of P is symmetric");
        }
    }
}

// Finite but enormous inputs once put ∞ into the state (found by `ekf-slam fuzz`): each is
// refused or rejected, and the state stays finite.

fn assert_finite(f: &EkfSlam) {
    assert!(f.mean().iter().all(|v| v.is_finite()), "{:?}", f.mean());
    assert!(f.covariance_matrix().iter().all(|v| v.is_finite()));
}

#[test]
fn a_motion_step_beyond_floating_point_is_refused_and_the_state_kept() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.5]).unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.1,
    })
    .unwrap();
    let (mean, cov) = (f.mean().to_vec(), f.covariance_matrix());
    let err = f.predict(&MotionInput::Odometry {
        ds_m: 1e300,
        dtheta_rad: 0.0,
        dt_s: 0.1,
    });
    assert!(matches!(err, Err(FilterError::Numerical(_))), "{err:?}");
    assert_eq!(f.mean(), &mean[..]);
    assert_eq!(f.covariance_matrix(), cov);
}

#[test]
fn a_first_sighting_that_would_overflow_is_rejected_non_finite() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.1,
    })
    .unwrap();
    // A mount 1e300 m off: the landmark is finite, its covariance through σ_θ is not.
    let sensor = SensorSetup {
        mount: SensorMount {
            x_m: 1e300,
            y_m: 0.0,
            yaw_rad: 0.0,
        },
        noise: ObservationNoiseStd {
            range_m: 0.1,
            bearing_rad: 0.02,
        },
    };
    let obs = [Observation {
        range_m: 2.0,
        bearing_rad: 0.3,
        id: Some(4),
    }];
    let report = f.update_with(&obs, &sensor).unwrap();
    assert_eq!(
        report.outcomes,
        vec![ObservationOutcome::Rejected {
            reason: RejectReason::NonFinite
        }]
    );
    assert_eq!(f.landmark_count(), 0);
    assert_finite(&f);
}

#[test]
fn a_sensor_sigma_whose_variance_is_not_normal_is_refused() {
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    let obs = [Observation {
        range_m: 2.0,
        bearing_rad: 0.3,
        id: Some(1),
    }];
    for sigma in [1e160, 1e-170, 5e-324] {
        let sensor = SensorSetup {
            mount: SensorMount::default(),
            noise: ObservationNoiseStd {
                range_m: sigma,
                bearing_rad: 0.02,
            },
        };
        let r = f.update_with(&obs, &sensor);
        assert!(
            matches!(r, Err(FilterError::InvalidInput(_))),
            "{sigma}: {r:?}"
        );
    }
    assert_eq!(f.landmark_count(), 0);
}

#[test]
fn a_pose_covariance_passing_the_relative_tolerance_is_stored_psd() {
    // The tolerance is relative to the largest entry: a variance of −0.01 beside one of
    // 1e37 passes it, and must not enter P as a negative variance.
    let mut f = EkfSlam::new(&config(AssociationMode::Known), [0.0, 0.0, 0.0]).unwrap();
    let cov = Matrix3::new(1e37, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -0.01);
    f.set_pose([1.0, 2.0, 0.3], &cov).unwrap();
    let p = f.pose_covariance();
    assert!((0..3).all(|i| p[(i, i)] >= 0.0), "{p}");
    assert_eq!(p[(2, 2)], 0.0);
}
