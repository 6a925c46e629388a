//! `ekf-slam export-bag`: the committed MR.CLAM excerpt written as a bag, then run through
//! the slam node's logic as `ekf-slam run --bag` runs it (no DDS), ends in exactly the
//! offline dataset run's final state; the bag holds what the replay node publishes.

use std::path::{Path, PathBuf};
use std::process::Command;

use ekf_slam::dataset_run::{self, DatasetInput, DatasetScenario};
use ekf_slam::demo::dataset::{replay_input, slam_params_yaml};
use ekf_slam::runner::bag::{self, BagTopics, Recording};
use ekf_slam::runner::Method;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry;
use msgs::rosgraph_msgs::Clock;
use msgs::tf2_msgs::TFMessage;
use sim_node::node::params::SimNodeParams;
use sim_node::node::replay::ReplayMessages;
use slam_node::node::SlamNodeOptions;

/// The excerpt scenario of tests/dataset_run.rs (known IDs).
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

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ekf_slam_export_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes the scenario file into `dir` and exports it with the binary to `dir/bag`.
fn export(dir: &Path, association: &str, max_bearing: &str) -> (DatasetScenario, PathBuf) {
    let text = EXCERPT
        .replace("ASSOCIATION", association)
        .replace("MAX_BEARING", max_bearing);
    let file = dir.join("excerpt.yaml");
    std::fs::write(&file, &text).unwrap();
    let bag_dir = dir.join("bag");
    let out = Command::new(env!("CARGO_BIN_EXE_ekf-slam"))
        .args(["export-bag", file.to_str().unwrap(), "--out"])
        .arg(&bag_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let scenario = DatasetScenario::from_yaml_str(&file, &text).unwrap();
    (scenario, bag_dir)
}

/// The bag through the slam node's logic, configured by `dataset_player
/// --print-slam-params`' file, as `ekf-slam run --bag B --params-file F` runs it.
fn run_bag(scenario: &DatasetScenario, bag_dir: &Path, dir: &Path) -> slam_node::EkfSlam {
    let params = dir.join("slam_params.yaml");
    std::fs::write(&params, slam_params_yaml(scenario).unwrap()).unwrap();
    let ros = ["--ros-args", "--params-file", params.to_str().unwrap()].map(String::from);
    let options = SlamNodeOptions::new(ros_runtime::RosArgs::parse(ros.to_vec()).unwrap());
    let recording = Recording::read(bag_dir, &BagTopics::default()).unwrap();
    let mut node = bag::offline_node(&options).unwrap();
    recording.feed(&mut node, |_, _| Ok(())).unwrap();
    let c = node.counters();
    assert_eq!(c.dropped_total(), 0, "{c:?}");
    assert_eq!(c.applied_without_odometry, 0);
    assert_eq!(node.pending_detections(), 0);
    assert!(c.detection_messages_applied > 0);
    node.filter().clone()
}

fn assert_bag_run_equals_offline(association: &str, max_bearing: &str) {
    let dir = tmp_dir(association);
    let (scenario, bag_dir) = export(&dir, association, max_bearing);
    let from_bag = run_bag(&scenario, &bag_dir, &dir);
    let input = DatasetInput::load(&scenario.dataset).unwrap();
    let config = Method::EkfSlam.filter_config(&scenario.filter);
    let (_, offline) = dataset_run::run_filter_final(&input, &config, |_| {}).unwrap();
    assert!(offline.landmark_count() > 0);
    assert_eq!(
        from_bag.landmark_ids().collect::<Vec<_>>(),
        offline.landmark_ids().collect::<Vec<_>>(),
        "{association}"
    );
    // Bit for bit: the same numbers in the same order through the same filter.
    assert_eq!(from_bag.mean(), offline.mean(), "{association}: mean");
    assert_eq!(
        from_bag.covariance_matrix(),
        offline.covariance_matrix(),
        "{association}: covariance"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exported_excerpt_run_as_a_bag_ends_in_the_offline_state_known_ids() {
    assert_bag_run_equals_offline("known", "null");
}

#[test]
fn exported_excerpt_with_edge_gate_run_as_a_bag_ends_in_the_offline_state_nearest_neighbour() {
    assert_bag_run_equals_offline("nearest_neighbour", "0.45");
}

/// The bag holds the replay's messages, decoded equal, in the replay's order, with the
/// demo recorder's QoS; the image-edge gate leaves detections out as the replay does.
#[test]
fn exported_bag_holds_the_replay_sequence() {
    let dir = tmp_dir("sequence");
    let (scenario, bag_dir) = export(&dir, "known", "0.45");
    let input = DatasetInput::load(&scenario.dataset).unwrap();
    let replay = replay_input(&scenario, &input);
    let frames = SimNodeParams::default().frames.to_frames();
    let bag = rosbag::Bag::open(&bag_dir).unwrap();
    let names: Vec<_> = bag.topics().iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["/clock", "/odom", "/landmark_detections", "/tf"]);
    let meta = bag.metadata().unwrap();
    let qos = |name: &str| {
        let t = meta.topics.iter().find(|t| t.name == name).unwrap();
        t.offered_qos_profiles.clone()
    };
    let depth = SimNodeParams::default().qos_depth as u32;
    assert_eq!(qos("/clock"), [rosbag::QosProfile::best_effort(1)]);
    assert_eq!(qos("/odom"), [rosbag::QosProfile::reliable(depth)]);
    assert_eq!(
        qos("/landmark_detections"),
        [rosbag::QosProfile::reliable(depth)]
    );
    assert_eq!(qos("/tf"), [rosbag::QosProfile::reliable(100)]);

    let mut messages = bag.messages().iter();
    let mut next = |topic: &str| {
        let m = messages.next().expect("a message");
        assert_eq!(bag.topics()[m.topic].name, topic);
        m
    };
    let (mut steps, mut scans) = (0, 0);
    for frame in ReplayMessages::new(&replay, frames).unwrap() {
        let stamp = frame.stamp.to_nanos() as u64;
        let m = next("/clock");
        assert_eq!(m.log_time_ns, stamp);
        assert_eq!(bag.decode::<Clock>(m).unwrap().clock, frame.stamp);
        let m = next("/odom");
        assert_eq!(bag.decode::<Odometry>(m).unwrap(), frame.odom);
        if let Some(d) = &frame.detections {
            let m = next("/landmark_detections");
            assert_eq!(&bag.decode::<ObservationRangeBearing>(m).unwrap(), d);
            assert!(d.sensed_data.iter().all(|o| o.yaw.abs() <= 0.45));
            scans += 1;
        }
        if let Some(tf) = &frame.tf {
            let m = next("/tf");
            assert_eq!(&bag.decode::<TFMessage>(m).unwrap(), tf);
            steps += 1;
        }
    }
    assert!(messages.next().is_none());
    assert!(steps > 1000 && scans > 100, "{steps} steps, {scans} scans");
    let outside = input
        .log
        .scans
        .iter()
        .flat_map(|s| &s.landmarks)
        .filter(|d| d.bearing_rad.abs() > 0.45)
        .count();
    assert!(outside > 0, "the gate must have something to leave out");
    let _ = std::fs::remove_dir_all(&dir);
}
