//! The page's controls as plain logic (no DDS): the commands a page sends, and the pacing
//! of "play" at a chosen speed through the simulator's `~/step`.
//!
//! The simulator's own pace is fixed when it starts, and its gate only knows pause,
//! resume and one phase at a time. So the view plays at the page's speed by keeping the
//! simulator paused and stepping it itself: after a phase at model time `t` it waits until
//! the wall clock has caught up with `t` at that speed (half a step later for a prediction,
//! so that a scan's correction is seen apart from its prediction).

use std::time::{Duration, Instant};

use serde::Deserialize;

/// A page's request.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "cmd", rename_all = "snake_case")]
pub enum Command {
    /// Pause (the view's play, or the simulator's own run).
    Pause,
    /// Let the simulator run at its own pace (`~/resume`).
    Resume,
    /// One phase: a prediction or a scan (`~/step`).
    Step,
    /// Step at `speed` simulated seconds per second.
    Play {
        /// Simulated seconds per wall-clock second.
        speed: f64,
    },
}

impl Command {
    /// Parses a page's JSON text; the error says what is accepted.
    pub fn parse(text: &str) -> Result<Command, String> {
        let c: Command = serde_json::from_str(text).map_err(|e| {
            format!(
                "unknown command {text:?} ({e}); expected {{\"cmd\": \"pause\" | \"resume\" | \
                 \"step\"}} or {{\"cmd\": \"play\", \"speed\": S}}"
            )
        })?;
        if let Command::Play { speed } = c {
            if !(speed.is_finite() && speed > 0.0 && speed <= 1000.0) {
                return Err(format!("play speed must be in (0, 1000], got {speed}"));
            }
        }
        Ok(c)
    }
}

/// The phase a `~/step` published, from its response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// `/clock` and `odom` of a step.
    Prediction,
    /// The step's `landmark_detections`.
    Observation,
}

/// Reads the simulator's `~/step` answer ("published the prediction: odom at t = 3.25 s").
pub fn parse_step_response(message: &str) -> Option<(Phase, f64)> {
    let phase = if message.starts_with("published the prediction") {
        Phase::Prediction
    } else if message.starts_with("published the observation") {
        Phase::Observation
    } else {
        return None;
    };
    let rest = &message[message.rfind("at t = ")? + "at t = ".len()..];
    let t: f64 = rest.trim_end_matches(" s").trim().parse().ok()?;
    Some((phase, t))
}

/// Pacing of the view's play.
#[derive(Debug, Clone, PartialEq)]
pub struct Player {
    /// Simulated seconds per wall second.
    pub speed: f64,
    origin: Option<(Instant, f64)>,
    next_due: Option<Instant>,
}

impl Player {
    /// Play at `speed` from the next phase on.
    pub fn new(speed: f64) -> Player {
        Player {
            speed,
            origin: None,
            next_due: None,
        }
    }

    /// When the next `~/step` may be sent (`None`: at once).
    pub fn next_due(&self) -> Option<Instant> {
        self.next_due
    }

    /// A phase went out at `now`; `dt_s` is the step length.
    pub fn published(&mut self, phase: Phase, t: f64, dt_s: f64, now: Instant) {
        let (wall0, t0) = *self.origin.get_or_insert((now, t));
        let lead = match phase {
            Phase::Prediction => 0.5 * dt_s,
            Phase::Observation => dt_s,
        };
        let target = (t + lead - t0) / self.speed;
        self.next_due = Some(wall0 + Duration::from_secs_f64(target.max(0.0)));
    }
}

#[cfg(test)]
mod tests;
