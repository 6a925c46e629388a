use super::*;
use msgs::builtin_interfaces::Time;
use msgs::geometry_msgs::{Point, Pose, PoseWithCovariance};
use msgs::mrpt_msgs::SingleRangeBearingObservation;
use msgs::std_msgs::Header;

fn header(t: f64) -> Header {
    Header::new(Time::from_secs_f64(t), "map")
}

fn pose_msg(t: f64, x: f64, y: f64, yaw: f64, var: [f64; 3]) -> PoseWithCovarianceStamped {
    let mut covariance = [0.0; 36];
    covariance[0] = var[0];
    covariance[7] = var[1];
    covariance[35] = var[2];
    PoseWithCovarianceStamped {
        header: header(t),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(x, y, yaw),
            covariance,
        },
    }
}

fn truth_pose(t: f64, x: f64, y: f64, yaw: f64) -> PoseStamped {
    PoseStamped {
        header: header(t),
        pose: Pose::from_xy_yaw(x, y, yaw),
    }
}

#[test]
fn the_95_percent_contour_of_a_diagonal_and_of_a_rotated_covariance() {
    let e = Ellipse::of_covariance(4.0, 0.0, 1.0).unwrap();
    assert!((e.a - (CHI2_2_95 * 4.0).sqrt()).abs() < 1e-12);
    assert!((e.b - CHI2_2_95.sqrt()).abs() < 1e-12);
    assert!(e.angle.abs() < 1e-12);
    // [[2, 1], [1, 2]]: eigenvalues 3 and 1, the major axis along 45°.
    let e = Ellipse::of_covariance(2.0, 1.0, 2.0).unwrap();
    assert!((e.a - (CHI2_2_95 * 3.0).sqrt()).abs() < 1e-12);
    assert!((e.b - CHI2_2_95.sqrt()).abs() < 1e-12);
    assert!((e.angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    // Rounding below zero gives a flat contour, not NaN; a NaN entry gives none.
    let e = Ellipse::of_covariance(1.0, 1.0, 1.0 - 1e-15).unwrap();
    assert!(e.b.is_finite());
    assert!(Ellipse::of_covariance(f64::NAN, 0.0, 1.0).is_none());
}

#[test]
fn a_pose_sets_the_belief_time_and_the_step_from_a_known_step_length() {
    let mut m = ViewModel::new(Some(0.25), Some(128), "test".into());
    m.on_pose(&pose_msg(0.75, 1.0, 2.0, 0.5, [0.04, 0.01, 0.0025]));
    let f = m.take_frame();
    assert_eq!(f.time_s, Some(0.75));
    assert_eq!(f.step, Some(3));
    assert_eq!(f.total_steps, Some(128));
    assert_eq!(f.belief.pose.unwrap()[0], 1.0);
    assert!((f.belief.pose.unwrap()[2] - 0.5).abs() < 1e-12);
    assert!((f.belief.heading_sigma_rad.unwrap() - 0.05).abs() < 1e-12);
    assert!((f.belief.ellipse.unwrap().a - (CHI2_2_95 * 0.04).sqrt()).abs() < 1e-12);
    assert!(f.truth.is_none(), "no truth without ground_truth topics");
    assert!(!m.changed());
}

#[test]
fn the_step_length_is_learnt_from_the_pose_stamps_when_unknown() {
    let mut m = ViewModel::new(None, None, "test".into());
    m.on_pose(&pose_msg(0.0, 0.0, 0.0, 0.0, [0.0; 3]));
    assert_eq!(m.take_frame().step, None);
    m.on_pose(&pose_msg(0.1, 0.0, 0.0, 0.0, [0.0; 3]));
    m.on_pose(&pose_msg(0.2, 0.0, 0.0, 0.0, [0.0; 3]));
    assert_eq!(m.take_frame().step, Some(2));
}

#[test]
fn the_state_gives_each_landmark_its_marginal_contour_in_either_layout() {
    let ids = vec![7, 9];
    let mean = vec![0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0];
    // Joint P: identity * 0.01, landmark 9 with var x 0.04.
    let p = |r: usize, c: usize| match (r, c) {
        (5, 5) => 0.04,
        (r, c) if r == c => 0.01,
        _ => 0.0,
    };
    for state in [
        SlamState::full_from_fn(header(1.0), ids.clone(), mean.clone(), p).unwrap(),
        SlamState::blocks_from_fn(header(1.0), ids.clone(), mean.clone(), p).unwrap(),
    ] {
        let mut m = ViewModel::new(None, None, "test".into());
        m.on_state(&state);
        let f = m.take_frame();
        let l = &f.belief.landmarks;
        assert_eq!(l.len(), 2);
        assert_eq!((l[0].id, l[0].x, l[0].y), (7, 1.0, 2.0));
        assert_eq!((l[1].id, l[1].x, l[1].y), (9, 3.0, 4.0));
        let e = l[1].ellipse.unwrap();
        assert!((e.a - (CHI2_2_95 * 0.04).sqrt()).abs() < 1e-12);
        assert!((e.b - (CHI2_2_95 * 0.01).sqrt()).abs() < 1e-12);
        assert_eq!(f.belief.state_stamp_s, Some(1.0));
    }
    // A state whose lengths do not fit is ignored, not half-drawn.
    let mut m = ViewModel::new(None, None, "test".into());
    m.on_state(&SlamState {
        landmark_ids: vec![1],
        mean: vec![0.0; 3],
        ..SlamState::default()
    });
    assert!(m.take_frame().belief.landmarks.is_empty());
}

#[test]
fn true_landmarks_take_their_ids_from_the_labels() {
    let msg = MarkerArray {
        markers: vec![
            Marker {
                type_: Marker::SPHERE_LIST,
                points: vec![Point::new(1.0, 2.0, 0.0), Point::new(3.0, 4.0, 0.0)],
                ..Marker::default()
            },
            Marker {
                type_: Marker::TEXT_VIEW_FACING,
                text: "L4".into(),
                ..Marker::default()
            },
            Marker {
                type_: Marker::TEXT_VIEW_FACING,
                text: "L11".into(),
                ..Marker::default()
            },
        ],
    };
    let mut m = ViewModel::new(None, None, "test".into());
    m.on_truth_landmarks(&msg);
    let truth = m.take_frame().truth.unwrap();
    assert_eq!(
        truth.landmarks,
        vec![
            TrueLandmark {
                id: Some(4),
                x: 1.0,
                y: 2.0
            },
            TrueLandmark {
                id: Some(11),
                x: 3.0,
                y: 4.0
            }
        ]
    );
}

fn scan(t: f64, mount: Pose) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(Time::from_secs_f64(t), "base_link"),
        sensor_pose_on_robot: mount,
        max_sensor_distance: 5.0,
        sensed_data: vec![SingleRangeBearingObservation {
            range: 2.0,
            yaw: std::f64::consts::FRAC_PI_2,
            pitch: 0.0,
            id: 3,
        }],
        ..ObservationRangeBearing::default()
    }
}

#[test]
fn rays_start_at_the_true_pose_of_the_scan_and_go_through_the_mount() {
    let mut m = ViewModel::new(Some(1.0), None, "test".into());
    m.on_truth_pose(&truth_pose(0.0, 0.0, 0.0, 0.0));
    // The scan at t = 1 arrives before the truth of t = 1: no ray from a stale pose.
    m.on_detections(&scan(1.0, Pose::from_xy_yaw(0.5, 0.0, 0.0)));
    let f = m.take_frame();
    assert_eq!(f.sensor.max_range_m, 5.0);
    assert!(f.sensor.rays.is_empty());
    // Robot at (1, 1) facing +y; sensor 0.5 m ahead of it; bearing +90° points to −x.
    m.on_truth_pose(&truth_pose(1.0, 1.0, 1.0, std::f64::consts::FRAC_PI_2));
    let f = m.take_frame();
    assert!(f.sensor.from_truth);
    let r = &f.sensor.rays[0];
    assert_eq!(r.id, 3);
    assert!((r.from[0] - 1.0).abs() < 1e-12 && (r.from[1] - 1.5).abs() < 1e-12);
    assert!((r.to[0] + 1.0).abs() < 1e-12 && (r.to[1] - 1.5).abs() < 1e-12);
    // The next step's truth ends the scan's rays.
    m.on_truth_pose(&truth_pose(2.0, 1.0, 2.0, 0.0));
    assert!(m.take_frame().sensor.rays.is_empty());
}

#[test]
fn without_truth_rays_start_at_the_estimate_of_the_scan() {
    let mut m = ViewModel::new(Some(1.0), None, "test".into());
    m.on_detections(&scan(1.0, Pose::default()));
    m.on_pose(&pose_msg(1.0, 2.0, 0.0, 0.0, [0.0; 3]));
    let f = m.take_frame();
    assert!(!f.sensor.from_truth);
    let r = &f.sensor.rays[0];
    assert!((r.to[0] - 2.0).abs() < 1e-12 && (r.to[1] - 2.0).abs() < 1e-12);
}

#[test]
fn evaluation_and_update_feed_the_panels_and_the_sparklines() {
    let mut m = ViewModel::new(None, None, "test".into());
    m.on_evaluation(&EvaluationState {
        header: header(2.0),
        position_error_m: 0.1,
        heading_error_rad: 0.01,
        map_rms_m: 0.2,
        landmarks_mapped: 2,
        landmarks_total: 4,
        pose_nees: 1.5,
        wrong_associations: 0,
    });
    let nan2 = [f64::NAN; 2];
    let u = UpdateDetails {
        header: header(2.0),
        jacobians: "invariant".into(),
        nis_dof: 2,
        nis: 0.7,
        outcomes: vec![UpdateDetails::UPDATED, UpdateDetails::INITIALIZED],
        landmark_ids: vec![1, 2],
        reject_reasons: vec![String::new(), String::new()],
        measured: vec![3.0, 0.1, 4.0, -0.2],
        predicted: [vec![2.9, 0.12], nan2.to_vec()].concat(),
        innovation: [vec![0.1, -0.02], nan2.to_vec()].concat(),
        innovation_covariance: [vec![0.02, 0.0, 0.0, 0.003], vec![f64::NAN; 4]].concat(),
        gain_robot: [vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6], vec![f64::NAN; 6]].concat(),
        landmark_position: [nan2.to_vec(), vec![5.0, 6.0]].concat(),
        ..UpdateDetails::default()
    };
    m.on_update(&u);
    let f = m.take_frame();
    let e = f.evaluation.as_ref().unwrap();
    assert!((e.heading_error_deg - 0.01f64.to_degrees()).abs() < 1e-12);
    assert_eq!(f.nees, vec![[2.0, 1.5]]);
    assert_eq!(f.nis, vec![[2.0, 0.7, 2.0]]);
    let ins = f.update.as_ref().unwrap();
    assert_eq!(ins.detections[0].outcome, "updated");
    assert_eq!(ins.detections[0].gain_robot[5], 0.6);
    assert_eq!(ins.detections[1].outcome, "initialized");
    assert_eq!(ins.detections[1].landmark_position, [5.0, 6.0]);
    // Arrays the message left short are NaN, and NaN goes out as JSON null.
    assert!(ins.detections[1].h_robot[0].is_nan());
    let json = serde_json::to_value(&f).unwrap();
    assert!(json["update"]["detections"][1]["predicted"][0].is_null());
    assert_eq!(json["update"]["detections"][1]["landmark_position"][1], 6.0);
}

#[test]
fn long_trajectories_are_thinned_but_keep_the_newest_point() {
    let mut m = ViewModel::new(Some(1.0), None, "test".into());
    for k in 0..(MAX_PATH_POINTS + 10) {
        m.on_truth_pose(&truth_pose(k as f64, k as f64, 0.0, 0.0));
    }
    let path = m.take_frame().truth.unwrap().path;
    assert!(path.len() <= MAX_PATH_POINTS);
    assert_eq!(path.last().unwrap()[0], (MAX_PATH_POINTS + 9) as f64);
    assert_eq!(path[0][0], 0.0);
}

#[test]
fn the_run_and_its_seed_reach_the_page_exactly() {
    let mut m = ViewModel::new(Some(0.25), Some(128), "demo".into());
    let f = m.take_frame();
    assert_eq!(f.run, None);
    let json: serde_json::Value = serde_json::to_value(&f).unwrap();
    assert!(json["run"].is_null());
    // A seed beyond 2^53 would be rounded as a JSON number read by JavaScript.
    let seed = super::super::play::MAX_SEED;
    m.set_run(RunInfo { id: 2, seed });
    assert!(m.changed());
    let json: serde_json::Value = serde_json::to_value(m.take_frame()).unwrap();
    assert_eq!(json["run"]["id"], 2);
    assert_eq!(json["run"]["seed"], "9223372036854775807");
}
