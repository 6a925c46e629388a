//! `diagnostic_msgs`: [`DiagnosticArray`] (the payload of `/diagnostics`), [`DiagnosticStatus`]
//! and [`KeyValue`].

use serde::{Deserialize, Serialize};

use crate::{ros_message::ros_message, std_msgs::Header};

/// `diagnostic_msgs/msg/KeyValue`: one labelled value of a status.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// What the value is (the label monitors show).
    pub key: String,
    /// The value, as text.
    pub value: String,
}
ros_message!(KeyValue, "diagnostic_msgs", "KeyValue");

impl KeyValue {
    /// A key and its value.
    pub fn new(key: impl Into<String>, value: impl Into<String>) -> Self {
        KeyValue {
            key: key.into(),
            value: value.into(),
        }
    }
}

/// `diagnostic_msgs/msg/DiagnosticStatus`: the state of one component.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], [`DiagnosticStatus::WARN`], [`DiagnosticStatus::ERROR`] or
    /// [`DiagnosticStatus::STALE`] (`byte` in the .msg).
    pub level: u8,
    /// Component name, conventionally `<node>: <part>`.
    pub name: String,
    /// A one-line description of the state.
    pub message: String,
    /// Hardware the component runs on; empty for software.
    pub hardware_id: String,
    /// The values behind the state.
    pub values: Vec<KeyValue>,
}
ros_message!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");

impl DiagnosticStatus {
    /// Level: everything is fine.
    pub const OK: u8 = 0;
    /// Level: something needs attention.
    pub const WARN: u8 = 1;
    /// Level: the component is failing.
    pub const ERROR: u8 = 2;
    /// Level: no recent information.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`: the statuses published together at one time.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// When the statuses were taken (frame unused).
    pub header: Header,
    /// The statuses.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");
