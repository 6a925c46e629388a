//! The managed-node state machine of REP-2002, as rcl_lifecycle's default one: plain Rust,
//! no DDS. The shell ([`super::run_slam_node`] with `managed: true`) serves it on
//! `~/change_state` & co., runs the node's callbacks and publishes each [`Step`] on
//! `~/transition_event`.
//!
//! ```text
//!                 configure            activate
//! unconfigured ──────────────▶ inactive ──────────▶ active
//!      ▲ ◀──────────────────── │  ▲ ◀────────────── │
//!      │        cleanup        │  │    deactivate   │
//!      └──── shutdown (from each primary state) ──▶ finalized
//! ```
//!
//! A primary transition enters its transition state (`configuring`, ...), runs the node's
//! callback and leaves by `transition_success` (to the goal) or `transition_failure` (back
//! where it started; shutdown: to `finalized` regardless). IDs and labels are those of
//! `lifecycle_msgs` and rcl_lifecycle, so `ros2 lifecycle` and rclcpp's client code
//! understand them.

use msgs::lifecycle_msgs::{State as StateMsg, Transition as TransitionMsg, TransitionDescription};

/// A state: the four primary ones and the transition states between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum State {
    /// Created, or cleaned up: no filter.
    Unconfigured = StateMsg::PRIMARY_STATE_UNCONFIGURED,
    /// Configured: the filter exists; inputs are dropped, nothing is published.
    Inactive = StateMsg::PRIMARY_STATE_INACTIVE,
    /// Processing inputs and publishing.
    Active = StateMsg::PRIMARY_STATE_ACTIVE,
    /// Shut down: the node ends.
    Finalized = StateMsg::PRIMARY_STATE_FINALIZED,
    /// Running configure.
    Configuring = StateMsg::TRANSITION_STATE_CONFIGURING,
    /// Running cleanup.
    CleaningUp = StateMsg::TRANSITION_STATE_CLEANINGUP,
    /// Running shutdown.
    ShuttingDown = StateMsg::TRANSITION_STATE_SHUTTINGDOWN,
    /// Running activate.
    Activating = StateMsg::TRANSITION_STATE_ACTIVATING,
    /// Running deactivate.
    Deactivating = StateMsg::TRANSITION_STATE_DEACTIVATING,
    /// Handling an error raised by a callback.
    ErrorProcessing = StateMsg::TRANSITION_STATE_ERRORPROCESSING,
}

impl State {
    /// Every state, in ID order (as `~/get_available_states` lists them).
    pub const ALL: [State; 10] = [
        State::Unconfigured,
        State::Inactive,
        State::Active,
        State::Finalized,
        State::Configuring,
        State::CleaningUp,
        State::ShuttingDown,
        State::Activating,
        State::Deactivating,
        State::ErrorProcessing,
    ];

    /// rcl_lifecycle's label.
    pub fn label(self) -> &'static str {
        match self {
            State::Unconfigured => "unconfigured",
            State::Inactive => "inactive",
            State::Active => "active",
            State::Finalized => "finalized",
            State::Configuring => "configuring",
            State::CleaningUp => "cleaningup",
            State::ShuttingDown => "shuttingdown",
            State::Activating => "activating",
            State::Deactivating => "deactivating",
            State::ErrorProcessing => "errorprocessing",
        }
    }

    /// The `lifecycle_msgs/msg/State` of it.
    pub fn to_msg(self) -> StateMsg {
        StateMsg::new(self as u8, self.label())
    }
}

/// A transition a client can ask for (`~/change_state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Transition {
    /// unconfigured → inactive: read and check the parameters, build the filter.
    Configure = TransitionMsg::TRANSITION_CONFIGURE,
    /// inactive → unconfigured: drop the filter.
    Cleanup = TransitionMsg::TRANSITION_CLEANUP,
    /// inactive → active: process inputs, publish.
    Activate = TransitionMsg::TRANSITION_ACTIVATE,
    /// active → inactive: stop processing and publishing.
    Deactivate = TransitionMsg::TRANSITION_DEACTIVATE,
    /// unconfigured → finalized.
    UnconfiguredShutdown = TransitionMsg::TRANSITION_UNCONFIGURED_SHUTDOWN,
    /// inactive → finalized.
    InactiveShutdown = TransitionMsg::TRANSITION_INACTIVE_SHUTDOWN,
    /// active → finalized.
    ActiveShutdown = TransitionMsg::TRANSITION_ACTIVE_SHUTDOWN,
}

impl Transition {
    const ALL: [Transition; 7] = [
        Transition::Configure,
        Transition::Cleanup,
        Transition::Activate,
        Transition::Deactivate,
        Transition::UnconfiguredShutdown,
        Transition::InactiveShutdown,
        Transition::ActiveShutdown,
    ];

    /// rcl_lifecycle's label (the three shutdowns share `shutdown`).
    pub fn label(self) -> &'static str {
        match self {
            Transition::Configure => "configure",
            Transition::Cleanup => "cleanup",
            Transition::Activate => "activate",
            Transition::Deactivate => "deactivate",
            Transition::UnconfiguredShutdown
            | Transition::InactiveShutdown
            | Transition::ActiveShutdown => "shutdown",
        }
    }

    /// The primary state it starts from.
    pub fn start(self) -> State {
        match self {
            Transition::Configure | Transition::UnconfiguredShutdown => State::Unconfigured,
            Transition::Cleanup | Transition::Activate | Transition::InactiveShutdown => {
                State::Inactive
            }
            Transition::Deactivate | Transition::ActiveShutdown => State::Active,
        }
    }

    /// The transition state its callback runs in.
    pub fn via(self) -> State {
        match self {
            Transition::Configure => State::Configuring,
            Transition::Cleanup => State::CleaningUp,
            Transition::Activate => State::Activating,
            Transition::Deactivate => State::Deactivating,
            Transition::UnconfiguredShutdown
            | Transition::InactiveShutdown
            | Transition::ActiveShutdown => State::ShuttingDown,
        }
    }

    /// The primary state it leads to when its callback succeeds.
    pub fn goal(self) -> State {
        match self {
            Transition::Configure | Transition::Deactivate => State::Inactive,
            Transition::Cleanup => State::Unconfigured,
            Transition::Activate => State::Active,
            Transition::UnconfiguredShutdown
            | Transition::InactiveShutdown
            | Transition::ActiveShutdown => State::Finalized,
        }
    }

    /// The callback-result transitions out of [`Transition::via`]: the `TRANSITION_ON_*`
    /// IDs are the primary ID's "decade" (configure 10, cleanup 20, ..., shutdown 50) plus
    /// 0 (success) or 1 (failure).
    fn on_result_id(self, success: bool) -> u8 {
        let decade = match self {
            Transition::Configure => TransitionMsg::TRANSITION_ON_CONFIGURE_SUCCESS,
            Transition::Cleanup => TransitionMsg::TRANSITION_ON_CLEANUP_SUCCESS,
            Transition::Activate => TransitionMsg::TRANSITION_ON_ACTIVATE_SUCCESS,
            Transition::Deactivate => TransitionMsg::TRANSITION_ON_DEACTIVATE_SUCCESS,
            Transition::UnconfiguredShutdown
            | Transition::InactiveShutdown
            | Transition::ActiveShutdown => TransitionMsg::TRANSITION_ON_SHUTDOWN_SUCCESS,
        };
        decade + u8::from(!success)
    }

    /// Where a failed callback leaves the node: back at the start, except that a shutdown
    /// is final either way (as in rcl_lifecycle).
    fn failure_goal(self) -> State {
        match self.goal() {
            State::Finalized => State::Finalized,
            _ => self.start(),
        }
    }
}

/// rcl_lifecycle's label of the step out of a transition state after a callback succeeded.
const SUCCESS_LABEL: &str = "transition_success";

/// One step of the machine: a row of `~/get_transition_graph`, and what
/// `~/transition_event` announces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Step {
    /// `lifecycle_msgs/msg/Transition` ID.
    pub id: u8,
    /// Its label: a primary transition's, or `transition_success` / `transition_failure`.
    pub label: &'static str,
    /// The state it leaves.
    pub start: State,
    /// The state it enters.
    pub goal: State,
}

impl Step {
    /// The `lifecycle_msgs/msg/TransitionDescription` of it.
    pub fn to_msg(&self) -> TransitionDescription {
        TransitionDescription {
            transition: TransitionMsg::new(self.id, self.label),
            start_state: self.start.to_msg(),
            goal_state: self.goal.to_msg(),
        }
    }

    /// Is this the step out of a transition state after its callback succeeded?
    pub fn succeeded(&self) -> bool {
        self.label == SUCCESS_LABEL
    }

    fn primary(t: Transition) -> Step {
        Step {
            id: t as u8,
            label: t.label(),
            start: t.start(),
            goal: t.via(),
        }
    }

    fn on_result(t: Transition, success: bool) -> Step {
        Step {
            id: t.on_result_id(success),
            label: if success {
                SUCCESS_LABEL
            } else {
                "transition_failure"
            },
            start: t.via(),
            goal: if success { t.goal() } else { t.failure_goal() },
        }
    }
}

/// Why a `~/change_state` request was not carried out.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refused {
    /// No transition has that ID or label.
    #[error("no transition with id {id} and label `{label}`")]
    Unknown {
        /// The requested ID.
        id: u8,
        /// The requested label.
        label: String,
    },
    /// The transition exists, but not from the current state.
    #[error("transition `{transition}` is not available in state `{state}`")]
    NotAvailable {
        /// Its label.
        transition: &'static str,
        /// The current state's label.
        state: &'static str,
    },
}

/// The machine: the current primary state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lifecycle {
    state: State,
}

impl Default for Lifecycle {
    fn default() -> Self {
        Lifecycle::new()
    }
}

impl Lifecycle {
    /// A node just created: `unconfigured`.
    pub fn new() -> Lifecycle {
        Lifecycle {
            state: State::Unconfigured,
        }
    }

    /// The current state (always a primary one between requests).
    pub fn state(&self) -> State {
        self.state
    }

    /// The transitions a client can ask for now, as rcl lists them.
    pub fn available(&self) -> Vec<Step> {
        Transition::ALL
            .iter()
            .filter(|t| t.start() == self.state)
            .map(|&t| Step::primary(t))
            .collect()
    }

    /// Every step of the machine, the callback results included.
    pub fn graph() -> Vec<Step> {
        Transition::ALL
            .iter()
            .flat_map(|&t| {
                [
                    Step::primary(t),
                    Step::on_result(t, true),
                    Step::on_result(t, false),
                ]
            })
            .fold(Vec::new(), |mut v, s| {
                // The three shutdowns share their callback-result steps.
                if !v.contains(&s) {
                    v.push(s);
                }
                v
            })
    }

    /// The transition a `~/change_state` request names, from the current state: by label
    /// when the ID is `TRANSITION_CREATE` (0) and a label is given, by ID otherwise (as
    /// rclcpp resolves it). `shutdown` picks the one from the current state.
    pub fn resolve(&self, id: u8, label: &str) -> Result<Transition, Refused> {
        let by_label = id == TransitionMsg::TRANSITION_CREATE && !label.is_empty();
        let matching: Vec<Transition> = Transition::ALL
            .iter()
            .copied()
            .filter(|&t| {
                if by_label {
                    t.label() == label
                } else {
                    t as u8 == id
                }
            })
            .collect();
        let Some(&first) = matching.first() else {
            return Err(Refused::Unknown {
                id,
                label: label.to_owned(),
            });
        };
        matching
            .iter()
            .copied()
            .find(|t| t.start() == self.state)
            .ok_or(Refused::NotAvailable {
                transition: first.label(),
                state: self.state.label(),
            })
    }

    /// Takes `transition` (which [`Lifecycle::resolve`] gave): enters its transition
    /// state, runs `callback` there and leaves to the goal (`true`) or by the failure
    /// path (`false`). Returns the two steps taken.
    pub fn take(
        &mut self,
        transition: Transition,
        callback: impl FnOnce(Transition) -> bool,
    ) -> Result<[Step; 2], Refused> {
        if transition.start() != self.state {
            return Err(Refused::NotAvailable {
                transition: transition.label(),
                state: self.state.label(),
            });
        }
        let enter = Step::primary(transition);
        let success = callback(transition);
        let leave = Step::on_result(transition, success);
        self.state = leave.goal;
        Ok([enter, leave])
    }
}

#[cfg(test)]
mod tests;
