//! A simulator restarted against a running slam node: the second run's stamps start at 0
//! again, the slam node takes that as time jumping back (`time_jump_reset_s`), starts over,
//! and ends the second run with exactly the estimate of a fresh node (the offline run's).
//!
//! It opens sockets, so a plain `cargo test` lists it as ignored; `scripts/test.sh` runs it
//! inside a private network namespace (`--include-ignored`). DDS domain 193.

use ekf_slam::demo::slam_node_options;
use ekf_slam::monte_carlo;
use ekf_slam::runner::Method;
use ekf_slam::scenario::Scenario;
use ros2_client::NodeOptions;
use ros_runtime::dds_test_support::{localhost_context, require_private_netns, wait_progress};
use ros_runtime::{NodeIdentity, RosArgs};
use sim_node::node::params::SimNodeParams;
use sim_node::node::scenario;
use sim_node::node::sim::{run_sim_node, SimNodeSetup};
use slam_node::node::spawn_slam_node;

/// One lab yard run of a simulator node of its own (own participant), to the end.
async fn simulate(domain: u16) {
    let params = SimNodeParams {
        speed: 0.0,
        evaluate: false,
        exit_when_done: true,
        linger_s: 0.2,
        ..SimNodeParams::default()
    };
    let mut setup = SimNodeSetup::new(
        NodeIdentity::new("sim_node", "/").unwrap(),
        params,
        scenario::load("lab_yard").unwrap(),
    );
    setup.options = NodeOptions::new().enable_rosout(false);
    setup.wait_for_flow_publishers = true;
    let ctx = localhost_context(domain);
    let summary = run_sim_node(&ctx, setup, std::future::pending())
        .await
        .expect("sim_node run");
    assert_eq!((summary.steps, summary.scans), (128, 32));
    drop(ctx);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn a_restarted_simulator_gets_a_fresh_estimate() {
    require_private_netns();
    let domain = 193;
    let s = Scenario::load_arg("lab_yard").unwrap();
    let p = s.simulation.initial_pose;
    let mut options = slam_node_options(
        &s,
        Method::EkfSlam,
        [p.x_m, p.y_m, p.theta_rad],
        RosArgs::default(),
        true,
    )
    .unwrap();
    options.enable_rosout = false;
    let mut slam = spawn_slam_node(localhost_context(domain), options);
    wait_progress(&mut slam.progress, |p| p.ready).await;
    let last_ns = 128 * 250_000_000;

    simulate(domain).await;
    wait_progress(&mut slam.progress, |p| {
        p.last_odometry_ns == Some(last_ns) && p.counters.detection_messages_applied == 32
    })
    .await;
    // The simulator again, from t = 0: a jump back of 32 s.
    simulate(domain).await;
    wait_progress(&mut slam.progress, |p| {
        p.counters.time_jump_resets == 1
            && p.last_odometry_ns == Some(last_ns)
            && p.counters.detection_messages_applied == 64
    })
    .await;

    let _ = slam.stop.send(());
    let summary = slam.task.await.unwrap().expect("slam node failed");
    let c = &summary.counters;
    assert_eq!(c.time_jump_resets, 1, "{}", c.summary_line());
    assert_eq!(c.dropped_total(), 0, "{}", c.summary_line());
    assert_eq!(c.odometry_accepted, 2 * 129);

    // The second run's estimate is a fresh run's: the offline runner's final pose and map,
    // bit for bit.
    let mc = monte_carlo::run(&s, s.seed, 1, 1, &|| {}).unwrap();
    let off = mc.first_run.method(Method::EkfSlam);
    assert_eq!(
        summary.filter.pose(),
        off.steps.last().unwrap().estimated_pose,
        "final pose"
    );
    let map: Vec<_> = summary.filter.landmarks().collect();
    assert_eq!(map.len(), off.final_map.len());
    for (l, o) in map.iter().zip(&off.final_map) {
        assert_eq!(l.id, o.estimate.map_id, "landmark ids");
        assert_eq!(
            [l.x_m, l.y_m],
            [o.estimate.x_m, o.estimate.y_m],
            "landmark {}",
            l.id
        );
    }
    assert_eq!(
        (c.applied_late, c.applied_without_odometry),
        (0, 0),
        "every scan applied in order, as offline: {}",
        c.summary_line()
    );
}
