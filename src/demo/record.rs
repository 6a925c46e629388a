//! `ekf-slam demo --record DIR`: a recorder participant of its own (`/rosbag2_recorder`,
//! as `ros2 bag record` names its node) subscribed to every topic the demo's nodes
//! publish. It joins after the estimators and evaluators exist and before the simulator
//! publishes its first sample (the simulator waits for it as a third subscriber of the
//! estimators' inputs), so the bag holds the whole run.

use std::path::Path;
use std::time::Duration;

use msgs::ekf_slam_msgs::{Associations, EvaluationState, SlamState};
use msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path as PathMsg};
use msgs::rosgraph_msgs::Clock;
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use rosbag::QosProfile as Q;
use slam_node::node::SlamNodeTopics;

use super::{context, DemoError, BASELINE_NAMESPACE};
use crate::bag_dds::record::{RecordTopic, Recorder};

/// What the simulator node and the dataset replay node both publish, with the QoS they
/// offer: `/clock`, `odom`, `landmark_detections` and `/tf` (`sim` resolves the relative
/// names).
pub(super) fn estimator_input_topics(
    sim: &dyn Fn(&str) -> Result<String, DemoError>,
) -> Result<[RecordTopic; 4], DemoError> {
    let sensor = Q::reliable(sim_node::node::params::SimNodeParams::default().qos_depth as u32);
    Ok([
        RecordTopic::of::<Clock>("/clock", Q::best_effort(1)),
        RecordTopic::of::<Odometry>(&sim("odom")?, sensor),
        RecordTopic::of::<ObservationRangeBearing>(&sim("landmark_detections")?, sensor),
        RecordTopic::of::<TFMessage>("/tf", Q::reliable(100)),
    ])
}

/// Every topic of the demo with the QoS its publisher offers: the simulator's outputs
/// (`sim` resolves its relative names), both estimators' outputs and both evaluations.
pub(super) fn topics(
    sim: &dyn Fn(&str) -> Result<String, DemoError>,
    estimators: [&SlamNodeTopics; 2],
) -> Result<Vec<RecordTopic>, DemoError> {
    let sensor = Q::reliable(sim_node::node::params::SimNodeParams::default().qos_depth as u32);
    let latched = Q::reliable(1).transient_local();
    let [clock, odom, detections, tf] = estimator_input_topics(sim)?;
    let mut t = vec![
        clock,
        odom,
        detections,
        RecordTopic::of::<PoseStamped>(&sim("ground_truth/pose")?, sensor),
        RecordTopic::of::<MarkerArray>(&sim("ground_truth/landmarks")?, latched),
        tf,
    ];
    for e in estimators {
        t.extend([
            RecordTopic::of::<PoseWithCovarianceStamped>(&e.pose, Q::reliable(1000)),
            RecordTopic::of::<PathMsg>(&e.path, Q::reliable(10)),
            RecordTopic::of::<MarkerArray>(&e.landmarks, latched),
            RecordTopic::of::<SlamState>(&e.state, latched),
            RecordTopic::of::<Associations>(&e.associations, Q::reliable(1000)),
        ]);
    }
    for ns in ["", BASELINE_NAMESPACE] {
        t.push(RecordTopic::of::<EvaluationState>(
            &format!("{ns}/evaluation"),
            Q::reliable(100),
        ));
    }
    // The estimators share `/tf` with the simulator (the baseline publishes none).
    t.dedup_by(|a, b| a.name == b.name);
    Ok(t)
}

/// The recorder with its participant, node and spinner.
pub(super) struct DemoRecorder {
    recorder: Recorder,
    node: ros2_client::Node,
    spinner: tokio::task::JoinHandle<()>,
    _context: ros2_client::Context,
}

impl DemoRecorder {
    pub(super) fn start(
        domain: u16,
        dir: &Path,
        topics: &[RecordTopic],
    ) -> Result<DemoRecorder, DemoError> {
        let setup = |e: String| DemoError::Setup(format!("recorder: {e}"));
        let context = context(domain)?;
        let name = ros2_client::NodeName::new("/", "rosbag2_recorder")
            .map_err(|e| setup(format!("{e:?}")))?;
        let mut node = context
            .new_node(name, ros2_client::NodeOptions::new().enable_rosout(false))
            .map_err(|e| setup(format!("{e:?}")))?;
        let spinner = node.spinner().map_err(|e| setup(format!("{e:?}")))?;
        let spinner = tokio::spawn(async move {
            let _ = spinner.spin().await;
        });
        let recorder = Recorder::start(&mut node, dir, topics).map_err(|e| setup(e.to_string()))?;
        Ok(DemoRecorder {
            recorder,
            node,
            spinner,
            _context: context,
        })
    }

    /// Closes the bag once the last samples (the estimators' final latched outputs) are in.
    pub(super) async fn finish(self) -> Result<rosbag::BagSummary, DemoError> {
        let summary = self
            .recorder
            .finish(Duration::from_millis(300))
            .await
            .map_err(|e| DemoError::Setup(format!("recorder: {e}")))?;
        ros_runtime::shutdown::close_node(self.node, self.spinner, Duration::from_secs(2)).await;
        Ok(summary)
    }
}
