//! One session: a fresh offline slam node (the live node's checks, conversions, stamp
//! ordering and filter, no DDS) fed inputs one at a time, each under `catch_unwind`, with
//! the filter's state checked after each.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use ros_runtime::params::services::ParamHandler;
use ros_runtime::{Params, RosArgs};
use slam_node::filter::EkfSlam;
use slam_node::node::diagnostics::DropReason;
use slam_node::node::params::runtime::RuntimeParams;
use slam_node::node::params::{self, SlamNodeSettings};
use slam_node::node::OfflineSlamNode;

use super::inputs::{Episode, Input, Kind};
use super::Tally;

/// Node configurations the sessions take in turn: each input path (range/bearing with
/// known and unknown IDs, bearing-only, twist and TF odometry) meets the hostile inputs.
/// Small message and queue limits make "too many" and "overflow" reachable cheaply.
const PROFILES: [&[(&str, &str)]; 5] = [
    &[],
    &[
        ("association", "nearest_neighbour"),
        ("odometry_source", "twist"),
        ("motion_model", "velocity"),
    ],
    &[("measurement", "bearing_only")],
    &[("association", "jcbb"), ("odometry_source", "tf")],
    &[
        ("use_tf_for_detections", "false"),
        ("time_jump_reset_s", "0.0"),
    ],
];

/// Settings and parameter set of every profile, resolved once.
pub fn profiles() -> Vec<(SlamNodeSettings, Params)> {
    PROFILES
        .iter()
        .map(|extra| {
            let mut embedded = vec![
                ("max_detections_per_message".to_owned(), 64.into()),
                ("max_pending_detections".to_owned(), 16.into()),
            ];
            for (k, v) in extra.iter() {
                let v: serde_yaml_ng::Value = serde_yaml_ng::from_str(v).expect("YAML scalar");
                embedded.push(((*k).to_owned(), v));
            }
            params::resolve_settings(&RosArgs::default(), "/slam_node", &embedded)
                .expect("the fuzz profiles are valid settings")
        })
        .collect()
}

/// What went wrong after an input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// The input panicked.
    Panic,
    /// NaN or ∞ in the state or its covariance.
    NonFinite,
    /// The covariance is not symmetric.
    Asymmetric,
    /// A variance (diagonal entry of `P`) below zero.
    NegativeVariance,
    /// More detection messages pending than `max_pending_detections`.
    Unbounded,
}

/// A node with its parameter set and the episode its inputs are made around.
pub struct Session {
    node: OfflineSlamNode,
    params: RuntimeParams,
    /// The episode (stamps, pose, clock).
    pub episode: Episode,
    max_pending: usize,
}

impl Session {
    /// A fresh node of `profile`.
    pub fn new(profile: &(SlamNodeSettings, Params)) -> Session {
        let (settings, params) = profile.clone();
        let max_pending = settings.node.max_pending_detections;
        Session {
            node: OfflineSlamNode::with_settings(settings.clone())
                .expect("the fuzz profiles are valid settings"),
            params: RuntimeParams::new(params, settings),
            episode: Episode::new(),
            max_pending,
        }
    }

    /// Feeds `input`; `Err` = it panicked (the message), and the session must end.
    pub fn feed(&mut self, input: &Input, tally: &mut Tally) -> Result<(), String> {
        catch_unwind(AssertUnwindSafe(|| self.feed_inner(input, tally))).map_err(|p| {
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_else(|| "a panic without a message".into())
        })
    }

    /// The undecodable sample of `kind` counted as the node counts one on a topic.
    pub fn undecodable(&mut self, kind: Kind, error: String) {
        if let Some(topic) = kind.topic() {
            self.node.on_undecodable(topic, error);
        }
    }

    fn feed_inner(&mut self, input: &Input, tally: &mut Tally) {
        let now_s = self.episode.now_s;
        let node = &mut self.node;
        match input {
            Input::Odometry(m) => node.on_odometry(m),
            Input::Detections(m) => node.on_detections(m, now_s),
            Input::Tf(m, is_static) => node.on_tf(m, *is_static),
            Input::InitialPose(m) => tally.service("initialpose", node.set_pose(m)),
            Input::SetPose(r) => tally.service("set_pose", node.set_pose(&r.pose)),
            Input::Trigger(k) => {
                let r = match *k {
                    Kind::Pause => node.set_paused(true),
                    Kind::Resume => node.set_paused(false),
                    _ => node.reset(),
                };
                tally.service(k.as_str(), r);
            }
            // As the parameter service serves them: each change on its own, or all
            // together; an accepted change retunes the node.
            Input::SetParameters(r) => {
                for p in &r.parameters {
                    let change = [(p.name.clone(), p.value.clone().into())];
                    let r = self.params.set(&change).map(|_| String::new());
                    tally.service("set_parameters", r);
                    self.retune(tally);
                }
            }
            Input::SetParametersAtomically(r) => {
                let changes: Vec<_> = r
                    .parameters
                    .iter()
                    .map(|p| (p.name.clone(), p.value.clone().into()))
                    .collect();
                let r = self.params.set(&changes).map(|_| String::new());
                tally.service("set_parameters_atomically", r);
                self.retune(tally);
            }
            Input::DecodeOnly(_) => {}
            Input::Tick => node.on_tick(now_s),
        }
        for (key, _) in self.node.take_keyed_warnings() {
            if !DropReason::ALL.iter().any(|r| r.as_str() == key) {
                *tally.warnings.entry(key.to_owned()).or_default() += 1;
            }
        }
    }

    fn retune(&mut self, tally: &mut Tally) {
        if let Some(s) = self.params.take_changed() {
            let r = self.node.retune(s).map(|_| String::new());
            tally.service("retune", r.map_err(|e| e.to_string()));
        }
    }

    /// The invariants after an input.
    pub fn check(&self) -> Option<Failure> {
        if self.node.pending_detections() > self.max_pending {
            return Some(Failure::Unbounded);
        }
        state_problem(self.node.filter())
    }

    /// Where the state went wrong: its size and the first non-finite entries.
    pub fn describe_state(&self) -> String {
        let f = self.node.filter();
        let mean = f.mean();
        let bad_mean: Vec<usize> = (0..mean.len()).filter(|&i| !mean[i].is_finite()).collect();
        let p = f.covariance_matrix();
        let bad_p: Vec<(usize, usize)> = (0..p.nrows())
            .flat_map(|i| (0..p.ncols()).map(move |j| (i, j)))
            .filter(|&(i, j)| !p[(i, j)].is_finite())
            .take(6)
            .collect();
        let n = p.nrows();
        let min_var = (0..n)
            .map(|i| (p[(i, i)], i))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        let asym = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| ((p[(i, j)] - p[(j, i)]).abs(), i, j))
            .fold((0.0, 0, 0), |a, b| if b.0 > a.0 { b } else { a });
        format!(
            "n {n}, mean[..3] {:?}, non-finite mean at {bad_mean:?}, in P at {bad_p:?}, \
             smallest variance {min_var:?}, largest asymmetry {asym:?}",
            &mean[..3]
        )
    }

    /// Adds what the node counted to `tally` (at the session's end).
    pub fn count_into(&self, tally: &mut Tally) {
        let c = self.node.counters();
        for (reason, n) in &c.dropped {
            *tally
                .rejected
                .entry(reason.as_str().to_owned())
                .or_default() += n;
        }
        for (reason, n) in self.node.rejected_by_filter() {
            *tally
                .rejected
                .entry(format!("filter:{reason}"))
                .or_default() += n;
        }
        for (key, n) in [
            ("odometry_accepted", c.odometry_accepted),
            ("detection_messages_applied", c.detection_messages_applied),
            ("detections_applied", c.detections_applied),
            ("applied_late", c.applied_late),
            ("applied_without_odometry", c.applied_without_odometry),
            ("predictions", c.predictions),
            ("time_jump_resets", c.time_jump_resets),
            ("ignored_while_paused", c.ignored_while_paused),
        ] {
            *tally.accepted.entry(key.to_owned()).or_default() += n;
        }
    }
}

/// NaN or ∞ in the mean or the covariance, an asymmetric covariance or a negative
/// variance (checked in that order: a symmetric `P` is checked for its diagonal first).
pub fn state_problem(filter: &EkfSlam) -> Option<Failure> {
    if !filter.mean().iter().all(|v| v.is_finite()) {
        return Some(Failure::NonFinite);
    }
    let p = filter.covariance_matrix();
    if !p.iter().all(|v| v.is_finite()) {
        return Some(Failure::NonFinite);
    }
    let n = p.nrows();
    for i in 0..n {
        if p[(i, i)] < 0.0 {
            return Some(Failure::NegativeVariance);
        }
        for j in 0..i {
            let (a, b) = (p[(i, j)], p[(j, i)]);
            if (a - b).abs() > 1e-9 * (1.0 + a.abs().max(b.abs())) {
                return Some(Failure::Asymmetric);
            }
        }
    }
    None
}

/// Adds `n` under `key`.
pub fn bump(map: &mut BTreeMap<String, u64>, key: &str, n: u64) {
    *map.entry(key.to_owned()).or_default() += n;
}
