use nalgebra::{DMatrix, SymmetricEigen};

use super::*;
use crate::bearing_only::{geometric_series, PendingKind};
use crate::config::{
    AssociationMode, FilterConfig, MeasurementKind, MotionModelKind, MotionNoiseStd,
    ObservationNoiseStd, PoseStd, SensorMountConfig,
};
use crate::motion_model::MotionInput;
use crate::observation_model::SensorMount;

const SIGMA_B: f64 = 0.01;

fn config(method: BearingOnlyMethod) -> FilterConfig {
    FilterConfig {
        preset: crate::config::Preset::Course,
        motion_model: MotionModelKind::Velocity,
        motion_noise_std: MotionNoiseStd {
            v_mps: 0.02,
            omega_radps: 0.005,
        },
        observation_noise_std: ObservationNoiseStd {
            range_m: 1.0,
            bearing_rad: SIGMA_B,
        },
        initial_pose_std: PoseStd::default(),
        association: AssociationMode::Known,
        mahalanobis_threshold: 9.0,
        sensor_mount: SensorMountConfig::default(),
        mode: FilterMode::Slam,
        jacobians: crate::config::JacobianPoint::Standard,
        update_iterations: 1,
        measurement: MeasurementKind::BearingOnly,
        bearing_only: BearingOnlyConfig {
            method,
            s_min_m: 1.0,
            s_max_m: 10.0,
            ..BearingOnlyConfig::default()
        },
        new_landmark_threshold: None,
        innovation_gate_probability: None,
        jcbb_max_nodes: crate::config::default_jcbb_max_nodes(),
        confirm_count: 1,
        confirm_window_scans: None,
        loop_closure_min_support: 1,
        loop_closure_innovation_ratio: 4.0,
        motion_noise_scaling: crate::config::MotionNoiseScaling::default(),
        range_noise_fraction: 0.0,
        kernel: crate::dense::Kernel::default(),
        kernel_threads: 0,
        linearity_threshold: crate::config::default_linearity_threshold(),
        nis_window: crate::config::default_nis_window(),
        nis_test_probability: crate::config::default_nis_test_probability(),
    }
}

fn bearing_to(pose: [f64; 3], l: [f64; 2]) -> f64 {
    wrap_angle((l[1] - pose[1]).atan2(l[0] - pose[0]) - pose[2])
}

fn sighting(pose: [f64; 3], l: [f64; 2], id: u32) -> Observation {
    Observation {
        range_m: f64::NAN, // ignored in bearing-only mode
        bearing_rad: bearing_to(pose, l),
        id: Some(id),
    }
}

/// Every slot's block tiles the state, the ID map points at points only, `P` is PSD.
fn assert_consistent(f: &EkfSlam) {
    let mut next = 3;
    for (k, s) in f.slots.iter().enumerate() {
        assert_eq!(s.offset, next, "slot {k} offset");
        next += s.kind.dim();
        if s.kind.is_point() {
            assert_eq!(f.by_id[&s.id], k);
        } else {
            assert!(!f.by_id.contains_key(&s.id));
        }
    }
    assert_eq!(next, f.mean.len());
    assert_eq!(next, f.cov.dim());
    assert_eq!(f.by_id.len(), f.landmark_count());
    let p = f.covariance_matrix();
    assert!((&p - p.transpose()).abs().max() == 0.0, "P symmetric");
    let scale = f.cov.max_diagonal().max(1e-300);
    let min_eig = SymmetricEigen::new(p).eigenvalues.min();
    assert!(min_eig > -1e-9 * scale, "P not PSD: λ_min = {min_eig}");
}

fn group_weights(f: &EkfSlam, id: u32) -> Vec<(usize, f64)> {
    f.hypotheses()
        .into_iter()
        .filter(|h| h.landmark_id == id)
        .map(|h| match h.kind {
            PendingKind::Range { index, .. } => (index, h.weight),
            PendingKind::InverseDepth { .. } => (0, h.weight),
        })
        .collect()
}

/// Drives straight along +x at 1 m/s (exact odometry) past `landmark`, one noiseless
/// bearing per 0.1 s step. Returns the filter and, for each step, the live
/// `(index, weight)` list of the landmark's hypotheses.
fn drive_past(
    cfg: &FilterConfig,
    landmark: [f64; 2],
    steps: usize,
) -> (EkfSlam, Vec<Vec<(usize, f64)>>) {
    let mut f = EkfSlam::new(cfg, [0.0, 0.0, 0.0]).unwrap();
    let mut truth = [0.0, 0.0, 0.0];
    let mut history = Vec::new();
    let report = f.update(&[sighting(truth, landmark, 7)]).unwrap();
    assert_eq!(
        report.outcomes,
        vec![ObservationOutcome::Initialized { landmark_id: 7 }]
    );
    history.push(group_weights(&f, 7));
    for _ in 0..steps {
        f.predict(&MotionInput::Velocity {
            v_mps: 1.0,
            omega_radps: 0.0,
            dt_s: 0.1,
        })
        .unwrap();
        truth[0] += 0.1;
        let report = f.update(&[sighting(truth, landmark, 7)]).unwrap();
        assert_eq!(
            report.outcomes,
            vec![ObservationOutcome::Updated { landmark_id: 7 }]
        );
        let w = group_weights(&f, 7);
        if !w.is_empty() {
            let sum: f64 = w.iter().map(|x| x.1).sum();
            assert!((sum - 1.0).abs() < 1e-12, "weights sum to {sum}");
        }
        assert_consistent(&f);
        history.push(w);
    }
    (f, history)
}

#[test]
fn first_sighting_places_the_series_along_the_ray() {
    let cfg = config(BearingOnlyMethod::Simplified);
    let mut f = EkfSlam::new(&cfg, [1.0, 2.0, 0.5]).unwrap();
    let b = 0.3;
    f.update(&[Observation {
        range_m: 123.0,
        bearing_rad: b,
        id: Some(3),
    }])
    .unwrap();
    let h = f.hypotheses();
    let series = geometric_series(1.0, 10.0, 0.3, 3.0).unwrap();
    assert_eq!(h.len(), 3);
    assert_eq!(f.landmark_count(), 0);
    assert_eq!(f.hypothesis_count(), 3);
    assert_eq!(f.pending_landmark_ids(), vec![3]);
    assert!(f.landmark(3).is_none());
    assert_eq!(f.mean().len(), 3 + 6);
    let dir = [(0.5 + b).cos(), (0.5f64 + b).sin()];
    for (j, (hv, s)) in h.iter().zip(&series).enumerate() {
        assert!((hv.weight - 1.0 / 3.0).abs() < 1e-12);
        assert!((hv.x_m - (1.0 + s.range_m * dir[0])).abs() < 1e-12);
        assert!((hv.y_m - (2.0 + s.range_m * dir[1])).abs() < 1e-12);
        // Robot known exactly: P_LL = σ_j² d dᵀ + s_j² σ_b² d⊥ d⊥ᵀ.
        let along = hv.covariance[(0, 0)] * dir[0] * dir[0]
            + 2.0 * hv.covariance[(0, 1)] * dir[0] * dir[1]
            + hv.covariance[(1, 1)] * dir[1] * dir[1];
        assert!((along - s.sigma_m.powi(2)).abs() < 1e-12, "{j}");
        assert!(
            (hv.covariance.trace() - s.sigma_m.powi(2) - (s.range_m * SIGMA_B).powi(2)).abs()
                < 1e-12
        );
        assert_eq!(
            hv.kind,
            PendingKind::Range {
                index: j,
                initial_range_m: s.range_m,
                initial_sigma_m: s.sigma_m
            }
        );
    }
    assert_consistent(&f);
}

#[test]
fn the_hypothesis_at_the_true_range_wins_in_a_noiseless_geometry() {
    // Landmarks at the ranges of hypotheses 0, 1 and 2 (1.43, 4.29, 12.86 m) from the start.
    let series = geometric_series(1.0, 10.0, 0.3, 3.0).unwrap();
    for method in [BearingOnlyMethod::Simplified, BearingOnlyMethod::Federated] {
        for (j, h) in series.iter().enumerate() {
            let b0: f64 = 0.35;
            let l = [h.range_m * b0.cos(), h.range_m * b0.sin()];
            let (f, history) = drive_past(&config(method), l, 150);
            assert_eq!(f.hypothesis_count(), 0, "{method:?} {j}: unresolved");
            let last_multi = history
                .iter()
                .rev()
                .find(|w| w.len() > 1)
                .expect("had several hypotheses");
            let best = last_multi
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
                .0;
            assert_eq!(best, j, "{method:?}: {last_multi:?}");
            let lm = f.landmark(7).expect("resolved into a landmark");
            let err = ((lm.x_m - l[0]).powi(2) + (lm.y_m - l[1]).powi(2)).sqrt();
            assert!(err < 0.05 * h.range_m, "{method:?} {j}: error {err}");
        }
    }
}

#[test]
fn pruning_marginalises_exactly() {
    let cfg = config(BearingOnlyMethod::Simplified);
    let mut f = EkfSlam::new(
        &FilterConfig {
            initial_pose_std: PoseStd {
                x_m: 0.1,
                y_m: 0.1,
                theta_rad: 0.05,
            },
            ..cfg
        },
        [0.0, 0.0, 0.0],
    )
    .unwrap();
    f.update(&[
        sighting([0.0; 3], [3.0, 1.0], 1),
        sighting([0.0; 3], [1.0, 4.0], 2),
    ])
    .unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.1,
        dt_s: 0.5,
    })
    .unwrap();
    let before_p = f.covariance_matrix();
    let before_x = f.mean().to_vec();
    assert_eq!(f.slots.len(), 6);
    // Landmark 1: hypothesis 0 below τ/3, hypothesis 2 just above; landmark 2: 0 and 1 below.
    let set = |f: &mut EkfSlam, k: usize, w: f64| {
        if let FeatureKind::Hypothesis(h) = &mut f.slots[k].kind {
            h.log_weight = w.ln();
        }
    };
    let tau = f.config.bearing_only.prune_tau;
    for (k, w) in [
        (0, 0.5 * tau / 3.0),
        (1, 1.0 - 2.0 * tau / 3.0),
        (2, 1.5 * tau / 3.0),
        (3, 1e-9),
        (4, 1e-6),
        (5, 1.0),
    ] {
        set(&mut f, k, w);
    }
    f.prune_hypotheses(tau);
    assert_consistent(&f);
    // Kept: slots 1, 2 (landmark 1) and 5 (landmark 2, now a point).
    let keep: Vec<usize> = [0, 1, 2].into_iter().chain(5..9).chain(13..15).collect();
    let expected = DMatrix::from_fn(keep.len(), keep.len(), |i, j| before_p[(keep[i], keep[j])]);
    assert_eq!(f.covariance_matrix(), expected);
    let x: Vec<f64> = keep.iter().map(|&i| before_x[i]).collect();
    assert_eq!(f.mean(), &x[..]);
    assert_eq!(f.landmark_ids().collect::<Vec<_>>(), vec![2]);
    let w = group_weights(&f, 1);
    assert_eq!(w.len(), 2);
    assert!((w.iter().map(|x| x.1).sum::<f64>() - 1.0).abs() < 1e-12);
    assert_eq!(f.landmark(2).unwrap().x_m, before_x[13]);
}

#[test]
fn simplified_corrects_only_the_best_federated_corrects_all() {
    // Robot known exactly and not moved: a hypothesis moves only if it gets a row.
    for (method, moved) in [
        (BearingOnlyMethod::Simplified, 1),
        (BearingOnlyMethod::Federated, 3),
    ] {
        let mut f = EkfSlam::new(&config(method), [0.0, 0.0, 0.0]).unwrap();
        f.update(&[Observation {
            range_m: 0.0,
            bearing_rad: 0.2,
            id: Some(0),
        }])
        .unwrap();
        let before = f.hypotheses();
        let report = f
            .update(&[Observation {
                range_m: 0.0,
                bearing_rad: 0.21,
                id: Some(0),
            }])
            .unwrap();
        assert_eq!(report.nis_dof, moved);
        let after = f.hypotheses();
        let n = before
            .iter()
            .zip(&after)
            .filter(|(a, b)| (a.x_m - b.x_m).abs() + (a.y_m - b.y_m).abs() > 1e-9)
            .count();
        assert_eq!(n, moved, "{method:?}");
        assert_eq!(f.pose(), [0.0, 0.0, 0.0]);
    }
}

#[test]
fn federated_shares_split_one_measurement() {
    // One hypothesis (N_g = 1) with FIS is an ordinary bearing update; with N hypotheses of
    // equal weight (n = 0) each row has R·N.
    let mut cfg = config(BearingOnlyMethod::Federated);
    cfg.bearing_only.fis_exponent = 0.0;
    let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
    f.update(&[sighting([0.0; 3], [2.0, 0.0], 0)]).unwrap();
    let index = StateIndex::build(&f.slots);
    let group = &index.groups[&0];
    let p = f
        .predict_point(
            group[0],
            Some(0.01),
            SIGMA_B * SIGMA_B,
            &SensorMount::default(),
        )
        .unwrap();
    // Reproduce the federated row of hypothesis 0 and compare its posterior.
    let mut g = f.clone();
    let mut row = p.block.clone();
    row.r[(0, 0)] *= 3.0;
    let mut rows = vec![row];
    for &k in &group[1..] {
        let mut b = g
            .predict_point(k, Some(0.01), SIGMA_B * SIGMA_B, &SensorMount::default())
            .unwrap()
            .block;
        b.r[(0, 0)] *= 3.0;
        rows.push(b);
    }
    g.joint_update(&rows).unwrap();
    f.update(&[Observation {
        range_m: 0.0,
        bearing_rad: 0.01,
        id: Some(0),
    }])
    .unwrap();
    assert!((f.covariance_matrix() - g.covariance_matrix()).abs().max() < 1e-15);
}

#[test]
fn a_hypothesis_beyond_the_sensor_range_loses_weight_when_detected() {
    for (max_range, expect_far) in [(None, 1.0 / 3.0), (Some(5.0), 0.0)] {
        let mut cfg = config(BearingOnlyMethod::Simplified);
        cfg.bearing_only.max_range_m = max_range;
        let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
        f.update(&[sighting([0.0; 3], [4.0, 0.0], 0)]).unwrap();
        f.update(&[sighting([0.0; 3], [4.0, 0.0], 0)]).unwrap();
        let w = group_weights(&f, 0);
        // v_far = Φ((5 − 12.86)/3.86) ≈ 0.021 < 0.05: its weight is multiplied by it.
        let far = w.iter().find(|x| x.0 == 2).map_or(0.0, |x| x.1);
        if expect_far > 0.0 {
            assert!((far - expect_far).abs() < 1e-3, "{w:?}");
        } else {
            assert!(far < 0.03 && far > 0.0, "{w:?}");
        }
    }
}

#[test]
fn a_missed_detection_removes_a_hypothesis_that_predicted_it_visible() {
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.bearing_only.max_range_m = Some(3.0);
    cfg.bearing_only.detection_probability = 1.0;
    let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
    f.update(&[sighting([0.0; 3], [2.0, 0.0], 0)]).unwrap();
    // Hypothesis 0 (1.43 ± 0.43 m) is visible for sure; 1 (v ≈ 0.16) and 2 (v ≈ 0) are
    // not confidently visible: no evidence about them.
    let report = f.update(&[]).unwrap();
    assert!(report.outcomes.is_empty() && report.nis.is_none());
    let w = group_weights(&f, 0);
    assert_eq!(
        w.iter().map(|x| x.0).collect::<Vec<_>>(),
        vec![1, 2],
        "{w:?}"
    );
    assert!((w[0].1 - 0.5).abs() < 1e-9);
    assert_consistent(&f);
    // A rejected detection of the ID is not a miss.
    let mut g = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
    g.update(&[sighting([0.0; 3], [2.0, 0.0], 0)]).unwrap();
    let r = g
        .update(&[Observation {
            range_m: 1.0,
            bearing_rad: f64::NAN,
            id: Some(0),
        }])
        .unwrap();
    assert_eq!(
        r.outcomes,
        vec![ObservationOutcome::Rejected {
            reason: RejectReason::NonFinite
        }]
    );
    assert_eq!(g.hypothesis_count(), 3);
}

#[test]
fn bad_bearings_are_rejected_and_ranges_ignored() {
    let mut f = EkfSlam::new(&config(BearingOnlyMethod::Simplified), [0.0; 3]).unwrap();
    let before = f.clone();
    let r = f
        .update(&[
            Observation {
                range_m: 1.0,
                bearing_rad: f64::NAN,
                id: Some(1),
            },
            Observation {
                range_m: 1.0,
                bearing_rad: 4.0,
                id: Some(2),
            },
            Observation {
                range_m: 1.0,
                bearing_rad: 0.1,
                id: None,
            },
        ])
        .unwrap();
    assert_eq!(
        r.outcomes,
        vec![
            ObservationOutcome::Rejected {
                reason: RejectReason::NonFinite
            },
            ObservationOutcome::Rejected {
                reason: RejectReason::BearingOutOfRange
            },
            ObservationOutcome::Rejected {
                reason: RejectReason::MissingId
            },
        ]
    );
    assert_eq!(f.mean(), before.mean());
    assert_eq!(f.hypothesis_count(), 0);
    let e = validate_bearing(f64::NAN).unwrap_err();
    assert!(
        e.to_string().contains("bearing_rad") && e.to_string().contains("NaN"),
        "{e}"
    );
    // NaN and negative ranges are ignored, not rejected.
    for range_m in [f64::NAN, -3.0, f64::INFINITY] {
        let r = f
            .update(&[Observation {
                range_m,
                bearing_rad: 0.1,
                id: Some(9),
            }])
            .unwrap();
        assert!(r.outcomes[0].landmark_id() == Some(9), "{r:?}");
    }
    // Bad noise is an error.
    let mut s = f.default_sensor();
    s.noise.bearing_rad = 0.0;
    assert!(f.update_with(&[], &s).is_err());
}

#[test]
fn bearing_only_requires_known_association() {
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.association = AssociationMode::NearestNeighbour;
    let e = EkfSlam::new(&cfg, [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("association"), "{e}");
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.bearing_only.s_min_m = 20.0;
    let e = EkfSlam::new(&cfg, [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("s_min_m"), "{e}");
}

#[test]
fn removing_a_pending_landmark_drops_all_its_hypotheses() {
    let mut f = EkfSlam::new(&config(BearingOnlyMethod::Simplified), [0.0; 3]).unwrap();
    f.update(&[
        sighting([0.0; 3], [2.0, 1.0], 4),
        sighting([0.0; 3], [1.0, 2.0], 5),
    ])
    .unwrap();
    assert!(f.remove_landmark(4));
    assert!(!f.remove_landmark(4));
    assert_eq!(f.pending_landmark_ids(), vec![5]);
    assert_consistent(&f);
}

#[test]
fn odometry_only_places_hypotheses_and_ignores_the_rest() {
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.mode = FilterMode::OdometryOnly;
    let mut f = EkfSlam::new(&cfg, [0.0; 3]).unwrap();
    f.update(&[sighting([0.0; 3], [2.0, 1.0], 4)]).unwrap();
    let r = f.update(&[sighting([0.0; 3], [2.0, 1.0], 4)]).unwrap();
    assert_eq!(
        r.outcomes,
        vec![ObservationOutcome::Ignored { landmark_id: 4 }]
    );
    assert!(r.nis.is_none());
}

#[test]
fn inverse_depth_feature_converges_and_becomes_a_point() {
    let cfg = config(BearingOnlyMethod::InverseDepth);
    let l = [6.0, 2.0];
    let mut f = EkfSlam::new(&cfg, [0.0, 0.0, 0.0]).unwrap();
    f.update(&[sighting([0.0; 3], l, 7)]).unwrap();
    assert_eq!(f.mean().len(), 3 + 4);
    assert_eq!(f.landmark_count(), 0);
    let h = f.hypotheses();
    assert_eq!(h.len(), 1);
    let PendingKind::InverseDepth {
        inverse_depth_per_m,
        linearity_index,
        ..
    } = h[0].kind
    else {
        panic!("{h:?}")
    };
    assert_eq!(inverse_depth_per_m, 0.5);
    assert!(linearity_index > 0.1);
    let mut truth = [0.0, 0.0, 0.0];
    let mut converted_at = None;
    for step in 1..=100 {
        f.predict(&MotionInput::Velocity {
            v_mps: 1.0,
            omega_radps: 0.0,
            dt_s: 0.1,
        })
        .unwrap();
        truth[0] += 0.1;
        f.update(&[sighting(truth, l, 7)]).unwrap();
        assert_consistent(&f);
        if converted_at.is_none() && f.landmark(7).is_some() {
            converted_at = Some(step);
            assert_eq!(f.mean().len(), 3 + 2);
            assert_eq!(f.hypothesis_count(), 0);
        }
    }
    assert!(converted_at.is_some(), "never converted");
    let lm = f.landmark(7).unwrap();
    let err = ((lm.x_m - l[0]).powi(2) + (lm.y_m - l[1]).powi(2)).sqrt();
    assert!(err < 0.1, "error {err}");
}

#[test]
fn a_landmark_missing_from_the_previous_scan_is_not_near() {
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.bearing_only.max_range_m = Some(3.0);
    cfg.bearing_only.detection_probability = 1.0;
    // Without a previous scan: the whole series.
    let mut f = EkfSlam::new(&cfg, [0.0; 3]).unwrap();
    f.update(&[sighting([0.0; 3], [2.9, 0.0], 0)]).unwrap();
    assert_eq!(f.hypothesis_count(), 3);
    // After an empty scan from nearly the same pose, hypothesis 0 (1.43 ± 0.43 m) would
    // have been seen for sure: it is gone at birth; 1 and 2 were not confidently visible.
    let mut f = EkfSlam::new(&cfg, [0.0; 3]).unwrap();
    f.update(&[]).unwrap();
    f.predict(&MotionInput::Velocity {
        v_mps: 1.0,
        omega_radps: 0.0,
        dt_s: 0.1,
    })
    .unwrap();
    let r = f
        .update(&[sighting([0.1, 0.0, 0.0], [3.0, 0.0], 0)])
        .unwrap();
    assert_eq!(
        r.outcomes,
        vec![ObservationOutcome::Initialized { landmark_id: 0 }]
    );
    let w = group_weights(&f, 0);
    assert_eq!(
        w.iter().map(|x| x.0).collect::<Vec<_>>(),
        vec![1, 2],
        "{w:?}"
    );
    assert!((w.iter().map(|x| x.1).sum::<f64>() - 1.0).abs() < 1e-12);
    assert_consistent(&f);
}

#[test]
fn hypotheses_that_converged_onto_each_other_are_merged() {
    let mut f = EkfSlam::new(&config(BearingOnlyMethod::Federated), [0.0; 3]).unwrap();
    f.update(&[sighting([0.0; 3], [3.0, 1.0], 0)]).unwrap();
    // Move hypothesis 2 onto hypothesis 1 (well within 1σ of it), weights 0.2 / 0.5 / 0.3.
    let (o1, o2) = (f.slots[1].offset, f.slots[2].offset);
    f.mean[o2] = f.mean[o1] + 0.01;
    f.mean[o2 + 1] = f.mean[o1 + 1];
    for (k, w) in [(0, 0.2), (1, 0.5), (2, 0.3f64)] {
        if let FeatureKind::Hypothesis(h) = &mut f.slots[k].kind {
            h.log_weight = w.ln();
        }
    }
    f.prune_hypotheses(1e-3);
    assert_consistent(&f);
    let w = group_weights(&f, 0);
    assert_eq!(w.len(), 2, "{w:?}");
    assert_eq!(w[0].0, 0);
    assert!((w[0].1 - 0.2).abs() < 1e-12);
    assert_eq!(w[1].0, 1);
    assert!((w[1].1 - 0.8).abs() < 1e-12);
}

#[test]
fn range_bearing_only_options_are_refused_in_bearing_only_mode() {
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.update_iterations = 3;
    let e = EkfSlam::new(&cfg, [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("filter.update_iterations"), "{e}");
    let mut cfg = config(BearingOnlyMethod::Simplified);
    cfg.jacobians = crate::config::JacobianPoint::FirstEstimates;
    let e = EkfSlam::new(&cfg, [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("filter.jacobians"), "{e}");
}
