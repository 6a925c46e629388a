//! The node's own recording (parameter `record_bag`): every message it receives on its
//! inputs and every message it publishes, written into a rosbag2 bag as it goes, logged at
//! the system time. Messages are recorded as the node saw them (decoded) or made them, in
//! our byte-exact encoding, so the bag holds the wire bytes.

use std::collections::HashMap;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use msgs::diagnostic_msgs::DiagnosticArray;
use msgs::ekf_slam_msgs::{Associations, SlamState};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path as PathMsg};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use msgs::RosMessage;
use rosbag::{BagError, BagWriter, QosProfile, TopicId, WriterOptions};
use serde::Serialize;

use super::SlamNodeTopics;

/// The open bag and one topic per input and output.
pub(super) struct NodeRecorder {
    writer: Option<BagWriter>,
    ids: HashMap<String, TopicId>,
}

impl NodeRecorder {
    /// Creates the bag `dir` with the node's resolved topics and the QoS it uses for them
    /// (`input_depths`: odometry and detections history depths, `input_reliable`: their
    /// reliability).
    pub(super) fn create(
        dir: &Path,
        t: &SlamNodeTopics,
        input_depths: (usize, usize),
        input_reliable: bool,
        publish_tf: bool,
    ) -> Result<NodeRecorder, BagError> {
        let mut w = BagWriter::create(dir, WriterOptions::default())?;
        let latched = QosProfile::reliable(1).transient_local();
        let input = |depth: usize| {
            if input_reliable {
                QosProfile::reliable(depth as u32)
            } else {
                QosProfile::best_effort(depth as u32)
            }
        };
        let mut ids = HashMap::new();
        let mut add = |w: &mut BagWriter, name: &str, type_name: String, qos: QosProfile| {
            w.add_topic(name, &type_name, &[qos])
                .map(|id| ids.insert(name.to_owned(), id))
        };
        add(
            &mut w,
            &t.odom,
            Odometry::ros_type_name(),
            input(input_depths.0),
        )?;
        add(
            &mut w,
            &t.detections,
            ObservationRangeBearing::ros_type_name(),
            input(input_depths.1),
        )?;
        add(
            &mut w,
            &t.pose,
            PoseWithCovarianceStamped::ros_type_name(),
            QosProfile::reliable(1000),
        )?;
        add(
            &mut w,
            &t.path,
            PathMsg::ros_type_name(),
            QosProfile::reliable(10),
        )?;
        add(&mut w, &t.landmarks, MarkerArray::ros_type_name(), latched)?;
        add(&mut w, &t.state, SlamState::ros_type_name(), latched)?;
        add(
            &mut w,
            &t.associations,
            Associations::ros_type_name(),
            QosProfile::reliable(1000),
        )?;
        if !t.diagnostics.is_empty() {
            add(
                &mut w,
                &t.diagnostics,
                DiagnosticArray::ros_type_name(),
                QosProfile::reliable(1),
            )?;
        }
        if publish_tf {
            add(
                &mut w,
                &t.tf,
                TFMessage::ros_type_name(),
                QosProfile::reliable(100),
            )?;
        }
        Ok(NodeRecorder {
            writer: Some(w),
            ids,
        })
    }

    /// Records `msg` on `topic`; an error closes the bag and is returned once.
    pub(super) fn record<M: RosMessage + Serialize>(
        &mut self,
        topic: &str,
        msg: &M,
    ) -> Result<(), BagError> {
        let (Some(w), Some(&id)) = (self.writer.as_mut(), self.ids.get(topic)) else {
            return Ok(());
        };
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let r = w.write(id, now, msg);
        if r.is_err() {
            if let Some(w) = self.writer.take() {
                let _ = w.finish();
            }
        }
        r
    }

    /// Closes the bag.
    pub(super) fn finish(mut self) -> Result<(), BagError> {
        match self.writer.take() {
            Some(w) => w.finish().map(|_| ()),
            None => Ok(()),
        }
    }
}
