//! Pausing and single-stepping the simulator: `~/pause`, `~/resume` and `~/step`
//! (`std_srvs/srv/Trigger`).
//!
//! A step publishes in two phases: the *prediction* (`/clock`, then `odom`) and, when the
//! step has a scan, the *observation* (`landmark_detections`); `/tf` and the ground truth
//! follow the observation as before. While paused, each `~/step` lets exactly one phase
//! out, so a user walks through the filter one prediction, then one observation, at a
//! time; its response says what was published. Simulated time stands still while paused,
//! and the wall-clock pacing (`speed`) resumes where it stopped.

use std::time::{Duration, Instant};

use ros2_client::RmwRequestId;

use msgs::std_srvs::{Trigger, TriggerResponse};
use ros_runtime::logging::Rosout;
use ros_runtime::pubsub::{self, ServerOf};
use ros_runtime::{RosArgs, RuntimeError};

/// The pause state (plain logic, no DDS).
#[derive(Debug, Default)]
pub(in crate::node) struct StepGate {
    paused_since: Option<Instant>,
    /// A `~/step` allowed one phase that has not gone out yet.
    released: bool,
    /// Time spent paused before the current pause.
    paused_before: Duration,
}

impl StepGate {
    /// A gate that runs, or one paused since `now` (parameter `start_paused`).
    pub(in crate::node) fn new(paused: bool, now: Instant) -> StepGate {
        StepGate {
            paused_since: paused.then_some(now),
            ..StepGate::default()
        }
    }

    /// Pauses before the next phase.
    pub(in crate::node) fn pause(&mut self, now: Instant) -> Result<String, String> {
        if self.paused_since.is_some() {
            return Err("already paused".into());
        }
        self.paused_since = Some(now);
        Ok(
            "paused before the next publication; ~/step publishes one phase, ~/resume goes on"
                .into(),
        )
    }

    /// Goes on at the configured pace.
    pub(in crate::node) fn resume(&mut self, now: Instant) -> Result<String, String> {
        let Some(since) = self.paused_since.take() else {
            return Err("not paused".into());
        };
        self.paused_before += now.saturating_duration_since(since);
        self.released = false;
        Ok("resumed".into())
    }

    /// Lets one phase out while paused.
    pub(in crate::node) fn step(&mut self) -> Result<(), String> {
        if self.paused_since.is_none() {
            return Err("not paused: ~/pause first".into());
        }
        if self.released {
            return Err("the previous step has not been published yet".into());
        }
        self.released = true;
        Ok(())
    }

    /// Whether the next phase may go out now; takes the step that allowed it.
    pub(in crate::node) fn admit(&mut self) -> bool {
        if self.paused_since.is_none() {
            return true;
        }
        std::mem::take(&mut self.released)
    }

    /// Total time spent paused up to `now`, which the wall-clock pacing skips.
    pub(in crate::node) fn paused_total(&self, now: Instant) -> Duration {
        self.paused_before
            + self
                .paused_since
                .map_or(Duration::ZERO, |s| now.saturating_duration_since(s))
    }
}

/// How often a paused simulator looks for service requests.
const PAUSED_POLL: Duration = Duration::from_millis(20);

/// The three servers and the gate they drive.
pub(in crate::node) struct StepServices {
    pause: (ServerOf<Trigger>, String),
    resume: (ServerOf<Trigger>, String),
    step: (ServerOf<Trigger>, String),
    pub(in crate::node) gate: StepGate,
}

impl StepServices {
    /// Creates `~/pause`, `~/resume` and `~/step` on `node`.
    pub(in crate::node) fn create(
        node: &mut ros2_client::Node,
        args: &RosArgs,
        start_paused: bool,
    ) -> Result<StepServices, RuntimeError> {
        let gate = StepGate::new(start_paused, Instant::now());
        Ok(StepServices {
            pause: pubsub::create_server::<Trigger>(node, args, "~/pause")?,
            resume: pubsub::create_server::<Trigger>(node, args, "~/resume")?,
            step: pubsub::create_server::<Trigger>(node, args, "~/step")?,
            gate,
        })
    }

    /// Waits until the next phase may go out, serving requests meanwhile (without waiting
    /// when not paused). Returns the `~/step` request that released it, to be answered by
    /// [`Self::published`] once the phase is out.
    pub(in crate::node) async fn before(&mut self, rosout: &Rosout) -> Option<RmwRequestId> {
        loop {
            let step = self.serve(rosout);
            if self.gate.admit() {
                return step;
            }
            tokio::time::sleep(PAUSED_POLL).await;
        }
    }

    /// Answers the `~/step` request `id` with what its phase published.
    pub(in crate::node) fn published(&self, id: RmwRequestId, what: String, rosout: &Rosout) {
        respond(&self.step, id, Ok(what), rosout);
    }

    /// Serves every waiting request; returns a `~/step` that released a phase.
    fn serve(&mut self, rosout: &Rosout) -> Option<RmwRequestId> {
        let now = Instant::now();
        for id in drain(&self.pause, rosout) {
            let r = self.gate.pause(now);
            respond(&self.pause, id, r, rosout);
        }
        for id in drain(&self.resume, rosout) {
            let r = self.gate.resume(now);
            respond(&self.resume, id, r, rosout);
        }
        // The gate refuses a second step while one is pending, so at most one is kept.
        let mut released = None;
        for id in drain(&self.step, rosout) {
            match self.gate.step() {
                Ok(()) => released = Some(id),
                Err(e) => respond(&self.step, id, Err(e), rosout),
            }
        }
        released
    }
}

/// The requests waiting on `server` (a decoding failure is logged and skipped).
fn drain(server: &(ServerOf<Trigger>, String), rosout: &Rosout) -> Vec<RmwRequestId> {
    let mut out = Vec::new();
    loop {
        match server.0.receive_request() {
            Ok(Some((id, _))) => out.push(id),
            Ok(None) => return out,
            Err(e) => {
                rosout.warn(&format!("{}: an undecodable request: {e:?}", server.1));
                return out;
            }
        }
    }
}

/// Answers and logs one request (a refusal as a warning).
fn respond(
    server: &(ServerOf<Trigger>, String),
    id: RmwRequestId,
    result: Result<String, String>,
    rosout: &Rosout,
) {
    match &result {
        Ok(m) => rosout.info(&format!("{}: {m}", server.1)),
        Err(m) => rosout.warn(&format!("{}: {m}", server.1)),
    }
    if let Err(e) = server
        .0
        .send_response(id, TriggerResponse::from_result(result))
    {
        rosout.warn(&format!("{}: sending the response failed: {e:?}", server.1));
    }
}

#[cfg(test)]
mod tests;
