//! The evaluator node: scores an estimator's `slam/state`, `slam/pose` and (optionally)
//! `slam/associations` against the truth, step by step, and publishes `evaluation`.
//!
//! The truth never travels over DDS: the node regenerates the run from the scenario and the
//! seed. Everything that decides a number is in the ROS-free core,
//! [`crate::evaluator::assembly::StepAssembler`] (which message is a step's estimate, how
//! the heading is recovered exactly from its quaternion, which association records are
//! scored); this module only converts the messages and runs the subscriptions:
//!
//! * `slam/state` ([`SlamState`]) → [`StateEstimate`]: pose, 3×3 covariance and map with
//!   2×2 marginals, the filter's own `f64`s in state order ([`estimate_from_state`]);
//! * `slam/pose` ([`PoseWithCovarianceStamped`]) → [`PoseSample`]: position and the 3×3
//!   covariance (rows/columns x, y, yaw of the 6×6), the heading as its quaternion
//!   ([`pose_sample`]; a quaternion is an [`EncodedHeading`]);
//! * `slam/associations` ([`Associations`]) → [`ScanDecisions`] ([`decisions_from_msg`]),
//!   scored exactly as the offline runner scores its filter's decisions.
//!
//! Without `slam/associations` ([`EvaluatorSetup::associations`] off, or an estimator that
//! never publishes it) the records are inferred from the map
//! ([`crate::evaluator::records::infer_records`]): with unknown IDs, fused associations
//! are then not scored, and with map management's confirmation (`confirm_count > 1`) the
//! evaluated map also holds tentative landmarks, which `SlamState` does not mark.
//!
//! The filter's NIS is not in `SlamState`, so the rows have `nis: None`.

use std::future::Future;
use std::time::Duration;

use futures::StreamExt;
use msgs::ekf_slam_msgs::{Associations, EvaluationState, SlamState};
use msgs::geometry_msgs::{PoseWithCovarianceStamped, Quaternion};
use msgs::std_msgs::Header;
use ros2_client::{Context, NodeOptions};
use ros_runtime::logging::{RateLimitedLog, Rosout};
use ros_runtime::{pubsub, qos, shutdown, LogLevel, NodeIdentity, RosArgs, RuntimeError};
use tokio::sync::watch;

use super::convert::{StepClock, StepStamps};
use super::scenario::NodeScenario;
pub use crate::evaluator::assembly::{
    Anomalies, EncodedHeading, EstimateSource, EvaluatedStep, PoseSample, ScanDecisions,
    StateCadence, StateEstimate, StepAssembler,
};
use crate::evaluator::records::Decision;
use crate::evaluator::{LandmarkEstimate, LandmarkMatching, PoseEstimate, StepRow, Summary};

/// The ROS conversion of a heading is [`Quaternion::from_yaw`]; decoding is
/// [`Quaternion::yaw`], which is off by one ulp for about one angle in five
/// (`θ → (sin θ/2, cos θ/2) → atan2`).
impl EncodedHeading for Quaternion {
    fn decode(&self) -> f64 {
        self.yaw()
    }

    fn encodes(&self, heading_rad: f64) -> bool {
        let r = Quaternion::from_yaw(heading_rad);
        (self.x, self.y, self.z, self.w) == (r.x, r.y, r.z, r.w)
    }
}

/// The step assembler of the evaluator node: headings arrive as quaternions.
pub type MessageAssembler = StepAssembler<Quaternion>;

/// The assembler for the run of `scenario` with `seed` (see [`StepAssembler::new`]).
pub fn message_assembler(
    scenario: &NodeScenario,
    seed: u64,
    reobservations_fused: bool,
    cadence: StateCadence,
) -> Result<MessageAssembler, String> {
    StepAssembler::new(
        &scenario.simulation,
        scenario.matching,
        seed,
        reobservations_fused,
        cadence,
    )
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

/// Position, heading quaternion and the x, y, yaw rows/columns of the 6×6 covariance of a
/// `slam/pose`.
pub fn pose_sample(pose: &PoseWithCovarianceStamped) -> PoseSample<Quaternion> {
    let p = &pose.pose;
    let c = &p.covariance;
    const AT: [usize; 3] = [0, 1, 5];
    PoseSample {
        xy: [p.pose.position.x, p.pose.position.y],
        heading: p.pose.orientation,
        covariance: std::array::from_fn(|i| std::array::from_fn(|j| c[AT[i] * 6 + AT[j]])),
    }
}

/// The filter's decisions of one scan from `slam/associations`; `None` if the message is
/// inconsistent. A detection without a valid (non-negative) landmark ID counts as rejected.
pub fn decisions_from_msg(a: &Associations) -> Option<ScanDecisions> {
    a.validate().ok()?;
    let ids = |v: &[i32]| v.iter().filter_map(|&id| u32::try_from(id).ok()).collect();
    let decisions = a
        .outcomes
        .iter()
        .zip(&a.landmark_ids)
        .map(|(&o, &id)| match (o, u32::try_from(id)) {
            (Associations::UPDATED, Ok(m)) => Decision::Updated(m),
            (Associations::INITIALIZED, Ok(m)) => Decision::Initialized(m),
            (Associations::IGNORED, Ok(m)) => Decision::Ignored(m),
            _ => Decision::Rejected,
        })
        .collect();
    Some(ScanDecisions {
        decisions,
        confirmed: ids(&a.confirmed_ids),
        removed: ids(&a.removed_ids),
    })
}

/// Feeding the assembler with the estimator's messages.
pub trait MessageInputs {
    /// Takes one `slam/state`; returns the steps it finalized.
    fn push_state_msg(&mut self, state: &SlamState) -> Vec<EvaluatedStep>;
    /// Takes one `slam/pose`; returns the steps it finalized.
    fn push_pose_msg(&mut self, pose: &PoseWithCovarianceStamped) -> Vec<EvaluatedStep>;
    /// Takes one `slam/associations`; returns the steps it finalized.
    fn push_associations_msg(&mut self, a: &Associations) -> Vec<EvaluatedStep>;
}

impl MessageInputs for MessageAssembler {
    fn push_state_msg(&mut self, state: &SlamState) -> Vec<EvaluatedStep> {
        self.push_state(state.header.stamp.to_nanos(), estimate_from_state(state))
    }

    fn push_pose_msg(&mut self, pose: &PoseWithCovarianceStamped) -> Vec<EvaluatedStep> {
        self.push_pose(pose.header.stamp.to_nanos(), pose_sample(pose))
    }

    fn push_associations_msg(&mut self, a: &Associations) -> Vec<EvaluatedStep> {
        self.push_decisions(a.header.stamp.to_nanos(), decisions_from_msg(a))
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
    /// The subscriptions exist (and, with [`EvaluatorSetup::wait_for_publishers`], have
    /// matched the estimator's publishers): from now on nothing it publishes is missed.
    pub ready: bool,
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
    /// When the estimator publishes `slam/state`.
    pub cadence: StateCadence,
    /// Minimum rosout level.
    pub log_level: Option<LogLevel>,
    /// Log the summary line at the end.
    pub log_summary: bool,
    /// Where to report progress.
    pub progress: Option<watch::Sender<EvalProgress>>,
    /// After `sim_done` resolves, how long to wait for the remaining states before
    /// finalizing with what arrived.
    pub drain_timeout: Duration,
    /// Before reporting `ready`, wait (at most this long) until `slam/pose` and
    /// `slam/state` (and `slam/associations` if used) each have a matched publisher.
    pub wait_for_publishers: Option<Duration>,
    /// Score scans from the estimator's `slam/associations` (slam_node publishes it):
    /// exactly the offline runner's association scoring, tentative landmarks left out.
    /// `false`: associations are inferred from `slam/state` (any estimator).
    pub associations: bool,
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
            cadence: StateCadence::default(),
            log_level: None,
            log_summary: true,
            progress: None,
            drain_timeout: Duration::from_secs(10),
            wait_for_publishers: None,
            associations: false,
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
    /// `slam/state` messages received.
    pub states_received: u64,
    /// `slam/pose` messages received.
    pub poses_received: u64,
    /// What was not clean.
    pub anomalies: Anomalies,
    /// `true` if every step had its own message and an exact heading.
    pub exact: bool,
}

/// The one-line summary of an outcome.
pub fn summary_line(o: &EvaluatorOutcome) -> String {
    summary_text(&o.label, &o.summary)
}

/// The one-line summary of `s` for the estimator `label` (also of an offline run's
/// summary, which tests compare with a node's printed line).
pub fn summary_text(label: &str, s: &Summary) -> String {
    format!(
        "{}: {} steps, final position error {:.3} m, heading error {:.2}°, map RMS {} \
         ({}/{} mapped), mean pose NEES {}, wrong associations {}",
        label,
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
/// `drain_timeout` passed without further estimates (the remaining steps are then evaluated
/// with the last estimate held), or `stop` resolves (the outcome then has only the steps
/// evaluated so far).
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
        cadence,
        log_level,
        log_summary,
        progress,
        drain_timeout,
        wait_for_publishers,
        associations: use_associations,
    } = setup;
    let mut assembler = message_assembler(&scenario, seed, reobservations_fused, cadence)
        .map_err(|e| EvaluatorNodeError::Config(format!("scenario {}: {e}", scenario.source)))?;
    if use_associations {
        assembler.use_associations();
    }
    let clock = assembler.clock();
    let map_frame = "map";

    let mut node = ros_runtime::context::create_node(context, &identity, options)?;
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
        let associations = if use_associations {
            Some(pubsub::create_subscription::<Associations>(
                &mut node,
                &args,
                "slam/associations",
                &depth,
            )?)
        } else {
            None
        };
        Ok((
            states,
            states_topic,
            poses,
            poses_topic,
            evaluation,
            evaluation_topic,
            associations,
        ))
    })();
    let (states, states_topic, poses, poses_topic, evaluation, evaluation_topic, associations) =
        match created {
            Ok(c) => c,
            Err(e) => {
                shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
                return Err(e.into());
            }
        };
    if scenario.matching == LandmarkMatching::ByInitialization && !use_associations {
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
    let (mut states_received, mut poses_received) = (0u64, 0u64);
    let report = |assembler: &MessageAssembler, row: Option<StepRow>| {
        if let Some(tx) = &progress {
            tx.send_replace(EvalProgress {
                ready: true,
                finalized: assembler.finalized(),
                total_steps: assembler.total_steps(),
                last_row: row,
                done: assembler.is_complete(),
            });
        }
    };
    let publish = |step: &EvaluatedStep| {
        if step.source == EstimateSource::Held {
            warn.warn_rosout(&rosout, "held", || {
                format!(
                    "{label}: nothing received for step {} (t = {} s): holding the previous \
                     estimate",
                    step.k,
                    clock.stamp(step.k).as_secs_f64()
                )
            });
        }
        if let Err(e) = evaluation.publish(evaluation_msg(step, clock, map_frame)) {
            warn.warn_rosout(&rosout, "publish", || {
                format!("{label}: publishing {evaluation_topic} failed: {e}")
            });
        }
    };
    if let Some(t) = wait_for_publishers {
        let waited = async {
            pubsub::wait_for_publisher(&node, &states, &states_topic, t).await?;
            if let Some((sub, topic)) = &associations {
                pubsub::wait_for_publisher(&node, sub, topic, t).await?;
            }
            pubsub::wait_for_publisher(&node, &poses, &poses_topic, t).await
        };
        if let Err(e) = waited.await {
            drop((states, poses, evaluation, associations));
            shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
            return Err(e.into());
        }
    }
    report(&assembler, None);
    let mut stopped = false;
    {
        let state_stream = states.async_stream();
        let pose_stream = poses.async_stream();
        // Without associations the stream never yields (`pending`), so its branch never runs.
        let assoc_stream = match &associations {
            Some((sub, _)) => futures::future::Either::Left(sub.async_stream()),
            None => futures::future::Either::Right(futures::stream::pending()),
        };
        futures::pin_mut!(state_stream, pose_stream, assoc_stream, sim_done, stop);
        let mut sim_finished = false;
        let mut deadline: Option<tokio::time::Instant> = None;
        while !assembler.is_complete() {
            let timer = async {
                match deadline {
                    Some(d) => tokio::time::sleep_until(d).await,
                    None => std::future::pending().await,
                }
            };
            let finalized = tokio::select! {
                biased;
                _ = &mut stop => {
                    stopped = true;
                    break;
                }
                sample = state_stream.next() => match sample {
                    Some(Ok((state, _))) => {
                        states_received += 1;
                        assembler.push_state_msg(&state)
                    }
                    Some(Err(e)) => {
                        warn.warn_rosout(&rosout, "read-state", || {
                            format!("{label}: reading {states_topic} failed: {e}")
                        });
                        Vec::new()
                    }
                    None => break,
                },
                sample = assoc_stream.next() => match sample {
                    Some(Ok((a, _))) => assembler.push_associations_msg(&a),
                    Some(Err(e)) => {
                        warn.warn_rosout(&rosout, "read-associations", || {
                            format!("{label}: reading slam/associations failed: {e}")
                        });
                        Vec::new()
                    }
                    None => break,
                },
                sample = pose_stream.next() => match sample {
                    Some(Ok((pose, _))) => {
                        poses_received += 1;
                        assembler.push_pose_msg(&pose)
                    }
                    Some(Err(e)) => {
                        warn.warn_rosout(&rosout, "read-pose", || {
                            format!("{label}: reading {poses_topic} failed: {e}")
                        });
                        Vec::new()
                    }
                    None => break,
                },
                _ = &mut sim_done, if !sim_finished => {
                    sim_finished = true;
                    deadline = Some(tokio::time::Instant::now() + drain_timeout);
                    Vec::new()
                },
                _ = timer => {
                    rosout.warn(&format!(
                        "{label}: {} of {} steps evaluated {:?} after the run ended; finalizing \
                         the rest with the last estimate",
                        assembler.finalized(),
                        assembler.total_steps(),
                        drain_timeout
                    ));
                    break;
                },
            };
            if !finalized.is_empty() && sim_finished {
                deadline = Some(tokio::time::Instant::now() + drain_timeout);
            }
            for step in finalized {
                publish(&step);
                report(&assembler, Some(step.row));
                all.push(step);
            }
        }
    }
    if !stopped {
        for step in assembler.finish() {
            publish(&step);
            all.push(step);
        }
    }
    report(&assembler, all.last().map(|s| s.row));
    let anomalies = assembler.anomalies();
    let final_map = assembler
        .last_estimate()
        .landmarks
        .iter()
        .map(|l| (*l, assembler.evaluator().truth_of(l.map_id)))
        .collect();
    let outcome = EvaluatorOutcome {
        label,
        summary: assembler.summary(),
        steps: all,
        final_map,
        states_received,
        poses_received,
        anomalies,
        exact: anomalies.held == 0
            && anomalies.inexact_headings == 0
            && anomalies.inferred_associations == 0,
    };
    if log_summary {
        rosout.info(&summary_line(&outcome));
    }
    if anomalies.held + anomalies.inexact_headings + anomalies.ignored > 0 {
        rosout.warn(&format!(
            "{}: {} step(s) without their own estimate, {} heading(s) not exactly recovered, \
             {} message(s) ignored",
            outcome.label, anomalies.held, anomalies.inexact_headings, anomalies.ignored
        ));
    }
    // Give reliable readers of `evaluation` a moment for the last samples.
    tokio::time::sleep(Duration::from_millis(100)).await;
    drop((states, poses, evaluation, associations));
    shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    Ok(outcome)
}

#[cfg(test)]
mod tests;
