//! The simulator node: runs a [`Simulator`] and publishes its estimator-facing outputs.
//!
//! Order of publication for step `k` (stamp `t_k = k·dt_ns`): `/clock` = `t_k`, then `odom`,
//! then (when the sensor fired) `landmark_detections`, then `/tf` and `ground_truth/pose`.
//! Step 0 (the start, `t = 0`) publishes the initial odometry (zero twist) so that a
//! subscriber has its time origin before the first motion; `ground_truth/landmarks` is
//! published once, latched, before it.
//!
//! Nothing is ever dropped:
//! * the reliable publishers wait (asynchronously) whenever RustDDS's send window is full and
//!   retry `WouldBlock`, never skipping a sample;
//! * before the first sample the node waits for `min_subscribers` subscribers on both `odom`
//!   and `landmark_detections` (and, with `wait_for_flow_publishers`, for a publisher on
//!   every flow-control topic);
//! * flow control, on the estimators' own outputs:
//!   - after a scan at `t_j`, nothing more is published until every watched `slam/state`
//!     topic (`flow_control.state_topics`) reports a stamp ≥ `t_j`: the estimator applies
//!     inputs in stamp order and refuses a scan older than what it has already applied, and
//!     the odometry and detection topics have no common order, so `odom` at `t_(j+1)` must
//!     not overtake the scan (the slam node publishes a state after every applied scan with
//!     `map_publish_rate_hz: 0`; with a throttled state this wait lasts up to one period);
//!   - before step `k`, every watched pose topic (`flow_control.pose_topics`) must report a
//!     stamp ≥ `t_(k − window_steps)`, so the subscribers' histories (`qos_depth`) cannot
//!     overflow however slow the estimator is.
//!
//!   A topic nobody publishes is not waited for. With `speed > 0` steps are also paced on
//!   the wall clock (`t_k / speed` after the start).
//!
//! Whatever the pacing, every subscriber sees the same messages in the same order per topic,
//! so the estimate is deterministic.

use std::future::Future;
use std::time::{Duration, Instant};

use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::SlamState;
use msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry as OdometryMsg;
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use ros2_client::{Context, Node, NodeOptions};
use ros_runtime::clock::ClockPublisher;
use ros_runtime::logging::{RateLimitedLog, Rosout};
use ros_runtime::{pubsub, qos, shutdown, LogLevel, NodeIdentity, RosArgs, RuntimeError};
use tokio::sync::watch;

pub(in crate::node) mod flow;
mod gate;

use self::flow::{secs, wait_for_subscribers, Out, Pacing, StampWatch};
use self::gate::StepServices;
use super::convert::{self, DeadReckoning, Frames, StepClock, StepStamps};
use super::params::SimNodeParams;
use super::scenario::NodeScenario;
use crate::config::SensorConfig;
use crate::simulator::Simulator;

/// Errors that end the simulator node.
#[derive(Debug, thiserror::Error)]
pub enum SimNodeError {
    /// DDS / runtime set-up failed.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// Invalid parameters or scenario.
    #[error("{0}")]
    Config(String),
    /// A publisher failed for good (not a full send window, which is retried).
    #[error("publishing on {topic} failed: {reason}")]
    Publish {
        /// The topic.
        topic: String,
        /// The error.
        reason: String,
    },
}

/// Live progress of the run (for progress bars).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimProgress {
    /// Steps published so far (0 before the start).
    pub step: u64,
    /// Steps of the run.
    pub total_steps: u64,
    /// Simulated time of the last step, s.
    pub time_s: f64,
    /// Detections published so far.
    pub detections: u64,
    /// The run is over (all steps published and, if flow control is on, consumed).
    pub done: bool,
}

/// What a finished run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimRunSummary {
    /// Steps published (excluding the initial odometry at t = 0).
    pub steps: u64,
    /// Detection messages (scans) published.
    pub scans: u64,
    /// Single detections published.
    pub detections: u64,
    /// Stamp of the last step.
    pub final_stamp: Time,
    /// Steps before which the flow control had to wait for an estimator.
    pub flow_control_waits: u64,
    /// Flow-control waits that gave up after `flow_control.timeout_s`.
    pub flow_control_timeouts: u64,
    /// `WouldBlock` retries of the reliable publishers (full send window).
    pub publish_retries: u64,
    /// Wall-clock time from the first sample to the end of the run, s.
    pub wall_time_s: f64,
    /// `true` if the run was interrupted by the stop future before its end.
    pub interrupted: bool,
}

/// Everything [`run_sim_node`] needs besides the DDS context.
pub struct SimNodeSetup {
    /// Remapping rules (and `__ns`/`__node`, already applied in `identity`).
    pub args: RosArgs,
    /// The node's name and namespace.
    pub identity: NodeIdentity,
    /// Node options (rosout, declared parameters).
    pub options: NodeOptions,
    /// Parameters (validated by [`run_sim_node`]).
    pub params: SimNodeParams,
    /// The scenario to run.
    pub scenario: NodeScenario,
    /// Minimum rosout level.
    pub log_level: Option<LogLevel>,
    /// Wait for a publisher on every flow-control topic before the first sample.
    pub wait_for_flow_publishers: bool,
    /// Where to report progress, if anywhere.
    pub progress: Option<watch::Sender<SimProgress>>,
}

impl SimNodeSetup {
    /// A setup with default options for `identity`, parameters and scenario.
    pub fn new(identity: NodeIdentity, params: SimNodeParams, scenario: NodeScenario) -> Self {
        SimNodeSetup {
            args: RosArgs::default(),
            identity,
            options: NodeOptions::new().enable_rosout(true),
            params,
            scenario,
            log_level: None,
            wait_for_flow_publishers: false,
            progress: None,
        }
    }
}

/// Runs the simulator node on `context` until the run is over (and, unless
/// `exit_when_done`, until `stop` resolves), or until `stop` resolves.
///
/// The node is torn down in order before returning (publishers, node, spinner); the caller
/// drops the context afterwards.
pub async fn run_sim_node(
    context: &Context,
    setup: SimNodeSetup,
    stop: impl Future<Output = ()>,
) -> Result<SimRunSummary, SimNodeError> {
    let SimNodeSetup {
        args,
        identity,
        options,
        params,
        scenario,
        log_level,
        wait_for_flow_publishers,
        progress,
    } = setup;
    params.validate().map_err(SimNodeError::Config)?;
    let seed = params.effective_seed(scenario.seed);
    let cfg = scenario.simulation.clone();
    let clock = StepClock::new(cfg.dt_s)
        .map_err(|e| SimNodeError::Config(format!("scenario {}: {e}", scenario.source)))?;
    let sim = Simulator::new(&cfg, seed)
        .map_err(|e| SimNodeError::Config(format!("scenario {}: {e}", scenario.source)))?;
    let frames = params.frames.to_frames();

    let mut node = ros_runtime::context::create_node(context, &identity, options)?;
    let spinner = tokio::spawn(
        node.spinner()
            .map_err(|e| {
                SimNodeError::Runtime(RuntimeError::Node {
                    node: identity.fully_qualified_name(),
                    reason: format!("no spinner: {e}"),
                })
            })?
            .spin(),
    );
    let rosout = Rosout::new(&node, &identity, log_level);

    let built = build(&mut node, &args, &params, &cfg.sensor).map_err(SimNodeError::Runtime);
    let mut io = match built {
        Ok(io) => io,
        Err(e) => {
            shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
            return Err(e);
        }
    };

    let mut summary = SimRunSummary::default();
    let mut interrupted = false;
    let result = {
        let work = simulate(
            &node,
            &mut io,
            &rosout,
            &params,
            &scenario,
            wait_for_flow_publishers,
            sim,
            clock,
            &frames,
            progress.as_ref(),
            &mut summary,
        );
        tokio::pin!(work);
        tokio::pin!(stop);
        let finished = tokio::select! {
            r = &mut work => Some(r),
            _ = &mut stop => None,
        };
        match finished {
            Some(Ok(())) => {
                if params.exit_when_done {
                    tokio::time::sleep(Duration::from_secs_f64(params.linger_s)).await;
                } else {
                    rosout.info(
                        "run complete; the latched ground truth stays up until SIGINT/SIGTERM",
                    );
                    stop.await;
                }
                Ok(())
            }
            Some(Err(e)) => Err(e),
            None => {
                interrupted = true;
                rosout.info("stopping before the end of the run");
                Ok(())
            }
        }
    };
    summary.interrupted = interrupted;
    drop(io);
    shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    result.map(|()| summary)
}

/// The node's publishers and flow-control subscriptions.
struct Io {
    odom: Out<OdometryMsg>,
    detections: Out<ObservationRangeBearing>,
    truth_pose: Out<PoseStamped>,
    truth_landmarks: Out<MarkerArray>,
    tf: Out<TFMessage>,
    /// `base_link` → sensor, for a mounted sensor only.
    tf_static: Option<Out<TFMessage>>,
    clock: Option<ClockPublisher>,
    pose_watches: Vec<StampWatch<PoseWithCovarianceStamped>>,
    state_watches: Vec<StampWatch<SlamState>>,
    services: StepServices,
}

impl Io {
    /// The newest stamp published (see [`StampWatch::only_up_to`]).
    fn published_up_to(&mut self, ns: i64) {
        for w in &mut self.pose_watches {
            w.only_up_to(ns);
        }
        for w in &mut self.state_watches {
            w.only_up_to(ns);
        }
    }

    fn pacing<'a>(&'a mut self, node: &'a Node, timeout: Option<Duration>) -> Pacing<'a> {
        Pacing {
            node,
            state_watches: &mut self.state_watches,
            pose_watches: &mut self.pose_watches,
            timeout,
        }
    }
}

fn build(
    node: &mut Node,
    args: &RosArgs,
    params: &SimNodeParams,
    sensor_cfg: &SensorConfig,
) -> Result<Io, RuntimeError> {
    let depth = params.qos_depth as usize;
    let sensor = qos::sensor_reliable(depth);
    let (p, t) = pubsub::create_publisher::<OdometryMsg>(node, args, "odom", &sensor)?;
    let odom = Out::new(p, t);
    let (p, t) = pubsub::create_publisher::<ObservationRangeBearing>(
        node,
        args,
        "landmark_detections",
        &sensor,
    )?;
    let detections = Out::new(p, t);
    let (p, t) = pubsub::create_publisher::<PoseStamped>(node, args, "ground_truth/pose", &sensor)?;
    let truth_pose = Out::new(p, t);
    let (p, t) = pubsub::create_publisher::<MarkerArray>(
        node,
        args,
        "ground_truth/landmarks",
        &qos::latched(),
    )?;
    let truth_landmarks = Out::new(p, t);
    let (p, t) = pubsub::create_publisher::<TFMessage>(node, args, "/tf", &qos::tf())?;
    let tf = Out::new(p, t);
    let tf_static = if sensor_cfg.mount.is_identity() {
        None
    } else {
        let (p, t) =
            pubsub::create_publisher::<TFMessage>(node, args, "/tf_static", &qos::tf_static())?;
        Some(Out::new(p, t))
    };
    let clock = if params.publish_clock {
        Some(ClockPublisher::new(node)?)
    } else {
        None
    };
    let pose_watches = StampWatch::subscribe(
        node,
        args,
        &params.flow_control.pose_topics,
        depth,
        |m: &PoseWithCovarianceStamped| m.header.stamp.to_nanos(),
    )?;
    let state_watches = StampWatch::subscribe(
        node,
        args,
        &params.flow_control.state_topics,
        depth,
        |m: &SlamState| m.header.stamp.to_nanos(),
    )?;
    let services = StepServices::create(node, args, params.start_paused)?;
    let mut io = Io {
        odom,
        detections,
        truth_pose,
        truth_landmarks,
        tf,
        tf_static,
        clock,
        pose_watches,
        state_watches,
        services,
    };
    io.published_up_to(i64::MIN);
    Ok(io)
}

#[allow(clippy::too_many_arguments)]
async fn simulate(
    node: &Node,
    io: &mut Io,
    rosout: &Rosout,
    params: &SimNodeParams,
    scenario: &NodeScenario,
    wait_for_flow_publishers: bool,
    mut sim: Simulator,
    clock: StepClock,
    frames: &Frames,
    progress: Option<&watch::Sender<SimProgress>>,
    summary: &mut SimRunSummary,
) -> Result<(), SimNodeError> {
    let warn = RateLimitedLog::per_second();
    let total = sim.total_steps();
    let cfg = sim.config().clone();
    let report = |p: SimProgress| {
        if let Some(tx) = progress {
            tx.send_replace(p);
        }
    };
    report(SimProgress {
        total_steps: total,
        ..SimProgress::default()
    });
    rosout.info(&format!(
        "scenario {} ({}), seed {}: {} steps of {} s, publishing {} and {}",
        scenario.name,
        scenario.source,
        sim.seed(),
        total,
        cfg.dt_s,
        io.odom.topic,
        io.detections.topic
    ));

    // Latched truth first: late subscribers get it whenever they join.
    let mut retries = 0;
    io.truth_landmarks
        .send(
            convert::truth_landmarks_msg(Time::ZERO, frames, sim.landmarks()),
            &mut retries,
            &warn,
            rosout,
        )
        .await?;

    // A mounted sensor's pose, latched too: detections in its frame need it.
    if let (Some(out), Some(msg)) = (
        &io.tf_static,
        convert::sensor_tf_static_msg(frames, &cfg.sensor),
    ) {
        out.send(msg, &mut retries, &warn, rosout).await?;
    }

    let match_timeout = secs(params.match_timeout_s);
    if params.min_subscribers > 0 {
        rosout.info(&format!(
            "waiting for {} subscriber(s) on {} and {}",
            params.min_subscribers, io.odom.topic, io.detections.topic
        ));
    }
    wait_for_subscribers(node, &io.odom, params.min_subscribers, match_timeout).await?;
    wait_for_subscribers(node, &io.detections, params.min_subscribers, match_timeout).await?;
    if let Some(out) = &io.tf_static {
        wait_for_subscribers(node, out, params.min_subscribers, match_timeout).await?;
    }
    if wait_for_flow_publishers {
        let forever = Duration::from_secs(365 * 24 * 3600);
        let t = match_timeout.unwrap_or(forever);
        for w in &io.pose_watches {
            pubsub::wait_for_publisher(node, &w.subscription, &w.topic, t).await?;
        }
        for w in &io.state_watches {
            pubsub::wait_for_publisher(node, &w.subscription, &w.topic, t).await?;
        }
    }

    let started = Instant::now();
    let mut dr = DeadReckoning::new(sim.initial_pose(), cfg.odometry_noise_std);
    let flow_timeout = secs(params.flow_control.timeout_s);
    let window = params.flow_control.window_steps;

    // Step 0: the time origin.
    let t0 = clock.stamp(0);
    if let Some(c) = &io.clock {
        let _ = c.publish(t0);
    }
    io.odom
        .send(
            convert::odometry_msg(t0, frames, &dr, 0.0, 0.0),
            &mut retries,
            &warn,
            rosout,
        )
        .await?;
    io.tf
        .send(
            convert::odom_tf_msg(t0, frames, &dr),
            &mut retries,
            &warn,
            rosout,
        )
        .await?;
    io.truth_pose
        .send(
            convert::truth_pose_msg(t0, frames, sim.initial_pose()),
            &mut retries,
            &warn,
            rosout,
        )
        .await?;

    let mut detections = 0u64;
    let mut last_scan_ns: Option<i64> = None;
    while let Some(step) = sim.step() {
        let k = sim.steps_done();
        let stamp = clock.stamp(k);
        // Paused (`~/pause`): held here until `~/step` or `~/resume`.
        let prediction_step = io.services.before(rosout).await;
        if params.speed > 0.0 {
            let due = started
                + io.services.gate.paused_total(Instant::now())
                + Duration::from_secs_f64(step.time_s / params.speed);
            tokio::time::sleep_until(due.into()).await;
        }
        // The previous scan must have been applied before any later input goes out: the
        // estimator applies inputs in stamp order and refuses a scan older than what it
        // already applied, and the two topics have no common order.
        let window_ns = (k > window).then(|| clock.stamp_ns(k - window));
        let waited = io
            .pacing(node, flow_timeout)
            .before_step(
                last_scan_ns.take(),
                window_ns,
                &mut summary.flow_control_timeouts,
                &warn,
                rosout,
            )
            .await;
        if waited {
            summary.flow_control_waits += 1;
        }
        if let Some(c) = &io.clock {
            let _ = c.publish(stamp);
        }
        dr.advance(&step.odometry);
        io.odom
            .send(
                convert::odometry_msg(
                    stamp,
                    frames,
                    &dr,
                    step.odometry.v_mps,
                    step.odometry.omega_radps,
                ),
                &mut retries,
                &warn,
                rosout,
            )
            .await?;
        io.published_up_to(stamp.to_nanos());
        if let Some(id) = prediction_step {
            io.services.published(
                id,
                format!(
                    "published the prediction: odom at t = {} s",
                    convert::format_stamp(stamp)
                ),
                rosout,
            );
        }
        if let Some(scan) = &step.scan {
            let observation_step = io.services.before(rosout).await;
            io.detections
                .send(
                    convert::detections_msg(stamp, frames, scan, &cfg.sensor),
                    &mut retries,
                    &warn,
                    rosout,
                )
                .await?;
            summary.scans += 1;
            detections += scan.detections.len() as u64;
            last_scan_ns = Some(stamp.to_nanos());
            if let Some(id) = observation_step {
                io.services.published(
                    id,
                    format!(
                        "published the observation: {} detections at t = {} s",
                        scan.detections.len(),
                        convert::format_stamp(stamp)
                    ),
                    rosout,
                );
            }
        }
        io.tf
            .send(
                convert::odom_tf_msg(stamp, frames, &dr),
                &mut retries,
                &warn,
                rosout,
            )
            .await?;
        io.truth_pose
            .send(
                convert::truth_pose_msg(stamp, frames, step.truth.pose),
                &mut retries,
                &warn,
                rosout,
            )
            .await?;
        summary.steps = k;
        summary.final_stamp = stamp;
        report(SimProgress {
            step: k,
            total_steps: total,
            time_s: step.time_s,
            detections,
            done: false,
        });
    }
    summary.detections = detections;

    // Wait until the estimators have consumed the last step.
    let last = clock.stamp_ns(summary.steps);
    let behind = io
        .pacing(node, flow_timeout)
        .after_run(last_scan_ns, last)
        .await;
    for topic in behind {
        summary.flow_control_timeouts += 1;
        rosout.warn(&format!(
            "{topic} did not report the last step (t = {} s)",
            convert::format_stamp(Time::from_nanos(last))
        ));
    }
    summary.publish_retries = retries;
    summary.wall_time_s = started.elapsed().as_secs_f64();
    report(SimProgress {
        step: summary.steps,
        total_steps: total,
        time_s: summary.steps as f64 * cfg.dt_s,
        detections,
        done: true,
    });
    rosout.info(&format!(
        "published {} steps, {} scans, {} detections in {:.2} s wall time",
        summary.steps, summary.scans, summary.detections, summary.wall_time_s
    ));
    Ok(())
}
