//! `mrpt_msgs`: range-bearing landmark observations ([`ObservationRangeBearing`]).

use serde::{Deserialize, Serialize};

use crate::{geometry_msgs::Pose, ros_message::ros_message, std_msgs::Header};

/// `mrpt_msgs/msg/SingleRangeBearingObservation`: one detected landmark.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SingleRangeBearingObservation {
    /// Distance to the landmark (m).
    pub range: f64,
    /// Bearing about +z, in the sensor frame (rad).
    pub yaw: f64,
    /// Elevation about +y (rad); 0 for planar sensors.
    pub pitch: f64,
    /// Landmark id, or [`SingleRangeBearingObservation::INVALID_LANDMARK_ID`] if unknown.
    pub id: i32,
}
ros_message!(
    SingleRangeBearingObservation,
    "mrpt_msgs",
    "SingleRangeBearingObservation"
);

impl SingleRangeBearingObservation {
    /// `id` of a detection whose landmark is not identified (a convention of the .msg comments,
    /// not a declared constant).
    pub const INVALID_LANDMARK_ID: i32 = -1;
}

/// `mrpt_msgs/msg/ObservationRangeBearing`: one scan of a range-bearing sensor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObservationRangeBearing {
    /// Acquisition time and robot frame.
    pub header: Header,
    /// Pose of the sensor on the robot.
    pub sensor_pose_on_robot: Pose,
    /// Minimum range of the sensor (m).
    pub min_sensor_distance: f64,
    /// Maximum range of the sensor (m).
    pub max_sensor_distance: f64,
    /// Range noise standard deviation (m).
    pub sensor_std_range: f64,
    /// Bearing noise standard deviation (rad).
    pub sensor_std_yaw: f64,
    /// Elevation noise standard deviation (rad).
    pub sensor_std_pitch: f64,
    /// The detections.
    pub sensed_data: Vec<SingleRangeBearingObservation>,
}
ros_message!(
    ObservationRangeBearing,
    "mrpt_msgs",
    "ObservationRangeBearing"
);
