//! The dataset replay node: a recorded robot log ([`crate::dataset`]) published as the
//! simulator node publishes a simulated run, so that an unchanged slam node runs on it.
//!
//! Each step of [`DatasetSource`] is one `odom` message stamped with the dataset's own
//! clock (`twist` = the command in effect over the step, `pose` = its dead reckoning), then,
//! when a camera frame ends the step and some of its landmark detections pass the
//! image-edge gate, one `landmark_detections` message with the same stamp and those
//! detections (ID = the barcode's subject). `/clock` carries the stamp before the step's
//! messages and `/tf` the dead reckoning after them. A first `odom` at the window's start
//! (zero twist) gives the estimators their time origin.
//!
//! That sequence is plain data, [`sequence::ReplayMessages`] (no DDS, no async): this node
//! adds the pacing and publishes it, and a bag export writes the same frames.
//!
//! Topics, QoS, the wait for subscribers and the flow control on the estimators'
//! `slam/state` and `slam/pose` are the simulator node's ([`super::sim`]): nothing is
//! dropped and every subscriber sees the same messages in the same order, so the estimate
//! equals that of the offline run on the same log.

use std::collections::VecDeque;
use std::future::Future;
use std::time::{Duration, Instant};

use msgs::ekf_slam_msgs::SlamState;
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry as OdometryMsg;
use msgs::tf2_msgs::TFMessage;
use ros2_client::{Context, Node, NodeOptions};
use ros_runtime::clock::ClockPublisher;
use ros_runtime::logging::{RateLimitedLog, Rosout};
use ros_runtime::{pubsub, qos, shutdown, LogLevel, NodeIdentity, RosArgs, RuntimeError};
use tokio::sync::watch;

use super::convert::{self, Frames};
use super::params::SimNodeParams;
use super::sim::flow::{secs, wait_for_subscribers, Out, Pacing, StampWatch};
use super::sim::{SimNodeError, SimProgress, SimRunSummary};
use crate::config::{OdometryNoiseStd, SensorNoiseStd};
use crate::dataset::{DatasetSource, RobotLog, TimeWindow};

pub mod sequence;

pub use sequence::{ReplayFrame, ReplayMessage, ReplayMessages};

/// The recorded run to publish.
#[derive(Debug, Clone)]
pub struct ReplayInput {
    /// The robot's log.
    pub log: RobotLog,
    /// The window replayed.
    pub window: TimeWindow,
    /// Detections with a larger `|bearing|` are not published (the image-edge gate).
    pub max_abs_bearing_rad: Option<f64>,
    /// σ of the commands, for the covariance of the dead reckoning in `odom`.
    pub odometry_noise_std: OdometryNoiseStd,
    /// σ of the detections, published in `landmark_detections`.
    pub sensor_noise_std: SensorNoiseStd,
}

/// Everything [`run_replay_node`] needs besides the DDS context. Of the parameters, the
/// publishing and flow-control ones apply (`scenario`, `seed` and `evaluate` do not).
pub struct ReplaySetup {
    /// Remapping rules.
    pub args: RosArgs,
    /// The node's name and namespace.
    pub identity: NodeIdentity,
    /// Node options.
    pub options: NodeOptions,
    /// Parameters.
    pub params: SimNodeParams,
    /// The log.
    pub input: ReplayInput,
    /// Minimum rosout level.
    pub log_level: Option<LogLevel>,
    /// Wait for a publisher on every flow-control topic before the first sample.
    pub wait_for_flow_publishers: bool,
    /// Where to report progress.
    pub progress: Option<watch::Sender<SimProgress>>,
}

struct Io {
    odom: Out<OdometryMsg>,
    detections: Out<ObservationRangeBearing>,
    tf: Out<TFMessage>,
    clock: Option<ClockPublisher>,
    pose_watches: Vec<StampWatch<PoseWithCovarianceStamped>>,
    state_watches: Vec<StampWatch<SlamState>>,
}

impl Io {
    fn build(node: &mut Node, args: &RosArgs, params: &SimNodeParams) -> Result<Io, RuntimeError> {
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
        let (p, t) = pubsub::create_publisher::<TFMessage>(node, args, "/tf", &qos::tf())?;
        let tf = Out::new(p, t);
        let clock = if params.publish_clock {
            Some(ClockPublisher::new(node)?)
        } else {
            None
        };
        let fc = &params.flow_control;
        Ok(Io {
            odom,
            detections,
            tf,
            clock,
            pose_watches: StampWatch::subscribe(
                node,
                args,
                &fc.pose_topics,
                depth,
                |m: &PoseWithCovarianceStamped| m.header.stamp.to_nanos(),
            )?,
            state_watches: StampWatch::subscribe(
                node,
                args,
                &fc.state_topics,
                depth,
                |m: &SlamState| m.header.stamp.to_nanos(),
            )?,
        })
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

/// Runs the replay node until the log's window is published and consumed (then lingers
/// `linger_s`, or, unless `exit_when_done`, waits for `stop`), or until `stop` resolves.
pub async fn run_replay_node(
    context: &Context,
    setup: ReplaySetup,
    stop: impl Future<Output = ()>,
) -> Result<SimRunSummary, SimNodeError> {
    let ReplaySetup {
        args,
        identity,
        options,
        params,
        input,
        log_level,
        wait_for_flow_publishers,
        progress,
    } = setup;
    params.validate().map_err(SimNodeError::Config)?;
    let config = |e: crate::dataset::DatasetError| SimNodeError::Config(e.to_string());
    DatasetSource::new(&input.log, input.window).map_err(config)?;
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
    let mut io = match Io::build(&mut node, &args, &params) {
        Ok(io) => io,
        Err(e) => {
            shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
            return Err(e.into());
        }
    };
    let mut summary = SimRunSummary::default();
    let mut interrupted = false;
    let result = {
        let work = replay(
            &node,
            &mut io,
            &rosout,
            &params,
            &input,
            wait_for_flow_publishers,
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
                    stop.await;
                }
                Ok(())
            }
            Some(Err(e)) => Err(e),
            None => {
                interrupted = true;
                Ok(())
            }
        }
    };
    summary.interrupted = interrupted;
    drop(io);
    shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    result.map(|()| summary)
}

#[allow(clippy::too_many_arguments)]
async fn replay(
    node: &Node,
    io: &mut Io,
    rosout: &Rosout,
    params: &SimNodeParams,
    input: &ReplayInput,
    wait_for_flow_publishers: bool,
    progress: Option<&watch::Sender<SimProgress>>,
    summary: &mut SimRunSummary,
) -> Result<(), SimNodeError> {
    let warn = RateLimitedLog::per_second();
    let frames: Frames = params.frames.to_frames();
    let sequence =
        ReplayMessages::new(input, frames).map_err(|e| SimNodeError::Config(e.to_string()))?;
    let start_ns = sequence.start_ns();
    let total = sequence.total_steps();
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
        "robot {} log: {total} steps, publishing {} and {}",
        input.log.robot, io.odom.topic, io.detections.topic
    ));

    let match_timeout = secs(params.match_timeout_s);
    wait_for_subscribers(node, &io.odom, params.min_subscribers, match_timeout).await?;
    wait_for_subscribers(node, &io.detections, params.min_subscribers, match_timeout).await?;
    if wait_for_flow_publishers {
        let t = match_timeout.unwrap_or(Duration::from_secs(365 * 24 * 3600));
        for w in &io.pose_watches {
            pubsub::wait_for_publisher(node, &w.subscription, &w.topic, t).await?;
        }
        for w in &io.state_watches {
            pubsub::wait_for_publisher(node, &w.subscription, &w.topic, t).await?;
        }
    }

    let started = Instant::now();
    let mut retries = 0;
    let flow_timeout = secs(params.flow_control.timeout_s);
    let window = params.flow_control.window_steps as usize;
    // Stamps of the last `window` steps, for the pose flow control.
    let mut recent: VecDeque<i64> = VecDeque::with_capacity(window + 1);

    let mut detections = 0u64;
    let mut last_scan_ns: Option<i64> = None;
    for frame in sequence {
        let k = frame.step;
        let stamp_ns = frame.stamp.to_nanos();
        if k > 0 {
            // The origin goes out at once; every step waits for its time and the estimators.
            if params.speed > 0.0 {
                let due = started + Duration::from_secs_f64(frame.time_s / params.speed);
                tokio::time::sleep_until(due.into()).await;
            }
            let window_ns = (recent.len() > window).then(|| recent[recent.len() - 1 - window]);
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
        }
        for message in frame.messages() {
            match message {
                ReplayMessage::Clock(t) => {
                    if let Some(c) = &io.clock {
                        let _ = c.publish(t);
                    }
                }
                ReplayMessage::Odometry(m) => {
                    io.odom.send(m.clone(), &mut retries, &warn, rosout).await?;
                }
                ReplayMessage::Detections(m) => {
                    io.detections
                        .send(m.clone(), &mut retries, &warn, rosout)
                        .await?;
                    summary.scans += 1;
                    detections += m.sensed_data.len() as u64;
                    last_scan_ns = Some(stamp_ns);
                }
                ReplayMessage::Tf(m) => {
                    io.tf.send(m.clone(), &mut retries, &warn, rosout).await?;
                }
            }
        }
        recent.push_back(stamp_ns);
        if k == 0 {
            continue;
        }
        if recent.len() > window + 1 {
            recent.pop_front();
        }
        summary.steps = k;
        summary.final_stamp = frame.stamp;
        report(SimProgress {
            step: k,
            total_steps: total,
            time_s: frame.time_s,
            detections,
            done: false,
        });
    }
    summary.detections = detections;
    let last = summary.final_stamp.to_nanos();
    let behind = io
        .pacing(node, flow_timeout)
        .after_run(last_scan_ns, last)
        .await;
    for topic in behind {
        summary.flow_control_timeouts += 1;
        rosout.warn(&format!(
            "{topic} did not report the last step (t = {} s)",
            convert::format_stamp(summary.final_stamp)
        ));
    }
    summary.publish_retries = retries;
    summary.wall_time_s = started.elapsed().as_secs_f64();
    report(SimProgress {
        step: summary.steps,
        total_steps: total,
        time_s: (last - start_ns) as f64 / 1e9,
        detections,
        done: true,
    });
    rosout.info(&format!(
        "published {} steps, {} scans, {} detections in {:.2} s wall time",
        summary.steps, summary.scans, summary.detections, summary.wall_time_s
    ));
    Ok(())
}
