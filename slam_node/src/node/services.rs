//! The node's services:
//!
//! | service | type | what |
//! |---|---|---|
//! | `~/reset` | `std_srvs/srv/Trigger` | an empty map at `initial_pose`; the next odometry restarts the estimate |
//! | `~/pause` | `std_srvs/srv/Trigger` | ignore detections (counted); odometry keeps the pose estimate going |
//! | `~/resume` | `std_srvs/srv/Trigger` | apply detections again |
//! | `~/set_pose` | `ekf_slam_msgs/srv/SetPose` | put the robot at a pose in `map_frame`, keeping the map (as `/initialpose` does) |
//! | `~/save_map` | `ekf_slam_msgs/srv/SaveMap` | write the map to a file ([`crate::map_file`]) |
//! | `~/load_map` | `ekf_slam_msgs/srv/LoadMap` | replace the map with a file's, keeping the robot's pose |
//!
//! A request that cannot be carried out (pausing twice, a pose in another frame) gets
//! `success: false` and the reason; the node keeps running either way.

use std::pin::Pin;

use futures::{Stream, StreamExt};
use ros2_client::{Node, ReadResult, RmwRequestId};

use msgs::ekf_slam_msgs::{
    LoadMap, LoadMapRequest, LoadMapResponse, SaveMap, SaveMapRequest, SaveMapResponse, SetPose,
    SetPoseRequest, SetPoseResponse,
};
use msgs::std_srvs::{Trigger, TriggerRequest, TriggerResponse};
use ros_runtime::pubsub::{self, ServerOf};
use ros_runtime::{RosArgs, Rosout, RuntimeError};

use super::core::Core;

/// The `std_srvs/srv/Trigger` services.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TriggerService {
    Reset,
    Pause,
    Resume,
}

impl TriggerService {
    const ALL: [TriggerService; 3] = [
        TriggerService::Reset,
        TriggerService::Pause,
        TriggerService::Resume,
    ];

    /// The unresolved name.
    fn name(self) -> &'static str {
        match self {
            TriggerService::Reset => "~/reset",
            TriggerService::Pause => "~/pause",
            TriggerService::Resume => "~/resume",
        }
    }

    fn index(self) -> usize {
        self as usize
    }

    /// Carries the request out on `core`.
    fn handle(self, core: &mut Core) -> Result<String, String> {
        match self {
            TriggerService::Reset => core.reset(),
            TriggerService::Pause => core.set_paused(true),
            TriggerService::Resume => core.set_paused(false),
        }
    }
}

/// One incoming request.
pub(super) enum Request {
    Trigger(TriggerService, ReadResult<(RmwRequestId, TriggerRequest)>),
    SetPose(Box<ReadResult<(RmwRequestId, SetPoseRequest)>>),
    SaveMap(ReadResult<(RmwRequestId, SaveMapRequest)>),
    LoadMap(ReadResult<(RmwRequestId, LoadMapRequest)>),
}

type RequestStream<'a> = Pin<Box<dyn Stream<Item = Request> + Send + 'a>>;

/// The servers and their resolved names.
pub(super) struct Services {
    /// In [`TriggerService::ALL`] order.
    triggers: Vec<(ServerOf<Trigger>, String)>,
    set_pose: (ServerOf<SetPose>, String),
    save_map: (ServerOf<SaveMap>, String),
    load_map: (ServerOf<LoadMap>, String),
}

impl Services {
    /// Creates every server on `node`.
    pub(super) fn create(node: &mut Node, args: &RosArgs) -> Result<Services, RuntimeError> {
        let triggers = TriggerService::ALL
            .iter()
            .map(|s| pubsub::create_server::<Trigger>(node, args, s.name()))
            .collect::<Result<Vec<_>, _>>()?;
        let set_pose = pubsub::create_server::<SetPose>(node, args, "~/set_pose")?;
        let save_map = pubsub::create_server::<SaveMap>(node, args, "~/save_map")?;
        let load_map = pubsub::create_server::<LoadMap>(node, args, "~/load_map")?;
        Ok(Services {
            triggers,
            set_pose,
            save_map,
            load_map,
        })
    }

    /// Every request to any of the services, as one stream.
    pub(super) fn requests(&self) -> impl Stream<Item = Request> + Send + '_ {
        let mut streams: Vec<RequestStream<'_>> = TriggerService::ALL
            .iter()
            .zip(&self.triggers)
            .map(|(&s, (server, _))| {
                Box::pin(
                    server
                        .receive_request_stream()
                        .map(move |r| Request::Trigger(s, r)),
                ) as RequestStream<'_>
            })
            .collect();
        streams.push(Box::pin(
            self.set_pose
                .0
                .receive_request_stream()
                .map(|r| Request::SetPose(Box::new(r))),
        ));
        streams.push(Box::pin(
            self.save_map
                .0
                .receive_request_stream()
                .map(Request::SaveMap),
        ));
        streams.push(Box::pin(
            self.load_map
                .0
                .receive_request_stream()
                .map(Request::LoadMap),
        ));
        futures::stream::select_all(streams)
    }

    /// Carries out one request on `core` and answers it; logs what it did (a refusal as a
    /// warning).
    pub(super) fn serve(&self, request: Request, core: &mut Core, rosout: &Rosout) {
        let sent = match request {
            Request::Trigger(service, r) => {
                let (server, name) = &self.triggers[service.index()];
                let Some(id) = request_id(r, name, rosout) else {
                    return;
                };
                let result = service.handle(core);
                log(name, &result, rosout);
                server
                    .send_response(id, TriggerResponse::from_result(result))
                    .map_err(|e| (name, e))
            }
            Request::SetPose(r) => {
                let (server, name) = &self.set_pose;
                let Some((id, req)) = (*r)
                    .map_err(|e| rosout.warn(&format!("{name}: an undecodable request: {e:?}")))
                    .ok()
                else {
                    return;
                };
                let result = core.set_pose(&req.pose);
                log(name, &result, rosout);
                let success = result.is_ok();
                let message = result.unwrap_or_else(|e| e);
                server
                    .send_response(id, SetPoseResponse { success, message })
                    .map_err(|e| (name, e))
            }
            Request::SaveMap(r) => {
                let (server, name) = &self.save_map;
                let Some((id, req)) = decoded(r, name, rosout) else {
                    return;
                };
                let result = core.save_map(&req.filename);
                log(name, &result, rosout);
                let success = result.is_ok();
                let message = result.unwrap_or_else(|e| e);
                server
                    .send_response(id, SaveMapResponse { success, message })
                    .map_err(|e| (name, e))
            }
            Request::LoadMap(r) => {
                let (server, name) = &self.load_map;
                let Some((id, req)) = decoded(r, name, rosout) else {
                    return;
                };
                let result = core.load_map(&req.filename);
                log(name, &result, rosout);
                let success = result.is_ok();
                let message = result.unwrap_or_else(|e| e);
                server
                    .send_response(id, LoadMapResponse { success, message })
                    .map_err(|e| (name, e))
            }
        };
        if let Err((name, e)) = sent {
            rosout.warn(&format!("{name}: sending the response failed: {e:?}"));
        }
    }
}

/// The request's ID, or a warning when it could not be decoded.
fn request_id<R>(
    r: ReadResult<(RmwRequestId, R)>,
    name: &str,
    rosout: &Rosout,
) -> Option<RmwRequestId> {
    match r {
        Ok((id, _)) => Some(id),
        Err(e) => {
            rosout.warn(&format!("{name}: an undecodable request: {e:?}"));
            None
        }
    }
}

/// The request, or a warning when it could not be decoded.
fn decoded<R>(
    r: ReadResult<(RmwRequestId, R)>,
    name: &str,
    rosout: &Rosout,
) -> Option<(RmwRequestId, R)> {
    r.map_err(|e| rosout.warn(&format!("{name}: an undecodable request: {e:?}")))
        .ok()
}

/// Logs a served request: done as info, refused as a warning.
pub(super) fn log(name: &str, result: &Result<String, String>, rosout: &Rosout) {
    match result {
        Ok(m) => rosout.info(&format!("{name}: {m}")),
        Err(m) => rosout.warn(&format!("{name}: {m}")),
    }
}
