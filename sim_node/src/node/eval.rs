//! The evaluator node: scores an estimator's `slam/state` against the truth, step by step.
//!
//! The truth never travels over DDS: the node regenerates the run from the scenario and the
//! seed (the simulator is bit-for-bit reproducible), and maps every estimate to its step by
//! its stamp (`t_k = k·dt_ns`, [`StepClock::step_of`]).
//!
//! # When is a step's estimate final?
//!
//! The slam node publishes a state after each input it applies, all stamped with the input's
//! stamp: on a step with a scan, first the predicted state (after `odom`) and then the
//! corrected one (after `landmark_detections`), both at `t_k`. [`StepAssembler`] keeps the
//! latest state of each stamp and finalizes step `k` when either
//!
//! * it has received as many states at `t_k` as the step has inputs (`states_per_odometry`
//!   + `states_per_scan` if the sensor fired; see [`Expectation`]), or
//! * a state with a later stamp arrived (the estimator applies its inputs in stamp order),
//!   or the run ended ([`StepAssembler::finish`]).
//!
//! # What is scored
//!
//! Exactly what the offline runner scores ([`crate::evaluator::Evaluator`]): the pose and its
//! 3×3 covariance and the map with its 2×2 marginals, all read from the `SlamState` (the same
//! `f64`s the filter holds), in state order. The association records the evaluator needs are
//! inferred from the detections (the node has them: it regenerated the scans) and from the
//! map before and after the scan:
//!
//! * known IDs: a detection whose ID is already mapped was fused into it (or, for the
//!   odometry-only baseline, ignored), a detection whose ID appears in the map with this scan
//!   initialized it; a missing or duplicated ID was rejected. This is what the filter does,
//!   so the rows equal the offline ones.
//! * unknown IDs: each landmark that appears with a scan is attributed to the detection whose
//!   inverse observation from the corrected pose lies closest to it (map-to-truth matching by
//!   initialization). Which landmark a re-observation was fused into is not in `SlamState`,
//!   so fused associations are not scored: wrong associations are not counted over DDS in
//!   this mode (the offline runner counts them).
//!
//! The filter's NIS is not in `SlamState` either, so the rows have `nis: None`.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::future::Future;
use std::time::Duration;

use futures::StreamExt;
use msgs::ekf_slam_msgs::{EvaluationState, SlamState};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::runtime::logging::{RateLimitedLog, Rosout};
use msgs::runtime::{pubsub, qos, shutdown, LogLevel, NodeIdentity, RosArgs, RuntimeError};
use msgs::std_msgs::Header;
use ros2_client::{Context, NodeOptions};
use tokio::sync::watch;

use super::convert::StepClock;
use super::scenario::NodeScenario;
use crate::evaluator::{
    AssociationRecord, EstimateSnapshot, Evaluator, LandmarkEstimate, LandmarkMatching,
    PoseEstimate, ScanAssociations, StepRow, Summary,
};
use crate::simulator::{SimStep, Simulator};
use crate::world::TrueLandmark;

/// How many states the estimator publishes per input (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Expectation {
    /// States published after an odometry message (0 = unknown: rely on later stamps).
    pub states_per_odometry: u32,
    /// States published after a detections message (0 = unknown).
    pub states_per_scan: u32,
}

impl Default for Expectation {
    fn default() -> Self {
        Expectation {
            states_per_odometry: 1,
            states_per_scan: 1,
        }
    }
}

impl Expectation {
    fn expected(&self, has_scan: bool) -> Option<u32> {
        if self.states_per_odometry == 0 || (has_scan && self.states_per_scan == 0) {
            return None;
        }
        Some(self.states_per_odometry + if has_scan { self.states_per_scan } else { 0 })
    }
}

/// The estimate of one step, read from a `SlamState`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateEstimate {
    /// Pose and covariance.
    pub pose: PoseEstimate,
    /// Map in state order.
    pub landmarks: Vec<LandmarkEstimate>,
}

/// Reads pose, pose covariance and map (with 2×2 marginals) from a `SlamState`; `None` if
/// the message is inconsistent.
pub fn estimate_from_state(s: &SlamState) -> Option<StateEstimate> {
    s.validate().ok()?;
    let pose = s.robot_pose()?;
    let covariance = s.robot_covariance()?;
    let mut landmarks = Vec::with_capacity(s.landmark_ids.len());
    for (l, &id) in s.landmark_ids.iter().enumerate() {
        let [x_m, y_m] = s.landmark_position(l)?;
        landmarks.push(LandmarkEstimate {
            map_id: u32::try_from(id).ok()?,
            x_m,
            y_m,
            covariance: s.landmark_covariance(l)?,
        });
    }
    Some(StateEstimate {
        pose: PoseEstimate { pose, covariance },
        landmarks,
    })
}

/// One finalized step.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatedStep {
    /// Step number (1-based).
    pub k: u64,
    /// True pose.
    pub true_pose: [f64; 3],
    /// Estimated pose.
    pub estimated_pose: [f64; 3],
    /// The evaluator's row.
    pub row: StepRow,
    /// `false` if no state with this step's stamp arrived and the previous estimate was held.
    pub received: bool,
}

/// The pure evaluation pipeline: states in, rows out (no DDS; see the module docs).
#[derive(Debug)]
pub struct StepAssembler {
    clock: StepClock,
    steps: Vec<SimStep>,
    evaluator: Evaluator,
    matching: LandmarkMatching,
    reobservations_fused: bool,
    expectation: Expectation,
    /// Next step to finalize (1-based).
    next: u64,
    /// Latest state per pending step, with the number received.
    pending: BTreeMap<u64, (StateEstimate, u32)>,
    /// The estimate of the last finalized step (held over missing steps).
    last: Option<StateEstimate>,
    initial: StateEstimate,
    /// Steps evaluated without a state of their own.
    missing: u64,
    /// States that matched no step (bad stamp, step 0, beyond the run, inconsistent).
    ignored: u64,
    /// States that arrived after their step had been finalized.
    late: u64,
}

impl StepAssembler {
    /// An assembler for the run of `scenario` with `seed`.
    pub fn new(
        scenario: &NodeScenario,
        seed: u64,
        reobservations_fused: bool,
        expectation: Expectation,
    ) -> Result<StepAssembler, String> {
        let clock = StepClock::new(scenario.simulation.dt_s)?;
        let sim = Simulator::new(&scenario.simulation, seed).map_err(|e| e.to_string())?;
        let landmarks: Vec<TrueLandmark> = sim.landmarks().to_vec();
        let initial_pose = sim.initial_pose();
        let steps: Vec<SimStep> = sim.collect();
        Ok(StepAssembler {
            clock,
            steps,
            evaluator: Evaluator::new(&landmarks, scenario.matching),
            matching: scenario.matching,
            reobservations_fused,
            expectation,
            next: 1,
            pending: BTreeMap::new(),
            last: None,
            initial: StateEstimate {
                pose: PoseEstimate {
                    pose: initial_pose,
                    covariance: [[0.0; 3]; 3],
                },
                landmarks: Vec::new(),
            },
            missing: 0,
            ignored: 0,
            late: 0,
        })
    }

    /// Number of steps of the run.
    pub fn total_steps(&self) -> u64 {
        self.steps.len() as u64
    }

    /// Steps finalized so far.
    pub fn finalized(&self) -> u64 {
        self.next - 1
    }

    /// Is every step finalized?
    pub fn is_complete(&self) -> bool {
        self.finalized() >= self.total_steps()
    }

    /// The step clock.
    pub fn clock(&self) -> StepClock {
        self.clock
    }

    /// Steps evaluated with a held estimate, states ignored, states that came too late.
    pub fn anomalies(&self) -> (u64, u64, u64) {
        (self.missing, self.ignored, self.late)
    }

    /// The evaluator's summary so far.
    pub fn summary(&self) -> Summary {
        self.evaluator.summary()
    }

    /// The evaluator (e.g. for `truth_of`).
    pub fn evaluator(&self) -> &Evaluator {
        &self.evaluator
    }

    /// The estimate of the last finalized step.
    pub fn last_estimate(&self) -> Option<&StateEstimate> {
        self.last.as_ref()
    }

    /// Takes one state; returns the steps it finalized.
    pub fn push(&mut self, state: &SlamState) -> Vec<EvaluatedStep> {
        let Some(k) = self.clock.step_of(state.header.stamp) else {
            self.ignored += 1;
            return Vec::new();
        };
        if k == 0 || k > self.total_steps() {
            self.ignored += 1;
            return Vec::new();
        }
        if k < self.next {
            self.late += 1;
            return Vec::new();
        }
        let Some(estimate) = estimate_from_state(state) else {
            self.ignored += 1;
            return Vec::new();
        };
        let entry = self.pending.entry(k).or_insert((estimate.clone(), 0));
        entry.0 = estimate;
        entry.1 += 1;
        // A later stamp finalizes everything before it.
        let mut out = Vec::new();
        while self.next < k {
            out.push(self.finalize_next());
        }
        let has_scan = self.steps[(k - 1) as usize].scan.is_some();
        if let (Some(want), Some((_, got))) =
            (self.expectation.expected(has_scan), self.pending.get(&k))
        {
            if *got >= want && self.next == k {
                out.push(self.finalize_next());
            }
        }
        out
    }

    /// Finalizes every remaining step (end of the run).
    pub fn finish(&mut self) -> Vec<EvaluatedStep> {
        let mut out = Vec::new();
        while !self.is_complete() {
            out.push(self.finalize_next());
        }
        out
    }

    fn finalize_next(&mut self) -> EvaluatedStep {
        let k = self.next;
        self.next += 1;
        let step = &self.steps[(k - 1) as usize];
        let (estimate, received) = match self.pending.remove(&k) {
            Some((e, _)) => (e, true),
            None => {
                self.missing += 1;
                (
                    self.last.clone().unwrap_or_else(|| self.initial.clone()),
                    false,
                )
            }
        };
        let prior = self.last.as_ref().unwrap_or(&self.initial);
        let records = match &step.scan {
            Some(scan) => infer_records(
                self.matching,
                self.reobservations_fused,
                scan,
                prior,
                &estimate,
            ),
            None => Vec::new(),
        };
        let snapshot = EstimateSnapshot {
            pose: &estimate.pose,
            landmarks: &estimate.landmarks,
            scan: step.scan_truth.as_ref().map(|truth| ScanAssociations {
                records: &records,
                truth,
            }),
            nis: None,
        };
        let row = self
            .evaluator
            .evaluate(&step.truth, &snapshot)
            .expect("inferred records index the scan's detections");
        let out = EvaluatedStep {
            k,
            true_pose: step.truth.pose,
            estimated_pose: estimate.pose.pose,
            row,
            received,
        };
        self.last = Some(estimate);
        out
    }
}

/// The association records of a scan, inferred from the map before (`prior`) and after
/// (`posterior`) it (see the module documentation).
pub fn infer_records(
    matching: LandmarkMatching,
    reobservations_fused: bool,
    scan: &crate::simulator::Scan,
    prior: &StateEstimate,
    posterior: &StateEstimate,
) -> Vec<AssociationRecord> {
    let before: HashSet<u32> = prior.landmarks.iter().map(|l| l.map_id).collect();
    let after: HashSet<u32> = posterior.landmarks.iter().map(|l| l.map_id).collect();
    let none = |i| AssociationRecord {
        detection_index: i,
        map_id: None,
        initialized: false,
    };
    match matching {
        LandmarkMatching::KnownIds => {
            let mut count: HashMap<u32, usize> = HashMap::new();
            for d in &scan.detections {
                if let Some(id) = d.id {
                    *count.entry(id).or_default() += 1;
                }
            }
            scan.detections
                .iter()
                .enumerate()
                .map(|(i, d)| match d.id {
                    Some(id) if count[&id] == 1 => {
                        if before.contains(&id) {
                            if reobservations_fused {
                                AssociationRecord {
                                    detection_index: i,
                                    map_id: Some(id),
                                    initialized: false,
                                }
                            } else {
                                none(i)
                            }
                        } else if after.contains(&id) {
                            AssociationRecord {
                                detection_index: i,
                                map_id: Some(id),
                                initialized: true,
                            }
                        } else {
                            none(i)
                        }
                    }
                    _ => none(i),
                })
                .collect()
        }
        LandmarkMatching::ByInitialization => {
            let [x, y, th] = posterior.pose.pose;
            let mut records: Vec<AssociationRecord> =
                (0..scan.detections.len()).map(none).collect();
            let mut used = vec![false; scan.detections.len()];
            for l in posterior
                .landmarks
                .iter()
                .filter(|l| !before.contains(&l.map_id))
            {
                let best = scan
                    .detections
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| !used[*i])
                    .map(|(i, d)| {
                        let a = th + d.bearing_rad;
                        let (px, py) = (x + d.range_m * a.cos(), y + d.range_m * a.sin());
                        (i, (px - l.x_m).hypot(py - l.y_m))
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((i, _)) = best {
                    used[i] = true;
                    records[i] = AssociationRecord {
                        detection_index: i,
                        map_id: Some(l.map_id),
                        initialized: true,
                    };
                }
            }
            // Note: `after` is only used for known IDs.
            let _ = after;
            records
        }
    }
}

/// Errors that end the evaluator node.
#[derive(Debug, thiserror::Error)]
pub enum EvaluatorNodeError {
    /// DDS / runtime set-up failed.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// Invalid scenario.
    #[error("{0}")]
    Config(String),
}

/// Live progress of an evaluator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvalProgress {
    /// Steps finalized.
    pub finalized: u64,
    /// Steps of the run.
    pub total_steps: u64,
    /// The last row, if any.
    pub last_row: Option<StepRow>,
    /// All steps are evaluated.
    pub done: bool,
}

/// Everything [`run_evaluator_node`] needs besides the DDS context.
pub struct EvaluatorSetup {
    /// Remapping rules.
    pub args: RosArgs,
    /// The node's name and namespace (the estimator's topics are resolved relative to it).
    pub identity: NodeIdentity,
    /// Node options.
    pub options: NodeOptions,
    /// The scenario the simulator runs.
    pub scenario: NodeScenario,
    /// The simulator's seed.
    pub seed: u64,
    /// Name of the estimator in logs and tables.
    pub label: String,
    /// `false` for the odometry-only baseline (re-observations are ignored, not fused).
    pub reobservations_fused: bool,
    /// States per input of the estimator.
    pub expectation: Expectation,
    /// Minimum rosout level.
    pub log_level: Option<LogLevel>,
    /// Log the summary line at the end.
    pub log_summary: bool,
    /// Where to report progress.
    pub progress: Option<watch::Sender<EvalProgress>>,
    /// After `sim_done` resolves, how long to wait for the remaining states before
    /// finalizing with what arrived.
    pub drain_timeout: Duration,
}

impl EvaluatorSetup {
    /// A setup with defaults for the estimator evaluated by `identity`.
    pub fn new(identity: NodeIdentity, scenario: NodeScenario, seed: u64, label: &str) -> Self {
        EvaluatorSetup {
            args: RosArgs::default(),
            identity,
            options: NodeOptions::new().enable_rosout(true),
            scenario,
            seed,
            label: label.to_owned(),
            reobservations_fused: true,
            expectation: Expectation::default(),
            log_level: None,
            log_summary: true,
            progress: None,
            drain_timeout: Duration::from_secs(10),
        }
    }
}

/// What an evaluator found.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluatorOutcome {
    /// The estimator's label.
    pub label: String,
    /// One entry per step, in order.
    pub steps: Vec<EvaluatedStep>,
    /// The evaluator's summary.
    pub summary: Summary,
    /// The final map with the truth landmark each map landmark was matched to.
    pub final_map: Vec<(LandmarkEstimate, Option<u32>)>,
    /// States received.
    pub states_received: u64,
    /// Steps evaluated with a held estimate (no state of their own).
    pub missing_steps: u64,
    /// States ignored (bad stamp or content) or late.
    pub states_ignored: u64,
    /// `true` if every step had its own state.
    pub complete: bool,
}

/// The one-line summary of an outcome.
pub fn summary_line(o: &EvaluatorOutcome) -> String {
    let s = &o.summary;
    format!(
        "{}: {} steps, final position error {:.3} m, heading error {:.2}°, map RMS {} \
         ({}/{} mapped), mean pose NEES {}, wrong associations {}",
        o.label,
        s.steps,
        s.final_position_error_m,
        s.final_heading_error_deg.abs(),
        s.final_map_rms_m
            .map_or_else(|| "–".to_owned(), |v| format!("{v:.3} m")),
        s.final_landmarks_initialized,
        s.landmarks_total,
        s.mean_pose_nees
            .map_or_else(|| "–".to_owned(), |v| format!("{v:.2}")),
        s.wrong_associations
    )
}

fn evaluation_msg(step: &EvaluatedStep, clock: StepClock, frame: &str) -> EvaluationState {
    let r = &step.row;
    EvaluationState {
        header: Header::new(clock.stamp(step.k), frame),
        position_error_m: r.position_error_m,
        heading_error_rad: r.error_theta_rad,
        map_rms_m: r.map_rms_m.unwrap_or(f64::NAN),
        landmarks_mapped: u32::try_from(r.landmarks_initialized).unwrap_or(u32::MAX),
        landmarks_total: u32::try_from(r.landmarks_total).unwrap_or(u32::MAX),
        pose_nees: r.pose_nees.unwrap_or(f64::NAN),
        wrong_associations: u32::try_from(r.wrong_associations).unwrap_or(u32::MAX),
    }
}

/// Runs the evaluator node until every step is evaluated, or `sim_done` resolved and
/// `drain_timeout` passed without the remaining states, or `stop` resolves.
pub async fn run_evaluator_node(
    context: &Context,
    setup: EvaluatorSetup,
    sim_done: impl Future<Output = ()>,
    stop: impl Future<Output = ()>,
) -> Result<EvaluatorOutcome, EvaluatorNodeError> {
    let EvaluatorSetup {
        args,
        identity,
        options,
        scenario,
        seed,
        label,
        reobservations_fused,
        expectation,
        log_level,
        log_summary,
        progress,
        drain_timeout,
    } = setup;
    let mut assembler = StepAssembler::new(&scenario, seed, reobservations_fused, expectation)
        .map_err(|e| EvaluatorNodeError::Config(format!("scenario {}: {e}", scenario.source)))?;
    let clock = assembler.clock();
    let map_frame = "map";

    let mut node = msgs::runtime::context::create_node(context, &identity, options)?;
    let spinner = tokio::spawn(
        node.spinner()
            .map_err(|e| {
                EvaluatorNodeError::Runtime(RuntimeError::Node {
                    node: identity.fully_qualified_name(),
                    reason: format!("no spinner: {e}"),
                })
            })?
            .spin(),
    );
    let rosout = Rosout::new(&node, &identity, log_level);
    let created = (|| -> Result<_, RuntimeError> {
        let depth = qos::sensor_reliable(1000);
        let (states, states_topic) =
            pubsub::create_subscription::<SlamState>(&mut node, &args, "slam/state", &depth)?;
        let (poses, poses_topic) = pubsub::create_subscription::<PoseWithCovarianceStamped>(
            &mut node,
            &args,
            "slam/pose",
            &depth,
        )?;
        let (evaluation, evaluation_topic) = pubsub::create_publisher::<EvaluationState>(
            &mut node,
            &args,
            "evaluation",
            &qos::sensor_reliable(100),
        )?;
        Ok((
            states,
            states_topic,
            poses,
            poses_topic,
            evaluation,
            evaluation_topic,
        ))
    })();
    let (states, states_topic, poses, poses_topic, evaluation, evaluation_topic) = match created {
        Ok(c) => c,
        Err(e) => {
            shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
            return Err(e.into());
        }
    };
    if scenario.matching == LandmarkMatching::ByInitialization {
        rosout.warn(&format!(
            "{label}: unknown data association: map landmarks are matched to the truth by \
             their initializing detection (inferred from {states_topic}); fused associations \
             are not in SlamState, so wrong associations are not scored over DDS"
        ));
    }
    rosout.info(&format!(
        "evaluating {label}: {states_topic} ({poses_topic}) against scenario {} seed {seed}, \
         {} steps; publishing {evaluation_topic}",
        scenario.name,
        assembler.total_steps()
    ));

    let warn = RateLimitedLog::per_second();
    let mut all: Vec<EvaluatedStep> = Vec::with_capacity(assembler.total_steps() as usize);
    let mut received = 0u64;
    let mut last_pose_ns: Option<i64> = None;
    let report = |assembler: &StepAssembler, row: Option<StepRow>| {
        if let Some(tx) = &progress {
            tx.send_replace(EvalProgress {
                finalized: assembler.finalized(),
                total_steps: assembler.total_steps(),
                last_row: row,
                done: assembler.is_complete(),
            });
        }
    };
    report(&assembler, None);
    {
        let state_stream = states.async_stream();
        let pose_stream = poses.async_stream();
        futures::pin_mut!(state_stream, pose_stream, sim_done, stop);
        let mut sim_finished = false;
        let mut deadline: Option<tokio::time::Instant> = None;
        while !assembler.is_complete() {
            let timer = async {
                match deadline {
                    Some(d) => tokio::time::sleep_until(d).await,
                    None => std::future::pending().await,
                }
            };
            tokio::select! {
                biased;
                _ = &mut stop => break,
                sample = state_stream.next() => match sample {
                    Some(Ok((state, _))) => {
                        received += 1;
                        for step in assembler.push(&state) {
                            if !step.received {
                                warn.warn_rosout(&rosout, "missing", || format!(
                                    "{label}: no state for step {} (t = {} s): holding the previous estimate",
                                    step.k, clock.stamp(step.k).as_secs_f64()));
                            }
                            let _ = evaluation.publish(evaluation_msg(&step, clock, map_frame));
                            report(&assembler, Some(step.row));
                            all.push(step);
                        }
                        if sim_finished {
                            deadline = Some(tokio::time::Instant::now() + drain_timeout);
                        }
                    }
                    Some(Err(e)) => {
                        warn.warn_rosout(&rosout, "read", || format!("{label}: reading {states_topic} failed: {e}"));
                    }
                    None => break,
                },
                pose = pose_stream.next() => {
                    if let Some(Ok((p, _))) = pose {
                        let ns = p.header.stamp.to_nanos();
                        last_pose_ns = Some(last_pose_ns.map_or(ns, |l: i64| l.max(ns)));
                    }
                },
                _ = &mut sim_done, if !sim_finished => {
                    sim_finished = true;
                    deadline = Some(tokio::time::Instant::now() + drain_timeout);
                },
                _ = timer => {
                    rosout.warn(&format!(
                        "{label}: {} of {} steps evaluated when the run ended; finalizing the rest \
                         with the last estimate",
                        assembler.finalized(), assembler.total_steps()));
                    break;
                },
            }
        }
    }
    for step in assembler.finish() {
        let _ = evaluation.publish(evaluation_msg(&step, clock, map_frame));
        all.push(step);
    }
    report(&assembler, all.last().map(|s| s.row));
    let (missing, ignored, late) = assembler.anomalies();
    let final_map = assembler
        .last_estimate()
        .map(|e| {
            e.landmarks
                .iter()
                .map(|l| (*l, assembler.evaluator().truth_of(l.map_id)))
                .collect()
        })
        .unwrap_or_default();
    let outcome = EvaluatorOutcome {
        label,
        summary: assembler.summary(),
        steps: all,
        final_map,
        states_received: received,
        missing_steps: missing,
        states_ignored: ignored + late,
        complete: missing == 0,
    };
    if log_summary {
        rosout.info(&summary_line(&outcome));
    }
    if missing > 0 || ignored + late > 0 {
        rosout.warn(&format!(
            "{}: {missing} step(s) without their own state, {ignored} state(s) ignored, {late} late",
            outcome.label
        ));
    }
    // Give reliable readers of `evaluation` a moment for the last samples.
    tokio::time::sleep(Duration::from_millis(100)).await;
    drop((states, poses, evaluation));
    shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    let _ = last_pose_ns;
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node::scenario;

    /// A stand-in estimator: the truth pose with a small covariance, and the true landmarks
    /// of every ID seen so far (known IDs).
    fn oracle_states(s: &NodeScenario, seed: u64, per_scan: bool) -> Vec<SlamState> {
        let clock = StepClock::new(s.simulation.dt_s).unwrap();
        let sim = Simulator::new(&s.simulation, seed).unwrap();
        let truth = sim.landmarks().to_vec();
        let mut seen: Vec<u32> = Vec::new();
        let mut out = Vec::new();
        let state = |k: u64, pose: [f64; 3], seen: &[u32]| {
            let ids: Vec<i32> = seen.iter().map(|&i| i as i32).collect();
            let mut mean = pose.to_vec();
            for id in seen {
                let l = truth.iter().find(|l| l.id == *id).unwrap();
                mean.extend([l.x_m, l.y_m]);
            }
            let n = mean.len();
            SlamState::full_from_fn(Header::new(clock.stamp(k), "map"), ids, mean, |i, j| {
                if i == j {
                    0.01 * (n as f64)
                } else {
                    0.0
                }
            })
            .unwrap()
        };
        for (i, step) in sim.enumerate() {
            let k = i as u64 + 1;
            out.push(state(k, step.truth.pose, &seen));
            if let Some(scan) = &step.scan {
                for d in &scan.detections {
                    if let Some(id) = d.id {
                        if !seen.contains(&id) {
                            seen.push(id);
                        }
                    }
                }
                if per_scan {
                    out.push(state(k, step.truth.pose, &seen));
                }
            }
        }
        out
    }

    #[test]
    fn oracle_on_the_lab_yard() {
        let s = scenario::load("lab_yard").unwrap();
        let mut a = StepAssembler::new(&s, s.seed, true, Expectation::default()).unwrap();
        let mut rows = Vec::new();
        for st in oracle_states(&s, s.seed, true) {
            rows.extend(a.push(&st));
        }
        assert!(a.is_complete(), "count-based finalization ends the run");
        assert!(a.finish().is_empty());
        assert_eq!(rows.len(), 128);
        assert!(rows.iter().all(|r| r.received));
        assert!(rows.iter().all(|r| r.row.position_error_m == 0.0));
        let sum = a.summary();
        assert_eq!(sum.final_landmarks_initialized, 4);
        assert_eq!(sum.wrong_associations, 0);
        assert_eq!(sum.missed_associations, 0);
        assert_eq!(sum.association_recall, Some(1.0));
        assert_eq!(sum.final_map_rms_m, Some(0.0));
        assert_eq!(a.anomalies(), (0, 0, 0));
    }

    #[test]
    fn later_stamps_finalize_and_gaps_are_held() {
        let s = scenario::load("lab_yard").unwrap();
        let states = oracle_states(&s, s.seed, true);
        // Unknown expectation: only later stamps (and the end) finalize.
        let unknown = Expectation {
            states_per_odometry: 0,
            states_per_scan: 0,
        };
        let mut a = StepAssembler::new(&s, s.seed, true, unknown).unwrap();
        let mut rows = Vec::new();
        for st in &states {
            rows.extend(a.push(st));
        }
        assert_eq!(rows.len(), 127);
        rows.extend(a.finish());
        assert_eq!(rows.len(), 128);
        assert_eq!(a.summary().final_landmarks_initialized, 4);

        // Drop step 10's state: it is held from step 9 and counted.
        let mut b = StepAssembler::new(&s, s.seed, true, Expectation::default()).unwrap();
        let ten = StepClock::new(0.25).unwrap().stamp(10);
        let mut rows = Vec::new();
        for st in states.iter().filter(|st| st.header.stamp != ten) {
            rows.extend(b.push(st));
        }
        assert_eq!(rows.len(), 128);
        assert!(!rows[9].received);
        assert_eq!(b.anomalies().0, 1);
        // A late or foreign state is ignored.
        assert!(b.push(&states[0]).is_empty());
        let mut odd = states[0].clone();
        odd.header.stamp.nanosec += 1;
        assert!(b.push(&odd).is_empty());
        assert_eq!(b.anomalies(), (1, 1, 1));
    }

    #[test]
    fn baseline_records_ignore_reobservations() {
        let s = scenario::load("lab_yard").unwrap();
        let mut a = StepAssembler::new(&s, s.seed, false, Expectation::default()).unwrap();
        for st in oracle_states(&s, s.seed, true) {
            a.push(&st);
        }
        let sum = a.summary();
        assert_eq!(sum.fused_associations, 0);
        assert!(sum.missed_associations > 0);
        assert_eq!(sum.wrong_associations, 0);
    }

    #[test]
    fn state_reading_is_exact() {
        let ids = vec![3, 9];
        let mean = vec![1.0, 2.0, 0.5, 4.0, 5.0, 6.0, 7.0];
        let p = |i: usize, j: usize| (i * 7 + j) as f64 * 0.1 + if i == j { 10.0 } else { 0.0 };
        let sym = |i: usize, j: usize| p(i.min(j), i.max(j));
        for state in [
            SlamState::full_from_fn(Header::default(), ids.clone(), mean.clone(), sym).unwrap(),
            SlamState::blocks_from_fn(Header::default(), ids.clone(), mean.clone(), sym).unwrap(),
        ] {
            let e = estimate_from_state(&state).unwrap();
            assert_eq!(e.pose.pose, [1.0, 2.0, 0.5]);
            assert_eq!(e.pose.covariance[0][2], sym(0, 2));
            assert_eq!(e.landmarks[1].map_id, 9);
            assert_eq!((e.landmarks[1].x_m, e.landmarks[1].y_m), (6.0, 7.0));
            assert_eq!(e.landmarks[1].covariance[0][1], sym(5, 6));
        }
        let mut bad = SlamState::full_from_fn(Header::default(), ids, mean, sym).unwrap();
        bad.mean.pop();
        assert!(estimate_from_state(&bad).is_none());
    }
}
