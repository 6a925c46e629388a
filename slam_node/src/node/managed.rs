//! The services and topic of a managed node (`managed: true`), as rclcpp's
//! `LifecycleNode` offers them:
//!
//! | name | type | what |
//! |---|---|---|
//! | `~/get_state` | `lifecycle_msgs/srv/GetState` | the current state |
//! | `~/change_state` | `lifecycle_msgs/srv/ChangeState` | take a transition (by ID, or by label with ID 0); `success: false` when it is not available or its callback failed |
//! | `~/get_available_states` | `lifecycle_msgs/srv/GetAvailableStates` | every state |
//! | `~/get_available_transitions` | `lifecycle_msgs/srv/GetAvailableTransitions` | the transitions from the current state |
//! | `~/get_transition_graph` | `lifecycle_msgs/srv/GetAvailableTransitions` | every transition |
//! | `~/transition_event` (topic) | `lifecycle_msgs/msg/TransitionEvent` | each step taken: into the transition state, then out of it |
//!
//! The state machine is [`super::lifecycle`]; what each transition does to the node is the
//! callback the shell passes to [`ManagedServices::serve`].

use std::pin::Pin;

use futures::{Stream, StreamExt};
use ros2_client::{Node, Publisher, ReadResult, RmwRequestId};

use msgs::lifecycle_msgs::{
    ChangeState, ChangeStateRequest, ChangeStateResponse, GetAvailableStates,
    GetAvailableStatesResponse, GetAvailableTransitions, GetAvailableTransitionsResponse, GetState,
    GetStateResponse, TransitionEvent,
};
use ros_runtime::pubsub::{self, ServerOf};
use ros_runtime::{qos, RosArgs, RuntimeError};

use super::lifecycle::{Lifecycle, State, Step, Transition};

/// One incoming request; the argument-less ones carry the request ID only.
pub(super) enum ManagedRequest {
    GetState(Option<RmwRequestId>),
    ChangeState(Option<(RmwRequestId, ChangeStateRequest)>),
    GetAvailableStates(Option<RmwRequestId>),
    GetAvailableTransitions(Option<RmwRequestId>),
    GetTransitionGraph(Option<RmwRequestId>),
}

type RequestStream<'a> = Pin<Box<dyn Stream<Item = ManagedRequest> + Send + 'a>>;

/// The servers and the `~/transition_event` publisher.
pub(super) struct ManagedServices {
    get_state: ServerOf<GetState>,
    change_state: (ServerOf<ChangeState>, String),
    get_available_states: ServerOf<GetAvailableStates>,
    get_available_transitions: ServerOf<GetAvailableTransitions>,
    get_transition_graph: ServerOf<GetAvailableTransitions>,
    transition_event: (Publisher<TransitionEvent>, String),
}

fn id_only<R>(r: ReadResult<(RmwRequestId, R)>) -> Option<RmwRequestId> {
    r.ok().map(|(id, _)| id)
}

impl ManagedServices {
    /// Creates every server and the publisher on `node`.
    pub(super) fn create(node: &mut Node, args: &RosArgs) -> Result<Self, RuntimeError> {
        Ok(ManagedServices {
            get_state: pubsub::create_server::<GetState>(node, args, "~/get_state")?.0,
            change_state: pubsub::create_server::<ChangeState>(node, args, "~/change_state")?,
            get_available_states: pubsub::create_server::<GetAvailableStates>(
                node,
                args,
                "~/get_available_states",
            )?
            .0,
            get_available_transitions: pubsub::create_server::<GetAvailableTransitions>(
                node,
                args,
                "~/get_available_transitions",
            )?
            .0,
            get_transition_graph: pubsub::create_server::<GetAvailableTransitions>(
                node,
                args,
                "~/get_transition_graph",
            )?
            .0,
            // rcl_lifecycle's publisher profile: rcl's default (reliable, volatile, 10).
            transition_event: pubsub::create_publisher::<TransitionEvent>(
                node,
                args,
                "~/transition_event",
                &qos::default_qos(),
            )?,
        })
    }

    /// Every request to any of the services, as one stream.
    pub(super) fn requests(&self) -> impl Stream<Item = ManagedRequest> + Send + '_ {
        let streams: Vec<RequestStream<'_>> = vec![
            Box::pin(
                self.get_state
                    .receive_request_stream()
                    .map(|r| ManagedRequest::GetState(id_only(r))),
            ),
            Box::pin(
                self.change_state
                    .0
                    .receive_request_stream()
                    .map(|r| ManagedRequest::ChangeState(r.ok())),
            ),
            Box::pin(
                self.get_available_states
                    .receive_request_stream()
                    .map(|r| ManagedRequest::GetAvailableStates(id_only(r))),
            ),
            Box::pin(
                self.get_available_transitions
                    .receive_request_stream()
                    .map(|r| ManagedRequest::GetAvailableTransitions(id_only(r))),
            ),
            Box::pin(
                self.get_transition_graph
                    .receive_request_stream()
                    .map(|r| ManagedRequest::GetTransitionGraph(id_only(r))),
            ),
        ];
        futures::stream::select_all(streams)
    }

    /// Answers one request. A `~/change_state` runs `callback` for the transition (its
    /// result is the callback's success) and publishes the steps taken, stamped `now_ns`.
    /// Returns what to log: `Ok` as info, `Err` as a warning.
    pub(super) fn serve(
        &self,
        request: ManagedRequest,
        machine: &mut Lifecycle,
        now_ns: u64,
        callback: impl FnOnce(Transition) -> bool,
    ) -> Vec<Result<String, String>> {
        let mut log = Vec::new();
        let descriptions = |steps: Vec<Step>| GetAvailableTransitionsResponse {
            available_transitions: steps.iter().map(Step::to_msg).collect(),
        };
        let sent = match request {
            ManagedRequest::GetState(Some(id)) => self.get_state.send_response(
                id,
                GetStateResponse {
                    current_state: machine.state().to_msg(),
                },
            ),
            ManagedRequest::GetAvailableStates(Some(id)) => {
                self.get_available_states.send_response(
                    id,
                    GetAvailableStatesResponse {
                        available_states: State::ALL.iter().map(|s| s.to_msg()).collect(),
                    },
                )
            }
            ManagedRequest::GetAvailableTransitions(Some(id)) => self
                .get_available_transitions
                .send_response(id, descriptions(machine.available())),
            ManagedRequest::GetTransitionGraph(Some(id)) => self
                .get_transition_graph
                .send_response(id, descriptions(Lifecycle::graph())),
            ManagedRequest::ChangeState(Some((id, req))) => {
                let success = self.change(machine, &req, &mut log, now_ns, callback);
                self.change_state
                    .0
                    .send_response(id, ChangeStateResponse { success })
            }
            _ => {
                log.push(Err(
                    "a lifecycle service request could not be decoded".into()
                ));
                return log;
            }
        };
        if let Err(e) = sent {
            log.push(Err(format!(
                "a lifecycle service: sending the response failed: {e:?}"
            )));
        }
        log
    }

    fn change(
        &self,
        machine: &mut Lifecycle,
        req: &ChangeStateRequest,
        log: &mut Vec<Result<String, String>>,
        now_ns: u64,
        callback: impl FnOnce(Transition) -> bool,
    ) -> bool {
        let name = &self.change_state.1;
        let t = &req.transition;
        let steps = match machine
            .resolve(t.id, &t.label)
            .and_then(|tr| machine.take(tr, callback))
        {
            Ok(steps) => steps,
            Err(e) => {
                log.push(Err(format!("{name}: refused: {e}")));
                return false;
            }
        };
        let [enter, leave] = &steps;
        let success = leave.succeeded();
        let line = format!(
            "{name}: {} ({} → {} → {})",
            enter.label,
            enter.start.label(),
            enter.goal.label(),
            leave.goal.label()
        );
        log.push(match success {
            true => Ok(line),
            false => Err(format!("{line}: the transition failed")),
        });
        for s in &steps {
            let d = s.to_msg();
            let event = TransitionEvent {
                timestamp: now_ns,
                transition: d.transition,
                start_state: d.start_state,
                goal_state: d.goal_state,
            };
            if let Err(e) = self.transition_event.0.publish(event) {
                log.push(Err(format!(
                    "publishing on {} failed: {e}",
                    self.transition_event.1
                )));
            }
        }
        success
    }
}
