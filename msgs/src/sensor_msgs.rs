//! `sensor_msgs`: only [`CompressedImage`], which `visualization_msgs/Marker` embeds.

use serde::{Deserialize, Serialize};

use crate::{ros_message::ros_message, std_msgs::Header};

/// `sensor_msgs/msg/CompressedImage`: an encoded (e.g. png, jpeg) image.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Acquisition time and camera frame.
    pub header: Header,
    /// Encoding, e.g. `"png"` or `"jpeg"`.
    pub format: String,
    /// The encoded image.
    pub data: Vec<u8>,
}
ros_message!(CompressedImage, "sensor_msgs", "CompressedImage");
