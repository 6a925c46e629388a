//! End to end over DDS: the simulator node, EKF-SLAM, the odometry-only baseline and their
//! evaluators in one process (`ekf_slam::demo::run_demo`) give exactly the numbers of the
//! offline runner on the same scenario and seed.
//!
//! These tests open sockets, so a plain `cargo test` lists them as ignored;
//! `scripts/test.sh` runs them inside a private network namespace (`--include-ignored`):
//!
//! ```text
//! scripts/test.sh over_dds   # a test-name filter, as for `cargo test`
//! ```
//!
//! Every test has its own DDS domain (171–174) and loopback-only participants, so they run
//! in parallel without cross-talk.

use ekf_slam::demo::{run_demo, DemoConfig, DemoOutcome};
use ekf_slam::monte_carlo;
use ekf_slam::report::RunReport;
use ekf_slam::runner::{Method, RunResult};
use ekf_slam::scenario::Scenario;
use ros_runtime::dds_test_support::require_private_netns;
use sim_node::node::eval::EstimateSource;

fn offline(scenario: &str, seed: u64) -> (RunReport, RunResult) {
    offline_scenario(&Scenario::load_arg(scenario).unwrap(), seed)
}

fn offline_scenario(s: &Scenario, seed: u64) -> (RunReport, RunResult) {
    let mc = monte_carlo::run(s, seed, 1, 1, &|| {}).unwrap();
    (RunReport::from_monte_carlo(&mc), mc.first_run)
}

async fn demo(cfg: DemoConfig) -> DemoOutcome {
    run_demo(&cfg, |_| {}, std::future::pending())
        .await
        .unwrap_or_else(|e| panic!("demo of {} failed: {e}", cfg.scenario.name))
}

/// The report is identical as JSON text, and so is every step's row (except the NIS, which
/// is not on the wire).
fn assert_same(outcome: &DemoOutcome, offline: &(RunReport, RunResult)) {
    let (report, run) = offline;
    assert_eq!(outcome.report.to_json(), report.to_json(), "JSON report");
    assert!(
        outcome.exact(),
        "every estimate arrived exactly: evaluators {:?} / {:?}, slam nodes {} / {}, sim {:?}",
        outcome.evaluations[0].anomalies,
        outcome.evaluations[1].anomalies,
        outcome.slam_nodes[0].counters.summary_line(),
        outcome.slam_nodes[1].counters.summary_line(),
        outcome.sim
    );
    for m in Method::ALL {
        let dds = outcome.monte_carlo.first_run.method(m);
        let off = run.method(m);
        assert_eq!(dds.steps.len(), off.steps.len(), "{m:?} steps");
        for (a, b) in dds.steps.iter().zip(&off.steps) {
            let mut b = *b;
            b.metrics.nis = None;
            b.metrics.nis_dof = None;
            assert_eq!(*a, b, "{m:?} at t = {} s", b.metrics.time_s);
        }
        assert_eq!(dds.final_map, off.final_map, "{m:?} final map");
        let mut summary = off.summary;
        summary.mean_nis_per_dof = None;
        summary.nis_samples = 0;
        summary.nis_in_band_95 = None;
        assert_eq!(dds.summary, summary, "{m:?} summary");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn lab_yard_over_dds_equals_the_offline_run() {
    require_private_netns();
    let cfg = DemoConfig::new("lab_yard", 171).unwrap();
    let outcome = demo(cfg).await;
    assert_same(&outcome, &offline("lab_yard", 7));
    assert_eq!(outcome.sim.steps, 128);
    assert_eq!(outcome.sim.scans, 32);
    // Scan steps come from slam/state, the others from slam/pose with the exact heading.
    let slam = &outcome.evaluations[0];
    for s in &slam.steps {
        let want = if s.k % 4 == 0 {
            EstimateSource::State
        } else {
            EstimateSource::Pose
        };
        assert_eq!(s.source, want, "step {}", s.k);
    }
    // Both filters saw every input once, in order.
    for node in &outcome.slam_nodes {
        assert_eq!(node.counters.odometry_accepted, 129, "{}", node.node);
        assert_eq!(
            node.counters.detection_messages_applied, 32,
            "{}",
            node.node
        );
        assert_eq!(node.counters.detections_applied, outcome.sim.detections);
    }
    // EKF-SLAM beats the baseline on the lab yard (the README's table).
    let [slam, baseline] = [&outcome.report.methods[0], &outcome.report.methods[1]];
    assert!(slam.position_error_m < baseline.position_error_m);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn course_default_over_dds_equals_the_offline_run() {
    // dt = 0.1 s (not a power of two), velocity model, filter noise ≠ simulation noise.
    require_private_netns();
    let cfg = DemoConfig::new("course_default", 172).unwrap();
    let outcome = demo(cfg).await;
    assert_same(
        &outcome,
        &offline("course_default", outcome.monte_carlo.base_seed),
    );
    assert_eq!(outcome.sim.steps, 800);
}

/// Unknown IDs with clutter, missed detections, tentative landmarks and the loop-closure
/// support rule (q5, JCBB): the evaluators score the scans from `slam/associations`, so
/// the DDS run equals the offline one association metrics included.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn unknown_ids_with_clutter_over_dds_equal_the_offline_run() {
    require_private_netns();
    let cfg = DemoConfig::new("q5_long_loop_dense_jcbb", 175).unwrap();
    let outcome = demo(cfg).await;
    let offline = offline("q5_long_loop_dense_jcbb", outcome.monte_carlo.base_seed);
    assert_same(&outcome, &offline);
    let slam = &outcome.report.methods[0];
    assert!(
        slam.wrong_associations > 0.0,
        "clutter is fused now and then: {slam:?}"
    );
    assert_eq!(outcome.sim.steps, 2000);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn paced_run_with_another_seed_equals_the_offline_run() {
    // Wall-clock pacing (speed 16: the 32 s loop in 2 s) changes nothing but the timing.
    require_private_netns();
    let mut cfg = DemoConfig::new("lab_yard", 173).unwrap();
    cfg.speed = 16.0;
    cfg.seed = 11;
    let outcome = demo(cfg).await;
    assert!(
        outcome.wall_time_s >= 1.9,
        "paced: {} s for 32 simulated s at ×16",
        outcome.wall_time_s
    );
    assert_same(&outcome, &offline("lab_yard", 11));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn remapped_topics_carry_the_same_run() {
    // `-r` on the input topics of every node: the simulator publishes, and both slam nodes
    // subscribe, under the new names; the result does not change.
    require_private_netns();
    let mut cfg = DemoConfig::new("lab_yard", 174).unwrap();
    cfg.ros_args = [
        "-r",
        "odom:=wheel/odom",
        "-r",
        "landmark_detections:=/fiducials",
    ]
    .map(String::from)
    .to_vec();
    let outcome = demo(cfg).await;
    assert_eq!(outcome.slam_nodes[0].topics.odom, "/wheel/odom");
    assert_eq!(outcome.slam_nodes[0].topics.detections, "/fiducials");
    assert_eq!(outcome.slam_nodes[1].topics.odom, "/wheel/odom");
    assert_eq!(outcome.slam_nodes[1].topics.detections, "/fiducials");
    assert_eq!(outcome.slam_nodes[1].topics.pose, "/baseline/slam/pose");
    assert_same(&outcome, &offline("lab_yard", 7));
}

/// Equal JSON, numbers to a relative 1e-9.
fn assert_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}: keys"
            );
            for (k, v) in x {
                assert_close(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn a_mounted_sensor_equals_the_offline_run() {
    // The camera sits 0.3 m ahead and 0.1 m right of the robot's origin, turned 0.4 rad
    // left: the simulator measures from it, sends the mount as `sensor_pose_on_robot` and
    // puts base_link → camera_link on /tf_static; the offline runner takes the mount from
    // the filter section.
    require_private_netns();
    let mut cfg = DemoConfig::new("lab_yard", 178).unwrap();
    let mount = sim_node::config::SensorMount {
        x_m: 0.3,
        y_m: -0.1,
        yaw_rad: 0.4,
    };
    cfg.scenario.simulation.sensor.mount = mount;
    cfg.node_scenario.simulation.sensor.mount = mount;
    cfg.scenario.filter.sensor_mount = slam_node::config::SensorMountConfig {
        x_m: mount.x_m,
        y_m: mount.y_m,
        yaw_rad: mount.yaw_rad,
    };
    let scenario = cfg.scenario.clone();
    let outcome = demo(cfg).await;
    assert!(outcome.exact(), "every estimate arrived: {:?}", outcome.sim);
    // The slam nodes rebuild the mount's yaw from the message's quaternion, which rounds
    // in the last bits: the same run to 1e-9, not bit for bit.
    let offline_report = offline_scenario(&scenario, 7).0;
    assert_close(
        &serde_json::from_str(&outcome.report.to_json()).unwrap(),
        &serde_json::from_str(&offline_report.to_json()).unwrap(),
        "report",
    );
    let at_origin = offline("lab_yard", 7).0;
    assert_ne!(
        outcome.report.to_json(),
        at_origin.to_json(),
        "the mount changes the measurements"
    );
}
