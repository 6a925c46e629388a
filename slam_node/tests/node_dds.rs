//! DDS tests of the slam_node node run in-process, fed by a test publisher that stands in for
//! another ROS 2 node. They open sockets, so a plain `cargo test` lists them as ignored;
//! `scripts/test.sh` runs them inside a private network namespace (`--include-ignored`):
//!
//! ```text
//! scripts/test.sh remapped_and_namespaced   # a test-name filter, as for `cargo test`
//! ```
//!
//! Each test uses its own DDS domain and loopback-only participants.

use futures::StreamExt;
use msgs::builtin_interfaces::Time;
use msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus};
use msgs::ekf_slam_msgs::{Associations, SlamState};
use msgs::geometry_msgs::{Pose, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::Odometry;
use msgs::std_msgs::Header;
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::{Marker, MarkerArray};
use ros2_client::{Publisher, Subscription};
use ros_runtime::dds_test_support::{
    localhost_context, next_message, read_until, require_private_netns, wait_progress,
    wait_publisher, wait_subscriber, TestNode,
};
use ros_runtime::{pubsub, qos, RosArgs};
use slam_math::angle::wrap_angle;
use slam_node::node::diagnostics::DropReason;
use slam_node::node::{spawn_slam_node, SlamNodeOptions, SpawnedSlamNode};

/// The two load tests below keep both cores busy for up to a minute, and the other tests'
/// discovery and deadlines are not made for that: a load test runs alone (`write`), the
/// others share the machine with each other (`read`).
static CORES: tokio::sync::RwLock<()> = tokio::sync::RwLock::const_new(());

const DT_NS: i64 = 100_000_000;
const V: f64 = 1.0;
const W: f64 = 0.2;
const LANDMARKS: [(i32, f64, f64); 3] = [(1, 3.0, 1.0), (2, -1.0, 4.0), (3, 2.0, 5.0)];

/// True poses of the robot: the velocity model integrated exactly as the filter does.
fn truth(steps: usize) -> Vec<[f64; 3]> {
    truth_every(steps, DT_NS)
}

/// [`truth`] at steps of `dt_ns`.
fn truth_every(steps: usize, dt_ns: i64) -> Vec<[f64; 3]> {
    let dt = dt_ns as f64 / 1e9;
    let mut p: [f64; 3] = [0.0, 0.0, 0.0];
    let mut out = vec![p];
    for _ in 0..steps {
        let (s, c) = p[2].sin_cos();
        p = [
            p[0] + V * dt * c,
            p[1] + V * dt * s,
            wrap_angle(p[2] + W * dt),
        ];
        out.push(p);
    }
    out
}

fn odometry(k: usize, pose: [f64; 3]) -> Odometry {
    odometry_at(k as i64 * DT_NS, pose)
}

/// The odometry at `stamp_ns` (the first, at 0, standing still).
fn odometry_at(stamp_ns: i64, pose: [f64; 3]) -> Odometry {
    let mut o = Odometry {
        header: Header::new(Time::from_nanos(stamp_ns), "odom"),
        child_frame_id: "base_link".into(),
        ..Default::default()
    };
    o.pose.pose = Pose::from_xy_yaw(pose[0], pose[1], pose[2]);
    let moving = stamp_ns > 0;
    o.twist.twist.linear.x = if moving { V } else { 0.0 };
    o.twist.twist.angular.z = if moving { W } else { 0.0 };
    o
}

fn detections(k: usize, pose: [f64; 3]) -> ObservationRangeBearing {
    detections_at(k as i64 * DT_NS, pose)
}

/// The noise-free detections of [`LANDMARKS`] from `pose` at `stamp_ns`.
fn detections_at(stamp_ns: i64, pose: [f64; 3]) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(Time::from_nanos(stamp_ns), "base_link"),
        sensor_std_range: 0.1,
        sensor_std_yaw: 0.01,
        max_sensor_distance: 100.0,
        sensed_data: LANDMARKS
            .iter()
            .map(|&(id, x, y)| {
                let (dx, dy) = (x - pose[0], y - pose[1]);
                SingleRangeBearingObservation {
                    range: dx.hypot(dy),
                    yaw: wrap_angle(dy.atan2(dx) - pose[2]),
                    pitch: 0.0,
                    id,
                }
            })
            .collect(),
        ..Default::default()
    }
}

/// The slam node with these command-line arguments, rosout off.
fn start_node(domain: u16, argv: &[&str]) -> SpawnedSlamNode {
    let args = RosArgs::parse(argv.iter().copied()).unwrap();
    // Reliable input, so that the counts below are exact; `-p` in `argv` still overrides.
    let mut options = SlamNodeOptions::new(args)
        .with_param("input_reliability", "reliable")
        .unwrap();
    options.enable_rosout = false;
    spawn_slam_node(localhost_context(domain), options)
}

/// The stand-in for another ROS 2 node: odometry and detections out, the pose and `/tf` in.
struct Feeder {
    node: TestNode,
    odom: Publisher<Odometry>,
    detections: Publisher<ObservationRangeBearing>,
    pose: Subscription<PoseWithCovarianceStamped>,
    tf: Subscription<TFMessage>,
}

impl Feeder {
    /// On the topics `[odometry, detections, pose]` (history `depth`, detections 100),
    /// matched with the slam node on all four.
    async fn connect(
        ctx: &ros2_client::Context,
        [odom, det, pose]: [&str; 3],
        depth: usize,
    ) -> Feeder {
        let mut node = TestNode::new(ctx, "feeder");
        let args = RosArgs::default();
        let (odom, odom_topic) =
            pubsub::create_publisher(&mut node, &args, odom, &qos::sensor_reliable(depth)).unwrap();
        let (detections, det_topic) =
            pubsub::create_publisher(&mut node, &args, det, &qos::sensor_reliable(100)).unwrap();
        let (pose, pose_topic) =
            pubsub::create_subscription(&mut node, &args, pose, &qos::sensor_reliable(depth))
                .unwrap();
        let (tf, tf_topic) =
            pubsub::create_subscription(&mut node, &args, "/tf", &qos::tf()).unwrap();
        wait_subscriber(&node, &odom, &odom_topic).await;
        wait_subscriber(&node, &detections, &det_topic).await;
        wait_publisher(&node, &pose, &pose_topic).await;
        wait_publisher(&node, &tf, &tf_topic).await;
        Feeder {
            node,
            odom,
            detections,
            pose,
            tf,
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn test_publisher_feeds_the_node_and_gets_the_map() {
    let _cores = CORES.read().await;
    require_private_netns();
    let domain = 151;
    let mut running = start_node(
        domain,
        &[
            "--ros-args",
            "-p",
            "odometry_source:=twist",
            "-p",
            "motion_model:=velocity",
            "-p",
            "map_publish_rate_hz:=0.0",
            "-p",
            "observation_noise_std.bearing_rad:=0.01",
        ],
    );
    wait_progress(&mut running.progress, |p| p.ready).await;
    let topics = running.progress.borrow().topics.clone();
    assert_eq!(topics.pose, "/slam/pose");
    assert_eq!(topics.odom, "/odom");

    let ctx = localhost_context(domain);
    let Feeder {
        node: mut feeder,
        odom: odom_pub,
        detections: det_pub,
        pose: pose_sub,
        tf: tf_sub,
    } = Feeder::connect(&ctx, ["odom", "landmark_detections", "slam/pose"], 1000).await;
    let args = RosArgs::default();
    let (assoc_sub, assoc_topic) = pubsub::create_subscription::<Associations>(
        &mut feeder,
        &args,
        "slam/associations",
        &qos::sensor_reliable(1000),
    )
    .unwrap();
    wait_publisher(&feeder, &assoc_sub, &assoc_topic).await;

    let steps = 40;
    let poses = truth(steps);
    let mut scans = 0;
    for (k, pose) in poses.iter().enumerate() {
        let scan = k > 0 && k % 5 == 0;
        // Every other scan comes before its odometry: the node must hold it until the
        // odometry arrives. The waits pin the cross-topic order, which DDS does not.
        let early = scan && k % 10 == 0;
        if !early {
            odom_pub.async_publish(odometry(k, *pose)).await.unwrap();
        }
        if scan {
            let odom_done = (k as i64 - i64::from(early)) * DT_NS;
            wait_progress(&mut running.progress, |p| {
                p.last_odometry_ns == Some(odom_done)
            })
            .await;
            scans += 1;
            det_pub.async_publish(detections(k, *pose)).await.unwrap();
            let n = scans as u64;
            wait_progress(&mut running.progress, |p| {
                p.counters.detection_messages_received == n
            })
            .await;
            assert_eq!(
                running.progress.borrow().pending_detections,
                usize::from(early)
            );
        }
        if early {
            odom_pub.async_publish(odometry(k, *pose)).await.unwrap();
        }
    }
    let last_ns = steps as i64 * DT_NS;
    wait_progress(&mut running.progress, |p| {
        p.last_odometry_ns == Some(last_ns) && p.counters.detection_messages_applied == scans as u64
    })
    .await;
    let progress = running.progress.borrow().clone();
    assert_eq!(progress.counters.dropped_total(), 0, "{progress:?}");
    assert_eq!(progress.landmarks, 3);
    assert_eq!(
        progress.published_state_ns, None,
        "published without subscribers"
    );

    // slam/pose: one per odometry stamp, in order (a scan's correction replaces its
    // prediction rather than following it at the same stamp, which tf2 would drop); the last
    // one is at the last stamp and on the true pose (noise-free input).
    let end = poses[steps];
    let every_stamp: Vec<Time> = (0..=steps as i64)
        .map(|k| Time::from_nanos(k * DT_NS))
        .collect();
    {
        let stream = pose_sub.async_stream();
        futures::pin_mut!(stream);
        let mut stamps = Vec::new();
        let mut last = next_message(&mut stream).await;
        stamps.push(last.header.stamp);
        while last.header.stamp != Time::from_nanos(last_ns) {
            last = next_message(&mut stream).await;
            stamps.push(last.header.stamp);
        }
        assert_eq!(stamps, every_stamp, "slam/pose stamps");
        assert_eq!(last.header.frame_id, "map");
        let p = &last.pose.pose;
        assert!((p.position.x - end[0]).abs() < 1e-6, "{p:?} vs {end:?}");
        assert!((p.position.y - end[1]).abs() < 1e-6, "{p:?} vs {end:?}");
        assert!(wrap_angle(p.orientation.yaw() - end[2]).abs() < 1e-6);
        assert!(last.pose.covariance[35] > 0.0);
    }

    // map → odom: the same once-per-stamp sequence.
    {
        let stream = tf_sub.async_stream();
        futures::pin_mut!(stream);
        let mut stamps = Vec::new();
        while stamps.last() != Some(&Time::from_nanos(last_ns)) {
            let tf = next_message(&mut stream).await;
            for t in &tf.transforms {
                assert_eq!(
                    (t.header.frame_id.as_str(), t.child_frame_id.as_str()),
                    ("map", "odom")
                );
                stamps.push(t.header.stamp);
            }
        }
        assert_eq!(stamps, every_stamp, "map → odom stamps");
    }

    // slam/associations: one per scan, at its stamp: the first sighting initializes the
    // three landmarks (known IDs: map ID = detection ID), every later scan updates them.
    {
        let stream = assoc_sub.async_stream();
        futures::pin_mut!(stream);
        for j in 1..=scans {
            let a = next_message(&mut stream).await;
            a.validate().unwrap();
            assert_eq!(a.header.stamp, Time::from_nanos(5 * j as i64 * DT_NS));
            assert_eq!(a.header.frame_id, "map");
            let want = if j == 1 {
                Associations::INITIALIZED
            } else {
                Associations::UPDATED
            };
            assert_eq!(a.outcomes, vec![want; 3], "scan {j}");
            let ids: Vec<i32> = LANDMARKS.iter().map(|l| l.0).collect();
            assert_eq!(a.landmark_ids, ids);
            assert!(a.reject_reasons.iter().all(String::is_empty));
            // confirm_count 1: every new landmark is confirmed with its first sighting.
            assert_eq!(a.confirmed_ids, if j == 1 { ids.clone() } else { vec![] });
            assert!(a.removed_ids.is_empty());
        }
    }

    // Late subscribers get the latched map and state (transient local).
    let (state_sub, _) =
        pubsub::create_subscription::<SlamState>(&mut feeder, &args, "slam/state", &qos::latched())
            .unwrap();
    let (markers_sub, _) = pubsub::create_subscription::<MarkerArray>(
        &mut feeder,
        &args,
        "slam/landmarks",
        &qos::latched(),
    )
    .unwrap();
    {
        let stream = state_sub.async_stream();
        futures::pin_mut!(stream);
        // Nobody listened so far: the first (and only) state is the final one.
        let state = next_message(&mut stream).await;
        assert_eq!(state.header.stamp, Time::from_nanos(last_ns));
        assert_eq!(state.covariance_layout, SlamState::COVARIANCE_FULL);
        let mut ids = state.landmark_ids.clone();
        ids.sort_unstable();
        assert_eq!(ids, vec![1, 2, 3]);
        for &(id, x, y) in &LANDMARKS {
            let l = state.landmark_index(id).unwrap();
            let [ex, ey] = state.landmark_position(l).unwrap();
            assert!(
                (ex - x).abs() < 1e-6 && (ey - y).abs() < 1e-6,
                "{id}: {ex}, {ey}"
            );
        }
    }
    {
        let stream = markers_sub.async_stream();
        futures::pin_mut!(stream);
        let markers = next_message(&mut stream).await;
        let means = markers
            .markers
            .iter()
            .find(|m| m.type_ == Marker::SPHERE_LIST)
            .expect("means marker");
        assert_eq!(means.points.len(), 3);
        assert_eq!(
            markers
                .markers
                .iter()
                .filter(|m| m.type_ == Marker::TEXT_VIEW_FACING)
                .count(),
            3
        );
    }

    let _ = running.stop.send(());
    let summary = running.task.await.unwrap().expect("slam node failed");
    assert!(summary.clean_shutdown);
    assert_eq!(summary.filter.landmark_count(), 3);
    assert_eq!(summary.pending_at_shutdown, 0);
    drop((
        odom_pub,
        det_pub,
        pose_sub,
        tf_sub,
        assoc_sub,
        state_sub,
        markers_sub,
    ));
    feeder.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn remapped_and_namespaced_node_drops_bad_input() {
    let _cores = CORES.read().await;
    require_private_netns();
    let domain = 152;
    let mut running = start_node(
        domain,
        &[
            "--ros-args",
            "-r",
            "__ns:=/robot1",
            "-r",
            "slam/pose:=/foo/pose",
            "-p",
            "odometry_source:=pose_delta",
            "-p",
            "diagnostics_rate_hz:=10.0",
        ],
    );
    wait_progress(&mut running.progress, |p| p.ready).await;
    let topics = running.progress.borrow().topics.clone();
    assert_eq!(topics.pose, "/foo/pose");
    assert_eq!(topics.diagnostics, "/diagnostics");
    assert_eq!(topics.odom, "/robot1/odom");
    assert_eq!(topics.state, "/robot1/slam/state");

    let ctx = localhost_context(domain);
    let Feeder {
        node: mut feeder,
        odom: odom_pub,
        detections: det_pub,
        pose: pose_sub,
        tf: _tf_sub,
    } = Feeder::connect(
        &ctx,
        ["/robot1/odom", "/robot1/landmark_detections", "/foo/pose"],
        100,
    )
    .await;
    let diag_sub = pubsub::create_subscription_absolute::<DiagnosticArray>(
        &mut feeder,
        "/diagnostics",
        &qos::sensor_reliable(100),
    )
    .unwrap();
    wait_publisher(&feeder, &diag_sub, "/diagnostics").await;

    let poses = truth(3);
    odom_pub.async_publish(odometry(0, poses[0])).await.unwrap();
    odom_pub.async_publish(odometry(1, poses[1])).await.unwrap();
    let mut bad = detections(1, poses[1]);
    bad.sensed_data[0].range = f64::NAN;
    det_pub.async_publish(bad).await.unwrap();
    let mut wrong_frame = detections(1, poses[1]);
    wrong_frame.header.frame_id = "camera".into();
    det_pub.async_publish(wrong_frame).await.unwrap();
    let mut huge = detections(1, poses[1]);
    huge.sensed_data = vec![huge.sensed_data[0]; 10_001];
    det_pub.async_publish(huge).await.unwrap();
    wait_progress(&mut running.progress, |p| {
        p.counters.detection_messages_received == 3
    })
    .await;
    odom_pub.async_publish(odometry(2, poses[2])).await.unwrap();
    wait_progress(&mut running.progress, |p| p.counters.odometry_received == 3).await;
    det_pub
        .async_publish(detections(0, poses[0]))
        .await
        .unwrap(); // older than the applied one

    wait_progress(&mut running.progress, |p| {
        p.counters.detection_messages_received == 4 && p.counters.odometry_received == 3
    })
    .await;
    let c = running.progress.borrow().counters.clone();
    assert_eq!(c.dropped(DropReason::NonFiniteDetection), 1);
    assert_eq!(c.dropped(DropReason::DetectionUnexpectedFrame), 1);
    assert_eq!(c.dropped(DropReason::TooManyDetections), 1);
    assert_eq!(c.dropped(DropReason::DetectionStampBackwards), 1);
    assert_eq!(c.detection_messages_applied, 1);
    assert_eq!(c.detections_applied, 2);

    // `/diagnostics` counts the same drops: WARN in the window of the last one, OK once
    // nothing more is dropped, with the same totals; the odometry has stopped meanwhile.
    let injected = [
        (DropReason::NonFiniteDetection, 1),
        (DropReason::DetectionUnexpectedFrame, 1),
        (DropReason::TooManyDetections, 1),
        (DropReason::DetectionStampBackwards, 1),
    ];
    let expected = |r: DropReason| {
        injected
            .iter()
            .find(|(d, _)| *d == r)
            .map_or(0, |&(_, n)| n)
    };
    let drops = |a: &DiagnosticArray| {
        a.status
            .iter()
            .find(|s| s.name == "robot1/slam_node: drops")
            .cloned()
            .unwrap_or_else(|| panic!("no drops status in {a:?}"))
    };
    let count = |s: &DiagnosticStatus, key: &str| -> u64 {
        let kv = s.values.iter().find(|kv| kv.key == key);
        kv.unwrap_or_else(|| panic!("no key {key} in {s:?}"))
            .value
            .parse()
            .unwrap()
    };
    let all_counted = |s: &DiagnosticStatus| {
        DropReason::ALL
            .iter()
            .all(|&r| count(s, r.as_str()) == expected(r))
    };
    let (first, _) = read_until(&diag_sub, |a| all_counted(&drops(a))).await;
    let first = drops(&first);
    assert_eq!(first.level, DiagnosticStatus::WARN, "{first:?}");
    assert!(
        first.message.contains("detection_stamp_backwards=1"),
        "{}",
        first.message
    );
    assert_eq!(count(&first, "total"), 4);
    let (quiet, _) = read_until(&diag_sub, |a| drops(a).level == DiagnosticStatus::OK).await;
    assert!(all_counted(&drops(&quiet)), "{quiet:?}");
    assert_eq!(count(&drops(&quiet), "in window"), 0);
    let inputs = quiet
        .status
        .iter()
        .find(|s| s.name == "robot1/slam_node: inputs")
        .expect("an inputs status");
    assert_eq!(inputs.level, DiagnosticStatus::WARN, "{inputs:?}");
    assert!(
        inputs.message.starts_with("no odometry for"),
        "{}",
        inputs.message
    );
    assert_eq!(count(inputs, "odometry received"), 3);
    let filter = quiet
        .status
        .iter()
        .find(|s| s.name == "robot1/slam_node: filter")
        .expect("a filter status");
    assert_eq!(count(filter, "landmarks"), 2);

    {
        let stream = pose_sub.async_stream();
        futures::pin_mut!(stream);
        let pose = next_message(&mut stream).await;
        assert_eq!(pose.header.frame_id, "map");
    }
    let _ = running.stop.send(());
    let summary = running.task.await.unwrap().expect("slam node failed");
    assert_eq!(summary.node, "/robot1/slam_node");
    assert_eq!(summary.filter.landmark_count(), 2);
    drop((odom_pub, det_pub, pose_sub, diag_sub));
    feeder.close().await;
}

/// The mount of the camera in the TF tests: `base_link → camera_link` (x, y, z, yaw).
const CAMERA: [f64; 4] = [0.4, -0.25, 0.3, 0.6];

/// `detections(k, pose)` measured by a camera at [`CAMERA`]: in `camera_link` with an
/// identity `sensor_pose_on_robot` (`in_camera`), or the same numbers in `base_link` with the
/// mount as `sensor_pose_on_robot`.
fn camera_detections(k: usize, pose: [f64; 3], in_camera: bool) -> ObservationRangeBearing {
    let [cx, cy, cz, cyaw] = CAMERA;
    let (s, c) = pose[2].sin_cos();
    let camera = [
        pose[0] + c * cx - s * cy,
        pose[1] + s * cx + c * cy,
        pose[2] + cyaw,
    ];
    let mut m = detections(k, camera);
    if in_camera {
        m.header.frame_id = "camera_link".into();
    } else {
        m.sensor_pose_on_robot = Pose::from_xy_yaw(cx, cy, cyaw);
        m.sensor_pose_on_robot.position.z = cz;
    }
    m
}

fn camera_mount() -> TFMessage {
    use msgs::geometry_msgs::{Transform, TransformStamped, Vector3};
    let [x, y, z, yaw] = CAMERA;
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(Time::ZERO, "base_link"),
            child_frame_id: "camera_link".into(),
            transform: Transform {
                translation: Vector3::new(x, y, z),
                rotation: msgs::geometry_msgs::Quaternion::from_yaw(yaw),
            },
        }],
    }
}

/// Feeds 20 steps of odometry and a camera scan every 5th into a fresh slam node on
/// `domain`, after the camera's mount on `/tf_static` when `publish_mount`; returns the
/// node's summary.
async fn feed_camera(
    domain: u16,
    in_camera: bool,
    publish_mount: bool,
) -> slam_node::node::SlamNodeSummary {
    let mut running = start_node(
        domain,
        &[
            "--ros-args",
            "-p",
            "odometry_source:=twist",
            "-p",
            "motion_model:=velocity",
        ],
    );
    wait_progress(&mut running.progress, |p| p.ready).await;
    let ctx = localhost_context(domain);
    let Feeder {
        node: mut feeder,
        odom: odom_pub,
        detections: det_pub,
        pose: pose_sub,
        tf: tf_sub,
    } = Feeder::connect(&ctx, ["odom", "landmark_detections", "slam/pose"], 1000).await;
    let (mount_pub, mount_topic) = pubsub::create_publisher::<TFMessage>(
        &mut feeder,
        &RosArgs::default(),
        "/tf_static",
        &qos::tf_static(),
    )
    .unwrap();
    if publish_mount {
        wait_subscriber(&feeder, &mount_pub, &mount_topic).await;
        mount_pub.async_publish(camera_mount()).await.unwrap();
        wait_progress(&mut running.progress, |p| {
            p.counters.static_transform_messages == 1
        })
        .await;
    }
    let steps = 20;
    let poses = truth(steps);
    let mut scans = 0;
    for (k, pose) in poses.iter().enumerate() {
        odom_pub.async_publish(odometry(k, *pose)).await.unwrap();
        if k > 0 && k % 5 == 0 {
            let at = k as i64 * DT_NS;
            wait_progress(&mut running.progress, |p| p.last_odometry_ns == Some(at)).await;
            scans += 1;
            det_pub
                .async_publish(camera_detections(k, *pose, in_camera))
                .await
                .unwrap();
            wait_progress(&mut running.progress, |p| {
                p.counters.detection_messages_received == scans
            })
            .await;
        }
    }
    let last_ns = steps as i64 * DT_NS;
    wait_progress(&mut running.progress, |p| {
        p.last_odometry_ns == Some(last_ns)
    })
    .await;
    let _ = running.stop.send(());
    let summary = running.task.await.unwrap().expect("slam node failed");
    drop((odom_pub, det_pub, pose_sub, tf_sub, mount_pub));
    feeder.close().await;
    summary
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn detections_in_a_camera_frame_use_the_mount_from_tf_static() {
    let _cores = CORES.read().await;
    require_private_netns();
    let camera = feed_camera(161, true, true).await;
    let base = feed_camera(162, false, false).await;
    for s in [&camera, &base] {
        assert_eq!(s.counters.dropped_total(), 0, "{:?}", s.counters);
        assert_eq!(s.counters.detection_messages_applied, 4);
    }
    assert_eq!(camera.filter.landmark_count(), 3);
    let (a, b) = (camera.filter.mean(), base.filter.mean());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() < 1e-9,
            "camera frame {a:?} vs base frame {b:?}"
        );
    }
    // Noise-free input: both on the true pose.
    let end = truth(20)[20];
    assert!(
        (a[0] - end[0]).abs() < 1e-6 && (a[1] - end[1]).abs() < 1e-6,
        "{a:?}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn detections_in_a_frame_without_a_transform_are_dropped() {
    let _cores = CORES.read().await;
    require_private_netns();
    let s = feed_camera(163, true, false).await;
    assert_eq!(s.counters.dropped(DropReason::DetectionUnexpectedFrame), 4);
    assert_eq!(s.counters.detection_messages_applied, 0);
    assert_eq!(s.filter.landmark_count(), 0);
}

/// Publishes `msg`, waiting while the send window is full (a reliable reader that has not
/// acknowledged yet); returns how often it had to wait.
async fn publish_waiting<M: serde::Serialize>(p: &Publisher<M>, mut msg: M) -> u64 {
    let mut waits = 0;
    loop {
        match p.async_publish(msg).await {
            Ok(()) => return waits,
            Err(ros2_client::WriteError::WouldBlock { data }) => {
                waits += 1;
                msg = data;
                tokio::time::sleep(std::time::Duration::from_millis(1)).await;
            }
            Err(e) => panic!("publish failed: {e}"),
        }
    }
}

/// The slam node of the two load tests: twist odometry and the velocity model, so the
/// noise-free feed below is applied exactly.
const LOAD_TEST_NODE_ARGS: [&str; 7] = [
    "--ros-args",
    "-p",
    "odometry_source:=twist",
    "-p",
    "motion_model:=velocity",
    "-p",
    "observation_noise_std.bearing_rad:=0.01",
];

/// Odometry and a three-landmark scan at every stamp, `rate_hz` for `seconds` on the
/// publisher's wall clock (behind schedule it publishes back to back until it caught up),
/// into a node with reliable inputs at its default depths, ordering buffer and backlog.
/// Returns the node's summary, the number of stamps and the wall time the publishing took.
async fn feed_at_rate(
    domain: u16,
    rate_hz: u32,
    seconds: u32,
) -> (slam_node::node::SlamNodeSummary, usize, f64) {
    let mut running = start_node(domain, &LOAD_TEST_NODE_ARGS);
    wait_progress(&mut running.progress, |p| p.ready).await;
    let ctx = localhost_context(domain);
    let mut node = TestNode::new(&ctx, "feeder");
    let args = RosArgs::default();
    let q = qos::sensor_reliable(1000);
    let (odom, odom_topic) = pubsub::create_publisher(&mut node, &args, "odom", &q).unwrap();
    let (det, det_topic) =
        pubsub::create_publisher(&mut node, &args, "landmark_detections", &q).unwrap();
    wait_subscriber(&node, &odom, &odom_topic).await;
    wait_subscriber(&node, &det, &det_topic).await;

    let steps = (rate_hz * seconds) as usize;
    let dt_ns = 1_000_000_000 / i64::from(rate_hz);
    let poses = truth_every(steps, dt_ns);
    let mut tick = tokio::time::interval(std::time::Duration::from_nanos(dt_ns as u64));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Burst);
    let started = std::time::Instant::now();
    let mut waits = 0;
    for (k, pose) in poses.iter().enumerate() {
        tick.tick().await;
        let stamp = k as i64 * dt_ns;
        waits += publish_waiting(&odom, odometry_at(stamp, *pose)).await;
        if k > 0 {
            waits += publish_waiting(&det, detections_at(stamp, *pose)).await;
        }
    }
    let publishing_s = started.elapsed().as_secs_f64();
    let last_ns = steps as i64 * dt_ns;
    wait_progress(&mut running.progress, |p| {
        p.last_odometry_ns == Some(last_ns)
            && p.counters.detection_messages_received + p.counters.dropped_total() >= steps as u64
            && p.pending_detections == 0
    })
    .await;
    let _ = running.stop.send(());
    let summary = running.task.await.unwrap().expect("slam node failed");
    node.close().await;
    drop(ctx);
    eprintln!(
        "{} stamps at {rate_hz} Hz: published in {publishing_s:.1} s ({:.0} stamps/s, {waits} \
         waits for a full send window); {}; most pending {}, most waiting for an update {}",
        steps + 1,
        (steps + 1) as f64 / publishing_s,
        summary.counters.summary_line(),
        summary.counters.pending_high_water,
        summary.counters.backlog_high_water,
    );
    (summary, steps, publishing_s)
}

/// A thousand odometry messages and a thousand scans a second for a minute, reliable: the
/// node receives and applies every one, drops none, and its stamp-ordering buffer and
/// backlog stay within their bounds. (No assertion on time: a debug build on a loaded
/// machine may publish slower than 1 kHz, which the test prints; docs/reliability.md has
/// the release build's figures.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn a_thousand_scans_a_second_for_a_minute_lose_nothing() {
    let _cores = CORES.write().await;
    require_private_netns();
    let (summary, steps, _) = feed_at_rate(154, 1000, 60).await;
    let c = &summary.counters;
    let n = steps as u64;
    assert_eq!(c.dropped_total(), 0, "{}", c.summary_line());
    assert_eq!((c.odometry_received, c.odometry_accepted), (n + 1, n + 1));
    assert_eq!(
        (c.detection_messages_received, c.detection_messages_applied),
        (n, n),
        "{}",
        c.summary_line()
    );
    assert_eq!(c.detections_applied, 3 * n);
    assert_eq!(summary.pending_at_shutdown, 0);
    let n = &summary.settings.node;
    assert!(c.pending_high_water <= n.max_pending_detections as u64);
    assert!(c.backlog_high_water <= n.max_detection_backlog as u64);
    assert_eq!(summary.filter.landmark_count(), 3);
    // Noise-free input: the estimate is still on the true pose after 60 000 updates.
    let end = truth_every(steps, 1_000_000)[steps];
    let pose = summary.filter.pose();
    assert!(
        (pose[0] - end[0]).hypot(pose[1] - end[1]) < 0.01
            && wrap_angle(pose[2] - end[2]).abs() < 1e-3,
        "{pose:?} vs {end:?}"
    );
}

/// More scans than the filter can apply: a map of 2000 landmarks (an update of three
/// re-observations then costs milliseconds) and scans at 1 kHz. The node drops the oldest
/// waiting scans, counted as `detection_overload`, applies every odometry message, and
/// publishes a pose at every odometry stamp.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn scans_faster_than_updates_drop_the_oldest_and_odometry_goes_on() {
    let _cores = CORES.write().await;
    require_private_netns();
    let domain = 155;
    let mut running = start_node(domain, &LOAD_TEST_NODE_ARGS);
    wait_progress(&mut running.progress, |p| p.ready).await;
    let ctx = localhost_context(domain);
    let mut node = TestNode::new(&ctx, "feeder");
    let args = RosArgs::default();
    let q = qos::sensor_reliable(1000);
    let (odom, odom_topic) = pubsub::create_publisher(&mut node, &args, "odom", &q).unwrap();
    let (det, det_topic) =
        pubsub::create_publisher(&mut node, &args, "landmark_detections", &q).unwrap();
    let (pose_sub, pose_topic) = pubsub::create_subscription::<PoseWithCovarianceStamped>(
        &mut node,
        &args,
        "slam/pose",
        &qos::sensor_reliable(10_000),
    )
    .unwrap();
    wait_subscriber(&node, &odom, &odom_topic).await;
    wait_subscriber(&node, &det, &det_topic).await;
    wait_publisher(&node, &pose_sub, &pose_topic).await;
    let poses_seen = tokio::spawn(async move {
        let stream = pose_sub.async_stream();
        futures::pin_mut!(stream);
        let mut stamps = std::collections::BTreeSet::new();
        while let Ok(Some(Ok((p, _)))) =
            tokio::time::timeout(std::time::Duration::from_secs(5), stream.next()).await
        {
            stamps.insert(p.header.stamp.to_nanos());
        }
        stamps
    });

    let dt_ns = 1_000_000;
    let steps = 2000;
    let poses = truth_every(steps, dt_ns);
    publish_waiting(&odom, odometry_at(0, poses[0])).await;
    publish_waiting(&odom, odometry_at(dt_ns, poses[1])).await;
    // The big map: LANDMARKS and 1997 more, all first seen at once.
    let mut big = detections_at(dt_ns, poses[1]);
    for i in 0..1997 {
        let (x, y) = (20.0 + (i % 50) as f64, -20.0 + (i / 50) as f64);
        let (dx, dy) = (x - poses[1][0], y - poses[1][1]);
        big.sensed_data.push(SingleRangeBearingObservation {
            range: dx.hypot(dy),
            yaw: wrap_angle(dy.atan2(dx) - poses[1][2]),
            pitch: 0.0,
            id: 4 + i,
        });
    }
    publish_waiting(&det, big).await;
    wait_progress(&mut running.progress, |p| {
        p.counters.detection_messages_applied == 1
    })
    .await;
    assert_eq!(running.progress.borrow().landmarks, 2000);

    let mut tick = tokio::time::interval(std::time::Duration::from_nanos(dt_ns as u64));
    for (k, pose) in poses.iter().enumerate().skip(2) {
        tick.tick().await;
        let stamp = k as i64 * dt_ns;
        publish_waiting(&odom, odometry_at(stamp, *pose)).await;
        publish_waiting(&det, detections_at(stamp, *pose)).await;
    }
    let scans = steps as u64; // the big one and one per stamp from 2 on
    wait_progress(&mut running.progress, |p| {
        p.last_odometry_ns == Some(steps as i64 * dt_ns)
            && p.counters.detection_messages_received == scans
    })
    .await;
    let _ = running.stop.send(());
    let summary = running.task.await.unwrap().expect("slam node failed");
    let stamps = poses_seen.await.unwrap();
    node.close().await;
    drop(ctx);

    let c = &summary.counters;
    eprintln!(
        "{}; most waiting for an update {}; {} pose stamps",
        c.summary_line(),
        c.backlog_high_water,
        stamps.len()
    );
    let overload = c.dropped(DropReason::DetectionOverload);
    let too_old = c.dropped(DropReason::DetectionTooOld);
    assert!(overload > 0, "{}", c.summary_line());
    assert_eq!(
        c.dropped_total(),
        overload + too_old,
        "{}",
        c.summary_line()
    );
    assert_eq!(c.detection_messages_applied + overload + too_old, scans);
    assert_eq!(
        c.backlog_high_water,
        summary.settings.node.max_detection_backlog as u64
    );
    // Every odometry message was applied, and a pose went out at each stamp.
    let n = steps as u64 + 1;
    assert_eq!((c.odometry_received, c.odometry_accepted), (n, n));
    let missing: Vec<i64> = (0..=steps as i64)
        .map(|k| k * dt_ns)
        .filter(|s| !stamps.contains(s))
        .collect();
    assert!(missing.is_empty(), "no pose at {missing:?}");
}
