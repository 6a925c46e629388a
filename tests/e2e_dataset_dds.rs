//! End to end over DDS on recorded data: the committed MR.CLAM excerpt replayed by the
//! dataset replay node to EKF-SLAM and the odometry-only baseline
//! (`ekf_slam::demo::dataset::run_dataset_demo`) gives exactly the report of the offline
//! dataset run on the same scenario (every field but the wall-clock `run_time_s`).
//!
//! These tests open sockets: `scripts/test.sh` runs them inside a private network namespace
//! (`--include-ignored`). Each test has its own DDS domain (181–182).

use std::path::Path;

use ekf_slam::dataset_run::report::DatasetReport;
use ekf_slam::dataset_run::{self, DatasetInput, DatasetScenario};
use ekf_slam::demo::dataset::{run_dataset_demo, DatasetDemoConfig};
use ros_runtime::dds_test_support::require_private_netns;

const EXCERPT: &str = "\
name: excerpt
description: the synthetic excerpt
dataset:
  format: mrclam
  dir: tests/data/mrclam_excerpt
  robot: 1
  calibration_end_s: 30
  max_abs_bearing_rad: MAX_BEARING
filter:
  motion_model: odometry
  motion_noise_scaling: per_sqrt_second
  motion_noise_std: { v_mps: 0.02, omega_radps: 0.05 }
  observation_noise_std: { range_m: 0.03, bearing_rad: 0.004 }
  range_noise_fraction: 0.02
  association: ASSOCIATION
  innovation_gate_probability: 0.999
";

fn scenario(association: &str, max_bearing: &str) -> DatasetScenario {
    let text = EXCERPT
        .replace("ASSOCIATION", association)
        .replace("MAX_BEARING", max_bearing);
    DatasetScenario::from_yaml_str(Path::new("excerpt.yaml"), &text).unwrap()
}

/// The report as JSON with the wall-clock times zeroed.
fn json_without_times(mut r: DatasetReport) -> String {
    for m in &mut r.methods {
        m.run_time_s = 0.0;
    }
    r.to_json()
}

async fn assert_demo_equals_offline(s: DatasetScenario, domain_id: u16) -> DatasetReport {
    let offline = DatasetReport::new(&dataset_run::run(&s).unwrap());
    let input = DatasetInput::load(&s.dataset).unwrap();
    let cfg = DatasetDemoConfig {
        scenario: s,
        input,
        speed: 0.0,
        domain_id,
        log_level: ros_runtime::LogLevel::Warn,
        timeout: std::time::Duration::from_secs(300),
        namespace: "/".into(),
        baseline_over_dds: true,
    };
    let outcome = run_dataset_demo(&cfg).await.unwrap();
    assert!(
        outcome.exact(),
        "nothing dropped: {} / {}, replay {:?}",
        outcome.slam_nodes[0].counters.summary_line(),
        outcome.slam_nodes[1].counters.summary_line(),
        outcome.replay
    );
    // Each slam node both broadcasts and listens on /tf: a listener that held the
    // broadcasters back made their writes time out once the replay ran at full speed.
    for n in &outcome.slam_nodes {
        assert_eq!(n.publish_failures, 0, "{}: failed writes", n.node);
    }
    let scans = outcome.run.tracks[0].0.with_truth.len() as u64;
    assert!(scans > 0 && outcome.replay.scans >= scans);
    for n in &outcome.slam_nodes {
        assert_eq!(n.counters.detection_messages_applied, outcome.replay.scans);
        assert_eq!(n.counters.detections_applied, outcome.replay.detections);
    }
    assert_eq!(
        json_without_times(outcome.report.clone()),
        json_without_times(offline.clone()),
        "report over DDS vs offline"
    );
    offline
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn excerpt_known_ids_over_dds_equals_the_offline_run() {
    require_private_netns();
    let r = assert_demo_equals_offline(scenario("known", "null"), 181).await;
    // The scores that need the wire's NIS are there, not only the map.
    assert!(r.methods[0].nis_mean.is_some() && r.methods[0].map_rms_m.is_some());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn excerpt_nearest_neighbour_with_edge_gate_over_dds_equals_the_offline_run() {
    require_private_netns();
    let r = assert_demo_equals_offline(scenario("nearest_neighbour", "0.45"), 182).await;
    assert!(
        r.methods[0].edge_dropped > 0,
        "the gate drops some detections"
    );
}
