use super::*;
use crate::node::params::{default_filter_config, NodeParams};
use msgs::geometry_msgs::Pose;
use msgs::mrpt_msgs::SingleRangeBearingObservation;
use msgs::std_msgs::Header;

fn settings() -> SlamNodeSettings {
    SlamNodeSettings {
        filter: default_filter_config(),
        node: NodeParams {
            odometry_source: crate::node::input_queue::OdometrySource::Twist,
            ..NodeParams::default()
        },
        use_sim_time: false,
    }
}

fn odom(t: f64, v: f64) -> Odometry {
    let mut o = Odometry {
        header: Header::new(Time::from_secs_f64(t), "odom"),
        child_frame_id: "base_link".into(),
        ..Default::default()
    };
    o.pose.pose = Pose::from_xy_yaw(v * t, 0.0, 0.0);
    o.twist.twist.linear.x = v;
    o
}

fn dets(t: f64, data: Vec<(f64, f64, i32)>) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(Time::from_secs_f64(t), "base_link"),
        sensor_std_range: 0.1,
        sensor_std_yaw: 0.02,
        sensed_data: data
            .into_iter()
            .map(|(range, yaw, id)| SingleRangeBearingObservation {
                range,
                yaw,
                pitch: 0.0,
                id,
            })
            .collect(),
        ..Default::default()
    }
}

#[test]
fn hostile_input_is_counted_and_never_reaches_the_filter() {
    let mut c = Core::new(settings(), None).unwrap();
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(0.5, 1.0));
    c.on_detections(&dets(0.5, vec![(2.0, 0.1, 1), (3.0, -0.4, 2)]), 0.0);
    let before = c.filter.clone();
    let pi = std::f64::consts::PI;
    c.on_detections(
        &dets(
            0.5,
            vec![
                (f64::NAN, 0.0, 3),
                (f64::INFINITY, 0.0, 4),
                (-1.0, 0.0, 5),
                (1.0, 4.0, 6),
                (1.0, -pi - 0.1, 7),
                (1.0, 0.0, 8),
                (1.5, 0.2, 8),
            ],
        ),
        0.0,
    );
    c.on_detections(&dets(0.5, vec![(1.0, 0.0, 9); 10_001]), 0.0);
    let mut frame = dets(0.5, vec![(1.0, 0.0, 10)]);
    frame.header.frame_id = "camera".into();
    c.on_detections(&frame, 0.0);
    c.on_detections(&dets(0.2, vec![(1.0, 0.0, 11)]), 0.0); // before the last detection
    c.on_odometry(&odom(0.4, 1.0));
    let mut nan = odom(0.6, 1.0);
    nan.pose.pose.position.x = f64::NAN;
    c.on_odometry(&nan);
    // Nothing changed the filter but the (empty) update of the all-bad message.
    assert_eq!(c.filter.mean(), before.mean());
    assert_eq!(c.filter.landmark_count(), 2);
    let k = &c.counters;
    assert_eq!(k.dropped(DropReason::NonFiniteDetection), 2);
    assert_eq!(k.dropped(DropReason::NegativeRange), 1);
    assert_eq!(k.dropped(DropReason::BearingOutOfRange), 2);
    assert_eq!(k.dropped(DropReason::DuplicateId), 2);
    assert_eq!(k.dropped(DropReason::TooManyDetections), 1);
    assert_eq!(k.dropped(DropReason::DetectionUnexpectedFrame), 1);
    assert_eq!(k.dropped(DropReason::DetectionStampBackwards), 1);
    assert_eq!(k.dropped(DropReason::OdometryStampNotIncreasing), 1);
    assert_eq!(k.dropped(DropReason::OdometryNonFinite), 1);
    let total = k.dropped_total();
    let warnings = c.take_warnings();
    assert_eq!(warnings.len() as u64, total);
    assert!(warnings
        .iter()
        .any(|(r, m)| *r == "detection_unexpected_frame" && m.contains("camera")));
}

#[test]
fn outputs_follow_the_estimate() {
    let mut c = Core::new(settings(), None).unwrap();
    assert!(c.tf_output().is_none());
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(1.0, 1.0));
    c.on_detections(&dets(1.0, vec![(2.0, 0.1, 1)]), 0.0);
    assert!(c.pose_dirty && c.markers_dirty && c.state_dirty);
    let stamp = c.estimate_stamp(Time::ZERO);
    assert_eq!(stamp, Time { sec: 1, nanosec: 0 });
    let pose = c.pose_output(stamp);
    assert!((pose.pose.pose.position.x - 1.0).abs() < 1e-12);
    let tf = c.tf_output().unwrap();
    // Odometry and estimate agree here: map → odom is the identity.
    assert!(tf.transforms[0].transform.translation.x.abs() < 1e-12);
    let markers = c.markers_output(stamp);
    let state = c.state_output(stamp);
    assert_eq!(state.landmark_ids, vec![1]);
    assert_eq!(markers.markers[0].points.len(), 1);
    assert_eq!(c.path_output().poses.len(), 1);
    assert!(!c.pose_dirty && !c.markers_dirty && !c.state_dirty && !c.path_dirty);
}

#[test]
fn one_pose_per_stamp_carrying_the_correction() {
    let mut c = Core::new(settings(), None).unwrap();
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(1.0, 1.0));
    let t1 = c.estimate_stamp(Time::ZERO);
    // Prediction only: a detection at the same stamp may still come.
    assert!(!c.pose_due(t1, 10.0, false));
    assert!(!c.pose_due(t1, 10.0 + POSE_SETTLE_S / 2.0, false));
    c.on_detections(&dets(1.0, vec![(2.0, 0.1, 1), (2.5, -0.3, 2)]), 10.01);
    // The scan is in: due at once.
    assert!(c.pose_due(t1, 10.011, false));
    c.pose_output(t1);
    c.on_odometry(&odom(2.0, 2.0));
    let t2 = c.estimate_stamp(Time::ZERO);
    assert!(!c.pose_due(t2, 11.0, false));
    let predicted = c.filter.pose();
    c.on_detections(&dets(2.0, vec![(1.1, 0.2, 1), (1.4, -0.6, 2)]), 11.001);
    assert_ne!(
        c.filter.pose(),
        predicted,
        "the re-observation corrects the pose"
    );
    assert!(c.pose_due(t2, 11.002, false));
    let pose = c.pose_output(t2);
    assert_eq!(pose.pose.pose.position.x, c.filter.pose()[0]);
    // A second detection message at the published stamp corrects the estimate again,
    // but the stamp is never published twice, not even when forced ...
    let corrected = c.filter.pose();
    c.on_detections(&dets(2.0, vec![(1.05, 0.21, 1)]), 11.01);
    assert_ne!(c.filter.pose(), corrected);
    assert!(c.pose_dirty);
    assert!(!c.pose_due(t2, 12.0, true));
    // ... it goes out with the next odometry's stamp.
    assert!(c.pose_superseded_by(3_000_000_000));
    assert!(!c.pose_superseded_by(2_000_000_000));
    c.on_odometry(&odom(3.0, 3.0));
    let t3 = c.estimate_stamp(Time::ZERO);
    assert!(!c.pose_due(t3, 13.0, false));
    assert!(c.pose_due(t3, 13.0 + 2.0 * POSE_SETTLE_S, false));
    assert_eq!(c.pose_output(t3).header.stamp, t3);
    assert!(!c.pose_due(t3, 14.0, true));
}

#[test]
fn pause_ignores_detections_and_keeps_predicting_until_resume() {
    let mut c = Core::new(settings(), None).unwrap();
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(0.5, 1.0));
    c.on_detections(&dets(0.5, vec![(2.0, 0.1, 1)]), 0.0);
    assert_eq!(c.filter.landmark_count(), 1);

    assert!(c.set_paused(true).is_ok());
    let again = c.set_paused(true).unwrap_err();
    assert!(again.contains("already paused"), "{again}");
    c.on_detections(&dets(0.5, vec![(3.0, -0.4, 2)]), 0.0);
    c.on_odometry(&odom(1.0, 1.0));
    assert_eq!(
        c.filter.landmark_count(),
        1,
        "a paused node mapped a landmark"
    );
    assert_eq!(c.counters.ignored_while_paused, 1);
    assert!(
        (c.filter.pose()[0] - 1.0).abs() < 1e-9,
        "odometry stopped while paused"
    );
    assert!(c
        .counters
        .summary_line()
        .contains("1 detection messages ignored while paused"));

    assert!(c.set_paused(false).is_ok());
    assert!(c.set_paused(false).unwrap_err().contains("not paused"));
    c.on_odometry(&odom(1.5, 1.0));
    c.on_detections(&dets(1.5, vec![(3.0, -0.4, 2)]), 0.0);
    c.on_odometry(&odom(2.0, 1.0));
    assert_eq!(c.filter.landmark_count(), 2);
}

#[test]
fn reset_starts_over_at_the_initial_pose_with_an_empty_map() {
    let mut c = Core::new(settings(), None).unwrap();
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(0.5, 1.0));
    c.on_detections(&dets(0.5, vec![(2.0, 0.1, 1), (3.0, -0.4, 2)]), 0.0);
    c.on_odometry(&odom(1.0, 1.0));
    let fresh = Core::new(settings(), None).unwrap().filter;

    let said = c.reset().unwrap();
    assert!(said.contains("2 landmarks"), "{said}");
    assert_eq!(
        (c.filter.mean(), c.filter.landmark_count()),
        (fresh.mean(), 0)
    );
    assert!(c.state_dirty && c.markers_dirty && c.pose_dirty);
    // The next odometry only sets the time origin: no prediction across the reset.
    let predictions = c.counters.predictions;
    c.on_odometry(&odom(5.0, 1.0));
    assert_eq!(c.counters.predictions, predictions);
    assert_eq!(c.filter.pose(), fresh.pose());
    c.on_odometry(&odom(5.5, 1.0));
    assert!((c.filter.pose()[0] - 0.5).abs() < 1e-9);
    assert!(c.counters.odometry_accepted >= 5, "counters keep counting");
}

#[test]
fn set_pose_takes_a_pose_in_the_map_frame_and_refuses_others() {
    use msgs::geometry_msgs::PoseWithCovariance;
    let mut c = Core::new(settings(), None).unwrap();
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(0.5, 1.0));
    c.on_detections(&dets(0.5, vec![(2.0, 0.1, 1)]), 0.0);
    let map = c.filter.mean()[3..].to_vec();
    let mut cov = [0.0; 36];
    (cov[0], cov[7], cov[35]) = (0.04, 0.09, 0.01);
    let msg = |frame: &str| PoseWithCovarianceStamped {
        header: Header::new(Time::from_secs_f64(0.5), frame),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(3.0, -2.0, 1.0),
            covariance: cov,
        },
    };
    let err = c.set_pose(&msg("odom")).unwrap_err();
    assert!(err.contains("expected `map`"), "{err}");
    assert!(
        (c.filter.pose()[0] - 0.5).abs() < 1e-9,
        "a refused pose moved the robot"
    );

    let said = c.set_pose(&msg("map")).unwrap();
    assert!(said.contains("the map is kept"), "{said}");
    let pose = c.filter.pose();
    assert!((pose[0] - 3.0).abs() < 1e-12 && (pose[1] + 2.0).abs() < 1e-12);
    assert!((pose[2] - 1.0).abs() < 1e-12);
    assert_eq!(&c.filter.mean()[3..], &map[..]);
    assert!((c.filter.pose_covariance()[(1, 1)] - 0.09).abs() < 1e-15);
    assert!(c.pose_dirty && c.state_dirty);
}

fn static_mount(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> TFMessage {
    use msgs::geometry_msgs::{Transform, TransformStamped, Vector3};
    let p = Pose::from_xy_yaw(x, y, yaw);
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(Time::ZERO, parent),
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3::new(p.position.x, p.position.y, 0.0),
                rotation: p.orientation,
            },
        }],
    }
}

#[test]
fn detections_in_a_mounted_frame_equal_those_in_base_frame_with_the_mount() {
    let (x, y, yaw) = (0.3, -0.2, 0.4);
    let scans = [
        (0.5, vec![(2.0, 0.1, 1), (3.0, -0.4, 2)]),
        (1.0, vec![(1.6, 0.2, 1), (2.6, -0.5, 2)]),
    ];
    let run = |in_camera: bool| {
        let mut c = Core::new(settings(), None).unwrap();
        c.on_tf(&static_mount("base_link", "camera_link", x, y, yaw), true);
        c.on_odometry(&odom(0.0, 0.0));
        for (t, data) in &scans {
            c.on_odometry(&odom(*t, 1.0));
            let mut m = dets(*t, data.clone());
            if in_camera {
                m.header.frame_id = "camera_link".into();
            } else {
                m.sensor_pose_on_robot = Pose::from_xy_yaw(x, y, yaw);
            }
            c.on_detections(&m, 0.0);
        }
        assert_eq!(c.counters.dropped_total(), 0, "{:?}", c.take_warnings());
        c.filter
    };
    let (camera, base) = (run(true), run(false));
    assert_eq!(camera.landmark_count(), 2);
    for (a, b) in camera.mean().iter().zip(base.mean()) {
        assert!(
            (a - b).abs() < 1e-9,
            "{:?} vs {:?}",
            camera.mean(),
            base.mean()
        );
    }
}

#[test]
fn a_frame_without_a_transform_is_dropped_naming_the_missing_transform() {
    let mut c = Core::new(settings(), None).unwrap();
    c.on_tf(&static_mount("base_link", "lidar", 0.1, 0.0, 0.0), true);
    c.on_odometry(&odom(0.0, 0.0));
    c.on_odometry(&odom(0.5, 1.0));
    let mut m = dets(0.5, vec![(2.0, 0.1, 1)]);
    m.header.frame_id = "camera_link".into();
    c.on_detections(&m, 0.0);
    assert_eq!(c.counters.dropped(DropReason::DetectionUnexpectedFrame), 1);
    let w = c.take_warnings();
    assert!(
        w.iter().any(|(k, msg)| *k == "detection_unexpected_frame"
            && msg.contains("no transform base_link → camera_link on /tf_static or /tf")),
        "{w:?}"
    );
    // With TF for detections off, a known transform is not used either.
    let mut s = settings();
    s.node.use_tf_for_detections = false;
    let mut c = Core::new(s, None).unwrap();
    c.on_tf(
        &static_mount("base_link", "camera_link", 0.1, 0.0, 0.0),
        true,
    );
    c.on_detections(&m, 0.0);
    assert_eq!(c.counters.dropped(DropReason::DetectionUnexpectedFrame), 1);
    assert!(c.take_warnings()[0]
        .1
        .contains("use_tf_for_detections is off"));
}

#[test]
fn odometry_from_tf_gives_the_pose_delta_estimate_and_the_topic_is_ignored() {
    use crate::node::input_queue::OdometrySource;
    use msgs::geometry_msgs::{Transform, TransformStamped, Vector3};
    let with = |source| {
        let mut s = settings();
        s.node.odometry_source = source;
        Core::new(s, None).unwrap()
    };
    let (mut by_topic, mut by_tf) = (with(OdometrySource::PoseDelta), with(OdometrySource::Tf));
    for k in 0..6 {
        let t = 0.5 * k as f64;
        let o = odom(t, 1.0);
        let p = &o.pose.pose;
        let tf = TFMessage {
            transforms: vec![TransformStamped {
                header: Header::new(o.header.stamp, "odom"),
                child_frame_id: "/base_link".into(),
                transform: Transform {
                    translation: Vector3::new(p.position.x, p.position.y, 0.0),
                    rotation: p.orientation,
                },
            }],
        };
        by_topic.on_odometry(&o);
        by_tf.on_tf(&tf, false);
        by_tf.on_odometry(&o); // ignored: the odometry is the transform
        if k % 2 == 1 {
            let d = dets(t, vec![(2.0, 0.1, 1), (3.0, -0.4, 2)]);
            by_topic.on_detections(&d, 0.0);
            by_tf.on_detections(&d, 0.0);
        }
    }
    assert_eq!(by_tf.filter.landmark_count(), 2);
    assert_eq!(by_tf.filter.mean(), by_topic.filter.mean());
    assert_eq!(
        by_tf.filter.covariance_matrix(),
        by_topic.filter.covariance_matrix()
    );
    assert_eq!(by_tf.counters.odometry_accepted, 6);
    assert!(by_tf
        .take_warnings()
        .iter()
        .any(|(k, m)| *k == "odometry_topic_ignored" && m.contains("odometry_source is tf")));
}

#[test]
fn the_time_jump_rule() {
    let s = 1_000_000_000;
    let mut r = TimeJumpRule::new(3.0);
    assert_eq!(r.observe(10 * s), TimeStep::Take);
    assert_eq!(r.observe(12 * s), TimeStep::Take);
    // Back by the threshold or less: reordering, not a jump; the newest stamp stays.
    assert_eq!(r.observe(9 * s), TimeStep::Take);
    assert_eq!(r.newest_ns, Some(12 * s));
    // Back by more, once: held; the next input on the old timeline releases it.
    assert_eq!(r.observe(2 * s), TimeStep::Hold);
    assert_eq!(r.observe(12 * s + 1), TimeStep::Release);
    assert_eq!(r.newest_ns, Some(12 * s + 1));
    // Back by more, twice: time jumped back at the first of them, and restarts there.
    assert_eq!(r.observe(s), TimeStep::Hold);
    assert_eq!(r.observe(s + 5), TimeStep::Jump(11 * s + 1));
    assert_eq!(r.newest_ns, Some(s + 5));
    assert_eq!(r.observe(s + 6), TimeStep::Take);
    // The confirming input may be the older of the two.
    assert_eq!(r.observe(1000 * s), TimeStep::Take, "forward is no jump");
    assert_eq!(r.observe(7 * s), TimeStep::Hold);
    assert_eq!(r.observe(6 * s), TimeStep::Jump(993 * s));
    assert_eq!(r.newest_ns, Some(7 * s));
    // 0 turns the rule off.
    let mut off = TimeJumpRule::new(0.0);
    off.observe(1000 * s);
    assert_eq!(off.observe(0), TimeStep::Take);
    assert_eq!(off.observe(0), TimeStep::Take);
}

/// Drives one run: odometry every 0.1 s for 3 s, a scan of two landmarks every 0.5 s.
fn drive(c: &mut Core) {
    for k in 0..=30 {
        let t = f64::from(k) * 0.1;
        c.on_odometry(&odom(t, 0.5));
        if k % 5 == 0 {
            c.on_detections(&dets(t, vec![(3.0 - 0.5 * t, 0.2, 1), (4.0, -0.3, 2)]), 0.0);
        }
    }
}

#[test]
fn a_jump_back_in_time_resets_the_filter_and_the_next_run_equals_a_fresh_one() {
    let mut fresh = Core::new(settings(), None).unwrap();
    drive(&mut fresh);
    assert_eq!(fresh.counters.time_jump_resets, 0);

    let mut c = Core::new(settings(), None).unwrap();
    // A first, longer run up to t = 20 s, then the source restarts at 0.
    for k in 0..=200 {
        c.on_odometry(&odom(f64::from(k) * 0.1, 0.3));
    }
    c.on_detections(&dets(20.0, vec![(2.0, 0.0, 7)]), 0.0);
    assert_eq!(c.filter.landmark_count(), 1);
    let published = c.pose_output(c.estimate_stamp(Time::ZERO));
    assert_eq!(published.header.stamp, Time::from_secs_f64(20.0));
    c.take_warnings();
    drive(&mut c);
    assert_eq!(c.counters.time_jump_resets, 1);
    let warnings = c.take_warnings();
    let jump: Vec<_> = warnings.iter().filter(|(k, _)| *k == "time_jump").collect();
    assert_eq!(jump.len(), 1, "{warnings:?}");
    assert!(
        jump[0].1.contains("time jumped back 20.000 s"),
        "{}",
        jump[0].1
    );
    assert_eq!(
        c.counters.dropped_total(),
        0,
        "{}",
        c.counters.summary_line()
    );
    assert!(c.counters.summary_line().contains(", 1 time-jump resets"));
    // The second run's estimate is the fresh run's, bit for bit, and its poses go out
    // although their stamps are older than the first run's.
    assert_eq!(c.filter.mean(), fresh.filter.mean());
    assert_eq!(
        c.filter.covariance_matrix(),
        fresh.filter.covariance_matrix()
    );
    assert_eq!(c.filter.landmark_count(), 2);
    let stamp = c.estimate_stamp(Time::ZERO);
    assert_eq!(stamp, Time::from_secs_f64(3.0));
    assert!(c.pose_due(stamp, 0.0, true));
}

#[test]
fn small_steps_back_are_no_jump() {
    let mut c = Core::new(settings(), None).unwrap();
    for k in 0..=30 {
        c.on_odometry(&odom(f64::from(k) * 0.1, 0.5));
    }
    // A detection 0.8 s late is applied with motion compensation, odometry 2 s back is
    // dropped as out of order: neither resets.
    c.on_detections(&dets(2.2, vec![(2.0, 0.1, 1)]), 0.0);
    c.on_odometry(&odom(1.0, 0.5));
    assert_eq!(c.counters.time_jump_resets, 0);
    assert_eq!(c.counters.applied_late, 1);
    assert_eq!(
        c.counters.dropped(DropReason::OdometryStampNotIncreasing),
        1
    );
    assert_eq!(c.filter.landmark_count(), 1);
}

#[test]
fn one_stray_old_message_is_dropped_not_a_reset() {
    let mut c = Core::new(settings(), None).unwrap();
    for k in 0..=100 {
        c.on_odometry(&odom(f64::from(k) * 0.1, 0.5));
    }
    c.on_detections(&dets(10.0, vec![(2.0, 0.1, 1)]), 0.0);
    // A detection stamped 9 s back: held, then dropped once odometry goes on.
    c.on_detections(&dets(1.0, vec![(2.0, 0.1, 2)]), 0.0);
    assert_eq!(c.counters.detection_messages_received, 1, "held");
    c.on_odometry(&odom(10.1, 0.5));
    assert_eq!(c.counters.detection_messages_received, 2);
    assert_eq!(c.counters.time_jump_resets, 0);
    assert_eq!(
        c.counters.dropped_total(),
        1,
        "{}",
        c.counters.summary_line()
    );
    assert_eq!(c.filter.landmark_count(), 1);
    // A stray odometry message likewise.
    c.on_odometry(&odom(0.5, 0.5));
    c.on_detections(&dets(10.1, vec![(2.0, 0.1, 1)]), 0.0);
    assert_eq!(
        c.counters.dropped(DropReason::OdometryStampNotIncreasing),
        1
    );
    assert_eq!(c.counters.time_jump_resets, 0);
    assert_eq!(c.counters.detection_messages_applied, 2);
}

/// The detections of two landmarks at (5, 1) and (6, −1) from the robot at x = `t` (the
/// odometry of [`odom`] at 1 m/s).
fn scan_at(t: f64) -> ObservationRangeBearing {
    let seen = [(5.0, 1.0, 1), (6.0, -1.0, 2)]
        .map(|(x, y, id): (f64, f64, i32)| ((x - t).hypot(y), y.atan2(x - t), id));
    dets(t, seen.to_vec())
}

/// The node is free for one update: it applies backlogged messages until one reaches the
/// filter (a message dropped on the way costs no update); `false` when the backlog ran dry.
fn free_for_one_update(c: &mut Core) -> bool {
    let before = c.counters.detection_messages_applied;
    while c.apply_backlogged() {
        if c.counters.detection_messages_applied > before {
            return true;
        }
    }
    false
}

#[test]
fn an_overloaded_node_drops_the_oldest_scans_counted_and_applies_all_odometry() {
    // Odometry and scans at 100 Hz; each update takes three periods, so two of every three
    // scans arrive while the node is busy.
    let mut s = settings();
    s.node.max_detection_backlog = 4;
    let mut c = Core::new(s, None).unwrap();
    let n = 300;
    let mut most_waiting = 0;
    for k in 0..n {
        let t = k as f64 * 0.01;
        c.on_odometry(&odom(t, 1.0));
        c.receive_detections(scan_at(t), t);
        most_waiting = most_waiting.max(c.backlog());
        if k % 3 == 2 {
            assert!(free_for_one_update(&mut c));
        }
    }
    while free_for_one_update(&mut c) {}
    let k = &c.counters;
    assert_eq!(most_waiting, 4);
    assert_eq!(k.backlog_high_water, 4);
    // Every odometry message went in, none waited for the scans.
    assert_eq!((k.odometry_received, k.odometry_accepted), (n, n));
    assert_eq!(k.predictions, n - 1, "{}", k.summary_line());
    // Every scan is either applied or dropped as overload: the oldest went.
    let overload = k.dropped(DropReason::DetectionOverload);
    assert_eq!(k.detection_messages_received, n);
    assert_eq!(
        k.detection_messages_applied + overload,
        n,
        "{}",
        k.summary_line()
    );
    // A third applied as they came, and the three left waiting at the end.
    assert_eq!(k.detection_messages_applied, n / 3 + 3);
    assert_eq!(k.dropped_total(), overload);
    // The odometry ran ahead of the waiting scans: they were applied late, motion
    // compensated.
    assert!(k.applied_late > 0, "{}", k.summary_line());
    let warnings = c.take_warnings();
    assert!(warnings
        .iter()
        .any(|(key, m)| *key == "detection_overload" && m.contains("max_detection_backlog = 4")));
    assert_eq!(c.filter.landmark_count(), 2);
}

#[test]
fn a_scan_older_than_the_latency_bound_leaves_the_backlog_without_an_update() {
    // Each update takes 0.5 s of 10 Hz scans; max_detection_latency_s = 1 s.
    let mut s = settings();
    s.node.max_detection_latency_s = 1.0;
    let mut c = Core::new(s, None).unwrap();
    for k in 0..=40 {
        let t = k as f64 * 0.1;
        c.on_odometry(&odom(t, 1.0));
        c.receive_detections(scan_at(t), t);
        if k % 5 == 4 {
            free_for_one_update(&mut c);
        }
    }
    let k = &c.counters;
    assert!(
        k.dropped(DropReason::DetectionTooOld) > 0,
        "{}",
        k.summary_line()
    );
    assert_eq!(k.dropped(DropReason::DetectionOverload), 0);
    assert_eq!(k.odometry_accepted, 41);
    assert_eq!(
        k.detection_messages_applied + k.dropped(DropReason::DetectionTooOld) + c.backlog() as u64,
        41
    );
}

#[test]
fn a_node_that_keeps_up_applies_through_the_backlog_what_it_applied_directly() {
    let run = |backlog: bool| {
        let mut c = Core::new(settings(), None).unwrap();
        for k in 0..100 {
            let t = k as f64 * 0.05;
            c.on_odometry(&odom(t, 1.0));
            if backlog {
                c.receive_detections(scan_at(t), t);
                assert!(c.apply_backlogged());
                assert!(!c.apply_backlogged());
            } else {
                c.on_detections(&scan_at(t), t);
            }
        }
        c
    };
    let (direct, through) = (run(false), run(true));
    assert_eq!(direct.filter.mean(), through.filter.mean());
    // One message at a time waited: the one being applied.
    assert_eq!(through.counters.backlog_high_water, 1);
    let through_counters = Counters {
        backlog_high_water: 0,
        ..through.counters.clone()
    };
    assert_eq!(direct.counters, through_counters);
}
