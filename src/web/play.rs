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

use super::frame::Controls;

/// The largest seed a page may ask for: the simulator node's `seed` parameter is a ROS 2
/// integer (signed 64 bits).
pub const MAX_SEED: u64 = i64::MAX as u64;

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
    /// Start the run again from its beginning with this simulator seed (the demo only).
    /// Read by [`parse_seed`], not by serde: the page sends the seed as text, since a
    /// JavaScript number cannot hold every 64-bit integer.
    #[serde(skip)]
    Restart {
        /// The new seed, `0..=MAX_SEED`.
        seed: u64,
    },
}

/// Reads a seed a page typed (a JSON string of decimal digits, or a JSON integer); the
/// error is the message the page shows.
pub fn parse_seed(value: Option<&serde_json::Value>) -> Result<u64, String> {
    let range = format!("a seed is a whole number from 0 to {MAX_SEED}");
    let text = match value {
        None | Some(serde_json::Value::Null) => return Err(format!("no seed given: {range}")),
        Some(serde_json::Value::String(s)) => s.trim().to_owned(),
        Some(serde_json::Value::Number(n)) => n.to_string(),
        Some(other) => return Err(format!("seed {other} is not a number: {range}")),
    };
    if text.is_empty() {
        return Err(format!("enter a seed: {range}"));
    }
    if !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!("seed {text:?} is not a whole number: {range}"));
    }
    match text.parse::<u64>() {
        Ok(seed) if seed <= MAX_SEED => Ok(seed),
        _ => Err(format!("seed {text} is out of range: {range}")),
    }
}

impl Command {
    /// Parses a page's JSON text; the error says what is accepted.
    pub fn parse(text: &str) -> Result<Command, String> {
        let unknown = |e: &dyn std::fmt::Display| {
            format!(
                "unknown command {text:?} ({e}); expected {{\"cmd\": \"pause\" | \"resume\" | \
                 \"step\"}}, {{\"cmd\": \"play\", \"speed\": S}} or {{\"cmd\": \"restart\", \
                 \"seed\": \"N\"}}"
            )
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| unknown(&e))?;
        if value.get("cmd").and_then(|c| c.as_str()) == Some("restart") {
            return parse_seed(value.get("seed")).map(|seed| Command::Restart { seed });
        }
        let c: Command = serde_json::from_value(value).map_err(|e| unknown(&e))?;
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

/// A simulator service the view calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Service {
    /// `~/pause`.
    Pause,
    /// `~/resume`.
    Resume,
    /// `~/step`.
    Step,
}

/// The view's side of the simulator's gate: what the pages asked for, what is being
/// called, what the simulator answered. Plain state; the bridge makes the calls it asks
/// for, one at a time.
#[derive(Debug, Clone, Default)]
pub struct GateClient {
    /// What the page shows.
    pub controls: Controls,
    player: Option<Player>,
    /// The view's play waits for this pause to be answered.
    play_after_pause: Option<f64>,
    in_flight: Option<Service>,
    /// A command that came while a call was in flight (the latest wins).
    pending: Option<Command>,
}

impl GateClient {
    /// A client; `paused` when the simulator's state is known at the start.
    pub fn new(paused: Option<bool>) -> GateClient {
        GateClient {
            controls: Controls {
                paused,
                ..Controls::default()
            },
            ..GateClient::default()
        }
    }

    /// The simulator's services were found.
    pub fn attached(&mut self, sim: &str) {
        self.controls.available = true;
        if self.controls.status.is_empty() {
            self.controls.status = format!("attached to {sim}");
        }
    }

    /// A page's command; returns the call to make now, if any.
    pub fn command(&mut self, cmd: Command) -> Option<Service> {
        if !self.controls.available {
            self.controls.status =
                "no simulator found: the controls do nothing while attached to a live robot".into();
            return None;
        }
        // Stopping the view's own play needs no call, even while one is in flight.
        if cmd == Command::Pause && self.player.take().is_some() {
            self.play_after_pause = None;
            if self.controls.paused == Some(true) {
                self.controls.status = "paused".into();
                self.sync();
                return None;
            }
        }
        if self.in_flight.is_some() {
            self.pending = Some(cmd);
            self.sync();
            return None;
        }
        let call = match cmd {
            Command::Play { speed } => {
                self.player = None;
                if self.controls.paused == Some(true) {
                    self.player = Some(Player::new(speed));
                    None
                } else {
                    self.play_after_pause = Some(speed);
                    Some(Service::Pause)
                }
            }
            Command::Step => {
                self.player = None;
                Some(Service::Step)
            }
            Command::Pause => Some(Service::Pause),
            Command::Resume => {
                self.player = None;
                Some(Service::Resume)
            }
            // Not the gate's business: see [`GateClient::restart`].
            Command::Restart { seed } => {
                self.restart(seed, false);
                None
            }
        };
        self.in_flight = call;
        self.sync();
        call
    }

    /// A page asked for a new run with `seed`; `can_restart` when the program that serves
    /// the view runs the simulator itself (the demo) and can start it again. Returns
    /// whether to pass the request on. The view's play stops either way: the new run
    /// starts paused.
    pub fn restart(&mut self, seed: u64, can_restart: bool) -> bool {
        if !self.controls.available || !can_restart {
            self.controls.status =
                "the seed is fixed here: only `ekf-slam demo --web`, which runs \
                 the simulator itself, can restart it with another seed"
                    .into();
            return false;
        }
        self.player = None;
        self.play_after_pause = None;
        self.pending = None;
        self.controls.status = format!("restarting the run with seed {seed}…");
        self.sync();
        true
    }

    /// The view's play wants a step now (`now` ≥ its due time); returns it once.
    pub fn play_step(&mut self, now: Instant) -> Option<Service> {
        let p = self.player.as_ref()?;
        if self.in_flight.is_some() || p.next_due().is_some_and(|d| d > now) {
            return None;
        }
        self.in_flight = Some(Service::Step);
        Some(Service::Step)
    }

    /// When the view's play wants its next step (`None`: not playing, or waiting for an
    /// answer).
    pub fn play_due(&self) -> Option<Instant> {
        if self.in_flight.is_some() {
            return None;
        }
        self.player.as_ref().and_then(Player::next_due)
    }

    /// Whether the view's play could step at once.
    pub fn play_ready(&self, now: Instant) -> bool {
        self.in_flight.is_none()
            && self
                .player
                .as_ref()
                .is_some_and(|p| p.next_due().is_none_or(|d| d <= now))
    }

    /// The answer to the call in flight (`Err`: none came, or the call failed); `dt_s`
    /// paces the play. Returns a call that a waiting command now needs.
    pub fn answered(
        &mut self,
        result: Result<(bool, String), String>,
        dt_s: f64,
        now: Instant,
    ) -> Option<Service> {
        let which = self.in_flight.take()?;
        match result {
            Err(e) => {
                self.player = None;
                self.play_after_pause = None;
                self.controls.status = e;
            }
            Ok((success, message)) => {
                match which {
                    Service::Pause => {
                        // "already paused" is a refusal that still tells the state.
                        if success || message.contains("already paused") {
                            self.controls.paused = Some(true);
                            if let Some(speed) = self.play_after_pause.take() {
                                self.player = Some(Player::new(speed));
                            }
                        }
                    }
                    Service::Resume => {
                        if success || message.contains("not paused") {
                            self.controls.paused = Some(false);
                        }
                    }
                    Service::Step => {
                        if success {
                            self.controls.paused = Some(true);
                            if let (Some(p), Some((phase, t))) =
                                (self.player.as_mut(), parse_step_response(&message))
                            {
                                p.published(phase, t, dt_s, now);
                            }
                        } else {
                            if message.contains("not paused") {
                                self.controls.paused = Some(false);
                            }
                            self.player = None;
                        }
                    }
                }
                self.controls.status = message;
            }
        }
        let next = self.pending.take().and_then(|c| self.command(c));
        self.sync();
        next
    }

    fn sync(&mut self) {
        self.controls.playing = self.player.as_ref().map(|p| p.speed);
    }
}

#[cfg(test)]
mod tests;
