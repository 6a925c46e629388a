//! `std_msgs`: [`Header`] and [`ColorRGBA`].

use serde::{Deserialize, Serialize};

use crate::{builtin_interfaces::Time, ros_message::ros_message};

/// `std_msgs/msg/Header`: time stamp and coordinate frame of stamped data.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time of the data.
    pub stamp: Time,
    /// Coordinate frame the data is expressed in.
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header");

impl Header {
    /// A header with the given stamp and frame.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Self {
        Header {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}

/// `std_msgs/msg/ColorRGBA`: a colour, components in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha (0 = transparent, 1 = opaque).
    pub a: f32,
}
ros_message!(ColorRGBA, "std_msgs", "ColorRGBA");

impl ColorRGBA {
    /// A colour from its components.
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        ColorRGBA { r, g, b, a }
    }
}
