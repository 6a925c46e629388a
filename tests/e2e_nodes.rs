//! End to end over DDS with the nodes' public APIs, in one process:
//!
//! * a test publisher standing in for another ROS 2 node (a robot driver: wheel odometry as
//!   poses at 50 Hz, a landmark detector at 10 Hz with its own stamps between the odometry
//!   stamps, mounted off the robot's origin) feeds the slam node, which gets the right map;
//! * after a simulated run, a late subscriber receives the latched ground-truth landmarks
//!   of the simulator and the latched map and state of the slam node.
//!
//! They open sockets, so a plain `cargo test` lists them as ignored; `scripts/test.sh` runs
//! them inside a private network namespace (`--include-ignored`):
//!
//! ```text
//! scripts/test.sh late_subscriber   # a test-name filter, as for `cargo test`
//! ```
//!
//! Every test has its own DDS domain (175, 176) and loopback-only participants.

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::SlamState;
use msgs::geometry_msgs::{Point, Pose, Quaternion};
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::Odometry;
use msgs::std_msgs::Header;
use msgs::visualization_msgs::{Marker, MarkerArray};
use ros2_client::NodeOptions;
use ros_runtime::dds_test_support::{
    first_message, localhost_context, read_until, require_private_netns, wait_progress,
    wait_subscriber, TestNode,
};
use ros_runtime::{pubsub, qos, NodeIdentity, RosArgs};
use sim_node::node::params::SimNodeParams;
use sim_node::node::scenario;
use sim_node::node::sim::{run_sim_node, SimNodeSetup, SimProgress};
use slam_node::node::{spawn_slam_node, SlamNodeOptions, SpawnedSlamNode};
use tokio::sync::{oneshot, watch};

/// The slam node with these options, rosout off.
fn start_slam(domain: u16, mut options: SlamNodeOptions) -> SpawnedSlamNode {
    options.enable_rosout = false;
    spawn_slam_node(localhost_context(domain), options)
}

/// The robot: a circle of radius 2.5 m at 0.5 m/s; exact poses at any time.
fn robot(t_s: f64) -> [f64; 3] {
    let (v, w) = (0.5, 0.2);
    let th = w * t_s;
    [
        (v / w) * th.sin(),
        (v / w) * (1.0 - th.cos()),
        slam_math::angle::wrap_angle(th),
    ]
}

const LANDMARKS: [(i32, f64, f64); 5] = [
    (10, 1.0, 4.0),
    (11, -2.0, 2.5),
    (12, 3.5, 1.0),
    (13, 0.5, -1.5),
    (14, 2.5, 5.5),
];
/// The detector sits 0.2 m ahead of the robot's origin, turned 0.1 rad to the left.
const MOUNT: [f64; 3] = [0.2, 0.0, 0.1];

/// Noise-free detections of every landmark within 6 m, in the sensor frame, at `t_s`.
fn detections(stamp: Time, t_s: f64) -> ObservationRangeBearing {
    let [x, y, th] = robot(t_s);
    let (s, c) = th.sin_cos();
    let (sx, sy, sth) = (
        x + c * MOUNT[0] - s * MOUNT[1],
        y + s * MOUNT[0] + c * MOUNT[1],
        th + MOUNT[2],
    );
    ObservationRangeBearing {
        header: Header::new(stamp, "base_link"),
        sensor_pose_on_robot: Pose {
            position: Point::new(MOUNT[0], MOUNT[1], 0.0),
            orientation: Quaternion::from_yaw(MOUNT[2]),
        },
        min_sensor_distance: 0.0,
        max_sensor_distance: 6.0,
        sensor_std_range: 0.02,
        sensor_std_yaw: 0.005,
        sensor_std_pitch: 0.0,
        sensed_data: LANDMARKS
            .iter()
            .filter_map(|&(id, lx, ly)| {
                let (dx, dy) = (lx - sx, ly - sy);
                let range = dx.hypot(dy);
                (range <= 6.0).then(|| SingleRangeBearingObservation {
                    range,
                    yaw: slam_math::angle::wrap_angle(dy.atan2(dx) - sth),
                    pitch: 0.0,
                    id,
                })
            })
            .collect(),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn foreign_publisher_feeds_the_slam_node_and_gets_the_right_map() {
    require_private_netns();
    let domain = 175;
    // A robot's slam node: default parameters (pose-delta odometry, the detector's own
    // σ), except the start pose, a faster map output and reliable input. The driver
    // publishes as soon as it has matched, and a best-effort reader loses what arrives
    // before it has matched the writer in turn; the test follows every message.
    let options = SlamNodeOptions::new(RosArgs::default())
        .with_param("initial_pose", robot(0.0))
        .unwrap()
        .with_param("map_publish_rate_hz", 0.0)
        .unwrap()
        .with_param("input_reliability", "reliable")
        .unwrap();
    let mut slam = start_slam(domain, options);
    wait_progress(&mut slam.progress, |p| p.ready).await;

    let ctx = localhost_context(domain);
    let mut driver = TestNode::new(&ctx, "robot_driver");
    let args = RosArgs::default();
    let (odom, odom_topic) = pubsub::create_publisher::<Odometry>(
        &mut driver,
        &args,
        "odom",
        &qos::sensor_reliable(1000),
    )
    .unwrap();
    let (det, det_topic) = pubsub::create_publisher::<ObservationRangeBearing>(
        &mut driver,
        &args,
        "landmark_detections",
        &qos::sensor_reliable(100),
    )
    .unwrap();
    wait_subscriber(&driver, &odom, &odom_topic).await;
    wait_subscriber(&driver, &det, &det_topic).await;

    // Real-robot stamps: an epoch in 2025, odometry every 20 ms, detections every 100 ms
    // stamped 7 ms after an odometry sample. The node applies a detection once odometry
    // up to its stamp is in, so every detection is published before the odometry that
    // covers it: most right after the odometry before their stamp, every third one even
    // before that (it then waits in the node for two odometry messages).
    let epoch_ns: i64 = 1_750_000_000_123_000_000;
    let (odom_dt, det_offset) = (20_000_000_i64, 7_000_000_i64);
    let steps = 250; // 5 s
    let mut scans = 0u64;
    for k in 0..=steps {
        let t_ns = k * odom_dt;
        let scan = k < steps && k > 0 && k % 5 == 0;
        let detection = || {
            let t = t_ns + det_offset;
            detections(Time::from_nanos(epoch_ns + t), t as f64 / 1e9)
        };
        let early = scan && (scans + 1).is_multiple_of(3);
        if early {
            scans += 1;
            det.async_publish(detection()).await.unwrap();
        }
        let pose = robot(t_ns as f64 / 1e9);
        let msg = Odometry {
            header: Header::new(Time::from_nanos(epoch_ns + t_ns), "odom"),
            child_frame_id: "base_link".into(),
            pose: msgs::geometry_msgs::PoseWithCovariance {
                pose: Pose::from_xy_yaw(pose[0], pose[1], pose[2]),
                covariance: [0.0; 36],
            },
            ..Default::default()
        };
        odom.async_publish(msg).await.unwrap();
        if scan && !early {
            scans += 1;
            det.async_publish(detection()).await.unwrap();
        }
        // Keep the two topics in the intended order: DDS gives none across topics.
        let n = scans;
        wait_progress(&mut slam.progress, |p| {
            p.last_odometry_ns == Some(epoch_ns + t_ns)
                && p.counters.detection_messages_received == n
        })
        .await;
    }
    let last_ns = epoch_ns + steps * odom_dt;
    wait_progress(&mut slam.progress, |p| {
        p.last_odometry_ns == Some(last_ns) && p.counters.detection_messages_applied == scans
    })
    .await;

    // The latched state has the right map, and arrives even though we subscribe only now.
    let (state_sub, _) =
        pubsub::create_subscription::<SlamState>(&mut driver, &args, "slam/state", &qos::latched())
            .unwrap();
    let last_stamp = Time::from_nanos(epoch_ns + steps * odom_dt);
    let (state, _) = read_until(&state_sub, |s: &SlamState| s.header.stamp == last_stamp).await;
    assert_eq!(state.header.frame_id, "map");
    assert_eq!(
        state.landmark_ids.len(),
        LANDMARKS.len(),
        "{:?}",
        state.landmark_ids
    );
    for &(id, x, y) in &LANDMARKS {
        let l = state
            .landmark_index(id)
            .unwrap_or_else(|| panic!("landmark {id} missing"));
        let [ex, ey] = state.landmark_position(l).unwrap();
        assert!(
            (ex - x).hypot(ey - y) < 5e-3,
            "landmark {id}: estimated ({ex}, {ey}), true ({x}, {y})"
        );
    }
    let [x, y, th] = state.robot_pose().unwrap();
    let end = robot(steps as f64 * 0.02);
    assert!(
        (x - end[0]).hypot(y - end[1]) < 5e-3,
        "pose {x} {y} vs {end:?}"
    );
    assert!(slam_math::angle::wrap_angle(th - end[2]).abs() < 1e-3);

    let _ = slam.stop.send(());
    let summary = slam.task.await.unwrap().expect("slam node failed");
    assert_eq!(
        summary.counters.dropped_total(),
        0,
        "{}",
        summary.counters.summary_line()
    );
    assert_eq!(summary.counters.applied_without_odometry, 0);
    assert_eq!(summary.pending_at_shutdown, 0);
    drop((odom, det, state_sub));
    driver.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn late_subscriber_gets_the_latched_ground_truth_and_map() {
    require_private_netns();
    let domain = 176;
    let lab = scenario::load("lab_yard").unwrap();
    let p0 = lab.simulation.initial_pose;
    let options = SlamNodeOptions::new(RosArgs::default())
        .with_param("initial_pose", [p0.x_m, p0.y_m, p0.theta_rad])
        .unwrap()
        .with_param("odometry_source", "twist")
        .unwrap()
        .with_param("use_sim_time", true)
        .unwrap()
        .with_param("map_publish_rate_hz", 0.0)
        .unwrap()
        // Every simulated sample, as in the demo.
        .with_param("input_reliability", "reliable")
        .unwrap();
    let mut slam = start_slam(domain, options);
    wait_progress(&mut slam.progress, |p| p.ready).await;

    // The simulator stays up after the run (exit_when_done: false), as `ros2 run` would.
    let params = SimNodeParams {
        speed: 0.0,
        evaluate: false,
        ..SimNodeParams::default()
    };
    let mut setup = SimNodeSetup::new(
        NodeIdentity::new("sim_node", "/").unwrap(),
        params,
        lab.clone(),
    );
    setup.options = NodeOptions::new().enable_rosout(false);
    setup.wait_for_flow_publishers = true;
    let (tx, mut sim_progress) = watch::channel(SimProgress::default());
    setup.progress = Some(tx);
    let (sim_stop, sim_stop_rx) = oneshot::channel::<()>();
    let sim = tokio::spawn(async move {
        let ctx = localhost_context(domain);
        let r = run_sim_node(&ctx, setup, async {
            let _ = sim_stop_rx.await;
        })
        .await;
        drop(ctx);
        r
    });
    wait_progress(&mut sim_progress, |p| p.done).await;
    let last_ns = 128 * 250_000_000;
    wait_progress(&mut slam.progress, |p| {
        p.last_odometry_ns == Some(last_ns) && p.counters.detection_messages_applied == 32
    })
    .await;

    // A node that joins only now.
    let ctx = localhost_context(domain);
    let mut late = TestNode::new(&ctx, "late_viewer");
    let args = RosArgs::default();
    let latched = qos::latched();
    let (truth_sub, _) = pubsub::create_subscription::<MarkerArray>(
        &mut late,
        &args,
        "ground_truth/landmarks",
        &latched,
    )
    .unwrap();
    let (map_sub, _) =
        pubsub::create_subscription::<MarkerArray>(&mut late, &args, "slam/landmarks", &latched)
            .unwrap();
    let (state_sub, _) =
        pubsub::create_subscription::<SlamState>(&mut late, &args, "slam/state", &latched).unwrap();

    let truth = first_message(&truth_sub).await;
    let spheres = truth
        .markers
        .iter()
        .find(|m| m.type_ == Marker::SPHERE_LIST)
        .expect("truth spheres");
    assert_eq!(spheres.header.frame_id, "map");
    assert_eq!(spheres.points.len(), lab.simulation.landmarks.len());
    for (p, l) in spheres.points.iter().zip(&lab.simulation.landmarks) {
        assert_eq!((p.x, p.y), (l.x_m, l.y_m));
    }
    let labels: Vec<&str> = truth
        .markers
        .iter()
        .filter(|m| m.type_ == Marker::TEXT_VIEW_FACING)
        .map(|m| m.text.as_str())
        .collect();
    assert_eq!(labels, ["L1", "L2", "L3", "L4"]);

    let final_stamp = Time::from_nanos(last_ns);
    let (map, _) = read_until(&map_sub, |m: &MarkerArray| {
        m.markers.iter().any(|k| k.header.stamp == final_stamp)
    })
    .await;
    let means = map
        .markers
        .iter()
        .find(|m| m.type_ == Marker::SPHERE_LIST)
        .expect("map means");
    assert_eq!(means.points.len(), 4);
    assert!(
        map.markers.iter().any(|m| m.type_ == Marker::LINE_LIST),
        "95 % ellipses"
    );

    let (state, _) = read_until(&state_sub, |s: &SlamState| s.header.stamp == final_stamp).await;
    let mut ids = state.landmark_ids.clone();
    ids.sort_unstable();
    assert_eq!(ids, [1, 2, 3, 4]);

    let _ = sim_stop.send(());
    let summary = sim.await.unwrap().unwrap();
    assert_eq!((summary.steps, summary.scans), (128, 32));
    assert!(!summary.interrupted, "the run had ended before the stop");
    let _ = slam.stop.send(());
    let slam_summary = slam.task.await.unwrap().expect("slam node failed");
    assert_eq!(slam_summary.counters.dropped_total(), 0);
    drop((truth_sub, map_sub, state_sub));
    late.close().await;
}
