//! `ekf-slam export-bag DATASET_SCENARIO --out DIR`: a recorded robot log written as a
//! rosbag2 bag (MCAP) holding what the dataset replay node (`/dataset_player` of
//! [`super::dataset`]) publishes, message for message: the frames of
//! [`ReplayMessages`], the sequence the node itself publishes, on the topics and with the
//! QoS that `ekf-slam demo --record` stores for them.
//!
//! No DDS is involved, so the log time of a message is its stamp (the dataset's clock)
//! plus its place in the step: `/clock` +0 ns, `odom` +1 ns, `landmark_detections` +2 ns,
//! `/tf` +3 ns. Ordering by log time, as `ros2 bag play` and the readers do, then gives
//! the replay's order even where a reader does not keep the order of equal times.

use std::path::Path;

use rosbag::{BagSummary, BagWriter, WriterOptions};
use sim_node::node::params::SimNodeParams;
use sim_node::node::replay::{ReplayMessage, ReplayMessages};

use super::DemoError;
use crate::dataset_run::{DatasetInput, DatasetScenario};

/// Writes the replay of `scenario`'s log (`input`, loaded from it) to the bag directory
/// `dir`, which must not exist or be empty. The topics are those of the replay node in the
/// root namespace: `/clock`, `/odom`, `/landmark_detections`, `/tf`.
pub fn export_bag(
    scenario: &DatasetScenario,
    input: &DatasetInput,
    dir: &Path,
) -> Result<BagSummary, DemoError> {
    let bag = |e: rosbag::BagError| DemoError::Setup(format!("{}: {e}", dir.display()));
    let replay = super::dataset::replay_input(scenario, input);
    let frames = SimNodeParams::default().frames.to_frames();
    let sequence =
        ReplayMessages::new(&replay, frames).map_err(|e| DemoError::Setup(e.to_string()))?;
    let root = |t: &str| Ok(format!("/{}", t.trim_start_matches('/')));
    let topics = super::record::estimator_input_topics(&root)?;
    let mut writer = BagWriter::create(dir, WriterOptions::default()).map_err(bag)?;
    let mut ids = Vec::new();
    for t in &topics {
        ids.push(
            writer
                .add_topic(&t.name, &t.type_name, &[t.offered_qos])
                .map_err(bag)?,
        );
    }
    let [clock, odom, detections, tf] = [ids[0], ids[1], ids[2], ids[3]];
    for frame in sequence {
        let stamp_ns = u64::try_from(frame.stamp.to_nanos()).map_err(|_| {
            DemoError::Setup(format!("stamp {} ns before 1970", frame.stamp.to_nanos()))
        })?;
        for m in frame.messages() {
            match m {
                ReplayMessage::Clock(t) => {
                    let msg = msgs::rosgraph_msgs::Clock { clock: t };
                    writer.write(clock, stamp_ns, &msg)
                }
                ReplayMessage::Odometry(msg) => writer.write(odom, stamp_ns + 1, msg),
                ReplayMessage::Detections(msg) => writer.write(detections, stamp_ns + 2, msg),
                ReplayMessage::Tf(msg) => writer.write(tf, stamp_ns + 3, msg),
            }
            .map_err(bag)?;
        }
    }
    writer.finish().map_err(bag)
}

/// [`export_bag`] of the dataset scenario file `path`.
pub fn export_bag_file(path: &Path, dir: &Path) -> Result<BagSummary, DemoError> {
    let scenario = DatasetScenario::load(path)?;
    let input = DatasetInput::load(&scenario.dataset)
        .map_err(|e| DemoError::Setup(format!("{}: {e}", path.display())))?;
    export_bag(&scenario, &input, dir)
}
