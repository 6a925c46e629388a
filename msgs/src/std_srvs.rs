//! `std_srvs`: [`Trigger`], a request without arguments answered with success and a message.
//!
//! A service is a request type and a response type on two DDS topics
//! (`rq/<name>Request`, `rr/<name>Reply`); [`RosService`] names both.

use serde::{Deserialize, Serialize};

use crate::ros_message::{ros_message, RosService};

/// `std_srvs/srv/Trigger` request: no fields.
///
/// rosidl gives every empty structure one `uint8 structure_needs_at_least_one_member`
/// (0), since IDL has no empty structs; it is on the wire, so it is here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TriggerRequest {
    /// rosidl's placeholder member, always 0.
    pub structure_needs_at_least_one_member: u8,
}
ros_message!(TriggerRequest, "std_srvs", "Trigger_Request", "srv");

/// `std_srvs/srv/Trigger` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether the request was carried out.
    pub success: bool,
    /// What happened, or why not.
    pub message: String,
}
ros_message!(TriggerResponse, "std_srvs", "Trigger_Response", "srv");

impl TriggerResponse {
    /// A response: `Ok` is success with its message, `Err` failure with the reason.
    pub fn from_result(r: Result<String, String>) -> TriggerResponse {
        let success = r.is_ok();
        let message = r.unwrap_or_else(|e| e);
        TriggerResponse { success, message }
    }
}

/// `std_srvs/srv/Trigger`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Trigger;

impl RosService for Trigger {
    const PACKAGE: &'static str = "std_srvs";
    const NAME: &'static str = "Trigger";
    type Request = TriggerRequest;
    type Response = TriggerResponse;
}
