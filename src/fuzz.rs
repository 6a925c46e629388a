//! `ekf-slam fuzz`: seeded fuzzing of slam_node's inputs without DDS.
//!
//! Every input type the node accepts ([`inputs::Kind`]: its subscriptions, its services'
//! requests, its parameter requests) goes, one at a time, through the node's own code
//! between a decoded message and the filter: [`slam_node::node::OfflineSlamNode`] runs the
//! live node's checks, conversions, stamp ordering and filter calls. Two modes:
//!
//! * **structured** ([`inputs`]): messages built field by field with hostile values
//!   ([`values`]: NaN, ±∞, subnormals, huge or negative covariances, empty and huge arrays,
//!   duplicate IDs, stamps far off or out of order, wrong frames);
//! * **bytes** ([`bytes`]): valid samples serialized to CDR and mutated, or random bytes,
//!   through the node's CDR decoder; what decodes goes on into the node.
//!
//! After each input: no panic (`catch_unwind`), no NaN or ∞ in the state or `P`, `P`
//! symmetric with non-negative variances, and no more pending detections than the
//! node's bound. Rejections are the node's own counts ([`DropReason`], the filter's
//! `RejectReason`, the services' refusals); the fuzzer adds no rule of its own. A failure
//! ends its session (a fresh node takes over), and the input's index is recorded: the
//! same `--seed` and `--inputs` replay it.
//!
//! [`DropReason`]: slam_node::node::diagnostics::DropReason

use std::collections::BTreeMap;

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

pub mod bytes;
pub mod drive;
pub mod inputs;
pub mod values;

use drive::{bump, Failure, Session};
use inputs::Kind;
use values::Values;

/// Inputs per session: a fresh node then takes over (its map stays small, so the run's
/// cost per input stays flat).
pub const SESSION_INPUTS: u64 = 256;

/// Hostility (probability of each field being hostile) of a session, in turn: clean
/// sessions build a map that the hostile ones then hit.
const HOSTILITY: [f64; 5] = [0.0, 0.01, 0.03, 0.1, 0.3];

/// Where the last caught panic happened (`file:line:column`).
static PANIC_AT: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

/// Which inputs to make.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Structured messages only.
    Structured,
    /// Mutated and random bytes only.
    Bytes,
    /// Each input either, at random.
    Both,
}

/// What the run counted.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Tally {
    /// Inputs made.
    pub inputs: u64,
    /// Byte-level inputs, and how many of them decoded, per kind: `[made, decoded]`.
    pub bytes: BTreeMap<String, [u64; 2]>,
    /// Inputs that reached the node (structured, or decoded), per kind.
    pub fed: BTreeMap<String, u64>,
    /// Rejections by reason: the node's drop reasons, `filter:<reason>` for the filter's,
    /// `<service>` for refused requests.
    pub rejected: BTreeMap<String, u64>,
    /// What the node took: its counters, and `<service>` for requests carried out.
    pub accepted: BTreeMap<String, u64>,
    /// Warnings of the node's that are not drops (e.g. `bad_transform`,
    /// `sensor_noise_fallback`, `time_jump`), by key.
    pub warnings: BTreeMap<String, u64>,
    /// Inputs that panicked.
    pub panics: u64,
    /// Inputs after which the state or `P` held NaN or ∞.
    pub nan: u64,
    /// Inputs after which `P` was not symmetric.
    pub asymmetric: u64,
    /// Inputs after which `P` had a negative variance.
    pub negative_variance: u64,
    /// Inputs after which more detections were pending than the bound.
    pub unbounded: u64,
    /// The first failures: `(input index, kind, mode, what)`.
    pub failures: Vec<(u64, String, String, String)>,
}

impl Tally {
    /// Counts a service's answer.
    pub fn service(&mut self, name: &str, r: Result<String, String>) {
        match r {
            Ok(_) => bump(&mut self.accepted, name, 1),
            Err(_) => bump(&mut self.rejected, name, 1),
        }
    }

    /// Rejections under `reason` (0 when none).
    pub fn rejected(&self, reason: &str) -> u64 {
        self.rejected.get(reason).copied().unwrap_or(0)
    }

    /// Byte-level inputs that decoded.
    pub fn decoded(&self) -> u64 {
        self.bytes.values().map(|[_, d]| d).sum()
    }

    /// Panics, non-finite states, bad covariances and unbounded queues together.
    pub fn failures_total(&self) -> u64 {
        self.panics + self.nan + self.asymmetric + self.negative_variance + self.unbounded
    }

    fn fail(&mut self, index: u64, kind: Kind, bytes: bool, failure: Failure, what: String) {
        match failure {
            Failure::Panic => self.panics += 1,
            Failure::NonFinite => self.nan += 1,
            Failure::Asymmetric => self.asymmetric += 1,
            Failure::NegativeVariance => self.negative_variance += 1,
            Failure::Unbounded => self.unbounded += 1,
        }
        if self.failures.len() < 20 {
            let mode = if bytes { "bytes" } else { "structured" };
            self.failures
                .push((index, kind.as_str().into(), mode.into(), what));
        }
    }
}

/// Runs `inputs` inputs from `seed`.
pub fn run(inputs: u64, seed: u64, mode: Mode) -> Tally {
    let profiles = drive::profiles();
    let mut v = Values {
        rng: StdRng::seed_from_u64(seed),
        hostility: 0.0,
    };
    let mut tally = Tally::default();
    // Panics are caught and counted; their default report would flood the output. The
    // hook keeps where the last one happened, for the failure's record.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        let at = info.location().map(|l| l.to_string()).unwrap_or_default();
        *PANIC_AT.lock().unwrap_or_else(|e| e.into_inner()) = at;
    }));
    let mut session_index = 0u64;
    let mut session = Session::new(&profiles[0]);
    let mut left = SESSION_INPUTS;
    // The session's last inputs, for the record of a failure that earlier inputs set up.
    let mut recent: std::collections::VecDeque<String> = Default::default();
    for index in 0..inputs {
        if left == 0 {
            session.count_into(&mut tally);
            session_index += 1;
            session = Session::new(&profiles[session_index as usize % profiles.len()]);
            v.hostility = HOSTILITY[(session_index / profiles.len() as u64) as usize % 5];
            left = SESSION_INPUTS;
        }
        left -= 1;
        tally.inputs += 1;
        let as_bytes = match mode {
            Mode::Structured => false,
            Mode::Bytes => true,
            Mode::Both => v.rng.random_bool(0.5),
        };
        let (kind, input) = if as_bytes {
            let kind = Kind::draw(&mut v);
            let sample = bytes::sample(&mut v, &mut session.episode, kind);
            let mutated = bytes::mutate(&mut v, sample);
            let entry = tally.bytes.entry(kind.as_str().into()).or_default();
            entry[0] += 1;
            let decoded = std::panic::catch_unwind(|| bytes::decode(kind, &mutated));
            match decoded {
                Ok(Ok(input)) => {
                    entry[1] += 1;
                    (kind, input)
                }
                Ok(Err(e)) => {
                    session.undecodable(kind, e.to_string());
                    continue;
                }
                Err(_) => {
                    let what = format!("decoding panicked on {mutated:02x?}");
                    tally.fail(index, kind, true, Failure::Panic, what);
                    continue;
                }
            }
        } else {
            inputs::generate(&mut v, &mut session.episode, None)
        };
        bump(&mut tally.fed, kind.as_str(), 1);
        if std::env::var_os("EKF_SLAM_FUZZ_HISTORY").is_some() {
            let mut d = format!("{input:?}");
            cut_at(&mut d, 400);
            recent.push_back(d);
            if recent.len() > 12 {
                recent.pop_front();
            }
        }
        let failure = match session.feed(&input, &mut tally) {
            Err(message) => {
                let at = PANIC_AT.lock().unwrap_or_else(|e| e.into_inner()).clone();
                Some((Failure::Panic, format!("{message} at {at}")))
            }
            Ok(()) => session
                .check()
                .map(|f| (f, format!("{f:?} ({})", session.describe_state()))),
        };
        if let Some(last) = recent.back_mut() {
            last.insert_str(0, &format!("[{}] ", session.describe_state()));
        }
        if let Some((failure, message)) = failure {
            let mut what = format!("{message} after {input:?}");
            cut_at(&mut what, 2000);
            for r in recent.drain(..) {
                what.push_str("\n    before: ");
                what.push_str(&r);
            }
            tally.fail(index, kind, as_bytes, failure, what);
            // The state is unusable from here on: a fresh node continues.
            session.count_into(&mut tally);
            session = Session::new(&profiles[session_index as usize % profiles.len()]);
            left = SESSION_INPUTS;
            recent.clear();
        }
    }
    session.count_into(&mut tally);
    std::panic::set_hook(hook);
    tally
}

/// Shortens `s` to at most `max` bytes at a character boundary (a hostile `frame_id` may
/// hold any character, and `String::truncate` panics inside one).
fn cut_at(s: &mut String, max: usize) {
    if s.len() > max {
        let end = (0..=max)
            .rev()
            .find(|&i| s.is_char_boundary(i))
            .unwrap_or(0);
        s.truncate(end);
    }
}
