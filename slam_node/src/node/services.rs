//! The node's services, all `std_srvs/srv/Trigger` (success and a message):
//!
//! | service | what |
//! |---|---|
//! | `~/reset` | an empty map at `initial_pose`; the next odometry restarts the estimate |
//! | `~/pause` | ignore detections (counted); odometry keeps the pose estimate going |
//! | `~/resume` | apply detections again |
//!
//! A request that cannot be carried out (pausing twice, resuming when not paused) gets
//! `success: false` and the reason; the node keeps running either way.

use std::pin::Pin;

use futures::{Stream, StreamExt};
use msgs::std_srvs::{Trigger, TriggerRequest, TriggerResponse};
use ros2_client::{Node, ReadResult, RmwRequestId};
use ros_runtime::pubsub::{self, ServerOf};
use ros_runtime::{RosArgs, Rosout, RuntimeError};

use super::core::Core;

/// Which service a request came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Service {
    Reset,
    Pause,
    Resume,
}

impl Service {
    const ALL: [Service; 3] = [Service::Reset, Service::Pause, Service::Resume];

    /// The unresolved name.
    fn name(self) -> &'static str {
        match self {
            Service::Reset => "~/reset",
            Service::Pause => "~/pause",
            Service::Resume => "~/resume",
        }
    }

    /// Carries the request out on `core`.
    pub(super) fn handle(self, core: &mut Core) -> TriggerResponse {
        TriggerResponse::from_result(match self {
            Service::Reset => core.reset(),
            Service::Pause => core.set_paused(true),
            Service::Resume => core.set_paused(false),
        })
    }
}

/// One incoming request, tagged with its service.
pub(super) type Request = (Service, ReadResult<(RmwRequestId, TriggerRequest)>);

/// The servers, in [`Service::ALL`] order, and their resolved names.
pub(super) struct Services {
    servers: Vec<ServerOf<Trigger>>,
    /// Resolved names.
    names: Vec<String>,
}

impl Services {
    /// Creates every server on `node`.
    pub(super) fn create(node: &mut Node, args: &RosArgs) -> Result<Services, RuntimeError> {
        let mut servers = Vec::new();
        let mut names = Vec::new();
        for s in Service::ALL {
            let (server, name) = pubsub::create_server::<Trigger>(node, args, s.name())?;
            servers.push(server);
            names.push(name);
        }
        Ok(Services { servers, names })
    }

    /// Every request to any of the services, as one stream.
    pub(super) fn requests(&self) -> impl Stream<Item = Request> + Send + '_ {
        let streams: Vec<Pin<Box<dyn Stream<Item = Request> + Send + '_>>> = Service::ALL
            .iter()
            .zip(&self.servers)
            .map(|(&s, server)| {
                Box::pin(server.receive_request_stream().map(move |r| (s, r)))
                    as Pin<Box<dyn Stream<Item = Request> + Send + '_>>
            })
            .collect();
        futures::stream::select_all(streams)
    }

    /// The resolved name of `service`.
    pub(super) fn name_of(&self, service: Service) -> &str {
        &self.names[Self::index(service)]
    }

    fn index(service: Service) -> usize {
        Service::ALL
            .iter()
            .position(|&s| s == service)
            .expect("every service has a server")
    }

    /// Carries out one request on `core` and answers it; logs what it did (a refusal as a
    /// warning).
    pub(super) fn serve(&self, (service, request): Request, core: &mut Core, rosout: &Rosout) {
        let name = self.name_of(service);
        let id = match request {
            Ok((id, _)) => id,
            Err(e) => {
                rosout.warn(&format!("{name}: an undecodable request: {e:?}"));
                return;
            }
        };
        let response = service.handle(core);
        let line = format!("{name}: {}", response.message);
        if response.success {
            rosout.info(&line);
        } else {
            rosout.warn(&line);
        }
        if let Err(e) = self.servers[Self::index(service)].send_response(id, response) {
            rosout.warn(&format!("{name}: sending the response failed: {e:?}"));
        }
    }
}
