//! `lifecycle_msgs`: the states, transitions and services of a managed (lifecycle) node
//! (REP-2002), as rclcpp's `LifecycleNode` and `ros2 lifecycle` use them.
//!
//! The numeric IDs are the constants of `State.msg` and `Transition.msg`; the state machine
//! that uses them is slam_node's (`slam_node::node::lifecycle`).

use serde::{Deserialize, Serialize};

use crate::ros_message::{ros_message, RosService};

/// `lifecycle_msgs/msg/State`: a state's ID (the `PRIMARY_STATE_*` / `TRANSITION_STATE_*`
/// constants) and its label.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct State {
    /// One of the constants below.
    pub id: u8,
    /// `unconfigured`, `inactive`, ... (rcl_lifecycle's labels).
    pub label: String,
}
ros_message!(State, "lifecycle_msgs", "State");

impl State {
    /// Not yet known (`PRIMARY_STATE_UNKNOWN`).
    pub const PRIMARY_STATE_UNKNOWN: u8 = 0;
    /// Created, not configured.
    pub const PRIMARY_STATE_UNCONFIGURED: u8 = 1;
    /// Configured, not processing.
    pub const PRIMARY_STATE_INACTIVE: u8 = 2;
    /// Processing.
    pub const PRIMARY_STATE_ACTIVE: u8 = 3;
    /// Shut down; only destruction follows.
    pub const PRIMARY_STATE_FINALIZED: u8 = 4;
    /// Running the configure callback.
    pub const TRANSITION_STATE_CONFIGURING: u8 = 10;
    /// Running the cleanup callback.
    pub const TRANSITION_STATE_CLEANINGUP: u8 = 11;
    /// Running the shutdown callback.
    pub const TRANSITION_STATE_SHUTTINGDOWN: u8 = 12;
    /// Running the activate callback.
    pub const TRANSITION_STATE_ACTIVATING: u8 = 13;
    /// Running the deactivate callback.
    pub const TRANSITION_STATE_DEACTIVATING: u8 = 14;
    /// Running the error callback.
    pub const TRANSITION_STATE_ERRORPROCESSING: u8 = 15;

    /// A state with its ID and label.
    pub fn new(id: u8, label: &str) -> State {
        State {
            id,
            label: label.into(),
        }
    }
}

/// `lifecycle_msgs/msg/Transition`: a transition's ID (the `TRANSITION_*` constants) and
/// its label.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Transition {
    /// One of the constants below.
    pub id: u8,
    /// `configure`, `activate`, ..., `transition_success` (rcl_lifecycle's labels).
    pub label: String,
}
ros_message!(Transition, "lifecycle_msgs", "Transition");

#[allow(missing_docs)] // each constant is named after the transition it identifies
impl Transition {
    pub const TRANSITION_CREATE: u8 = 0;
    pub const TRANSITION_CONFIGURE: u8 = 1;
    pub const TRANSITION_CLEANUP: u8 = 2;
    pub const TRANSITION_ACTIVATE: u8 = 3;
    pub const TRANSITION_DEACTIVATE: u8 = 4;
    pub const TRANSITION_UNCONFIGURED_SHUTDOWN: u8 = 5;
    pub const TRANSITION_INACTIVE_SHUTDOWN: u8 = 6;
    pub const TRANSITION_ACTIVE_SHUTDOWN: u8 = 7;
    pub const TRANSITION_DESTROY: u8 = 8;
    pub const TRANSITION_ON_CONFIGURE_SUCCESS: u8 = 10;
    pub const TRANSITION_ON_CONFIGURE_FAILURE: u8 = 11;
    pub const TRANSITION_ON_CONFIGURE_ERROR: u8 = 12;
    pub const TRANSITION_ON_CLEANUP_SUCCESS: u8 = 20;
    pub const TRANSITION_ON_CLEANUP_FAILURE: u8 = 21;
    pub const TRANSITION_ON_CLEANUP_ERROR: u8 = 22;
    pub const TRANSITION_ON_ACTIVATE_SUCCESS: u8 = 30;
    pub const TRANSITION_ON_ACTIVATE_FAILURE: u8 = 31;
    pub const TRANSITION_ON_ACTIVATE_ERROR: u8 = 32;
    pub const TRANSITION_ON_DEACTIVATE_SUCCESS: u8 = 40;
    pub const TRANSITION_ON_DEACTIVATE_FAILURE: u8 = 41;
    pub const TRANSITION_ON_DEACTIVATE_ERROR: u8 = 42;
    pub const TRANSITION_ON_SHUTDOWN_SUCCESS: u8 = 50;
    pub const TRANSITION_ON_SHUTDOWN_FAILURE: u8 = 51;
    pub const TRANSITION_ON_SHUTDOWN_ERROR: u8 = 52;
    pub const TRANSITION_ON_ERROR_SUCCESS: u8 = 60;
    pub const TRANSITION_ON_ERROR_FAILURE: u8 = 61;
    pub const TRANSITION_ON_ERROR_ERROR: u8 = 62;
    pub const TRANSITION_CALLBACK_SUCCESS: u8 = 97;
    pub const TRANSITION_CALLBACK_FAILURE: u8 = 98;
    pub const TRANSITION_CALLBACK_ERROR: u8 = 99;

    /// A transition with its ID and label.
    pub fn new(id: u8, label: &str) -> Transition {
        Transition {
            id,
            label: label.into(),
        }
    }
}

/// `lifecycle_msgs/msg/TransitionDescription`: a transition and the states it connects.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionDescription {
    /// The transition.
    pub transition: Transition,
    /// Where it starts.
    pub start_state: State,
    /// Where it leads.
    pub goal_state: State,
}
ros_message!(
    TransitionDescription,
    "lifecycle_msgs",
    "TransitionDescription"
);

/// `lifecycle_msgs/msg/TransitionEvent`: published on `~/transition_event` at every step
/// of the state machine.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TransitionEvent {
    /// When (ns).
    pub timestamp: u64,
    /// The transition taken.
    pub transition: Transition,
    /// The state it left.
    pub start_state: State,
    /// The state it entered.
    pub goal_state: State,
}
ros_message!(TransitionEvent, "lifecycle_msgs", "TransitionEvent");

/// The request of the services without arguments (`GetState`, `GetAvailableStates`,
/// `GetAvailableTransitions`): rosidl gives an empty structure one
/// `uint8 structure_needs_at_least_one_member` (0), and it is on the wire.
macro_rules! empty_request {
    ($ty:ident, $name:literal, $wire:literal) => {
        #[doc = concat!("`lifecycle_msgs/srv/", $name, "` request: no fields.")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
        pub struct $ty {
            /// rosidl's placeholder member, always 0.
            pub structure_needs_at_least_one_member: u8,
        }
        ros_message!($ty, "lifecycle_msgs", $wire, "srv");
    };
}

empty_request!(GetStateRequest, "GetState", "GetState_Request");
empty_request!(
    GetAvailableStatesRequest,
    "GetAvailableStates",
    "GetAvailableStates_Request"
);
empty_request!(
    GetAvailableTransitionsRequest,
    "GetAvailableTransitions",
    "GetAvailableTransitions_Request"
);

/// `lifecycle_msgs/srv/GetState` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetStateResponse {
    /// The node's state now.
    pub current_state: State,
}
ros_message!(
    GetStateResponse,
    "lifecycle_msgs",
    "GetState_Response",
    "srv"
);

/// `lifecycle_msgs/srv/ChangeState` request.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateRequest {
    /// The transition to take: by `id`, or by `label` when `id` is `TRANSITION_CREATE` (0)
    /// and the label is not empty (as rclcpp resolves it).
    pub transition: Transition,
}
ros_message!(
    ChangeStateRequest,
    "lifecycle_msgs",
    "ChangeState_Request",
    "srv"
);

/// `lifecycle_msgs/srv/ChangeState` response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ChangeStateResponse {
    /// Whether the transition was taken and its callback succeeded.
    pub success: bool,
}
ros_message!(
    ChangeStateResponse,
    "lifecycle_msgs",
    "ChangeState_Response",
    "srv"
);

/// `lifecycle_msgs/srv/GetAvailableStates` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableStatesResponse {
    /// Every state of the machine.
    pub available_states: Vec<State>,
}
ros_message!(
    GetAvailableStatesResponse,
    "lifecycle_msgs",
    "GetAvailableStates_Response",
    "srv"
);

/// `lifecycle_msgs/srv/GetAvailableTransitions` response (also that of
/// `~/get_transition_graph`, which has this type).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetAvailableTransitionsResponse {
    /// The transitions.
    pub available_transitions: Vec<TransitionDescription>,
}
ros_message!(
    GetAvailableTransitionsResponse,
    "lifecycle_msgs",
    "GetAvailableTransitions_Response",
    "srv"
);

macro_rules! service {
    ($ty:ident, $name:literal, $req:ident, $resp:ident) => {
        #[doc = concat!("`lifecycle_msgs/srv/", $name, "`.")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $ty;

        impl RosService for $ty {
            const PACKAGE: &'static str = "lifecycle_msgs";
            const NAME: &'static str = $name;
            type Request = $req;
            type Response = $resp;
        }
    };
}

service!(GetState, "GetState", GetStateRequest, GetStateResponse);
service!(
    ChangeState,
    "ChangeState",
    ChangeStateRequest,
    ChangeStateResponse
);
service!(
    GetAvailableStates,
    "GetAvailableStates",
    GetAvailableStatesRequest,
    GetAvailableStatesResponse
);
service!(
    GetAvailableTransitions,
    "GetAvailableTransitions",
    GetAvailableTransitionsRequest,
    GetAvailableTransitionsResponse
);
