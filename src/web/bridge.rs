//! The view's DDS node: subscribes to the estimator's, the simulator's and the evaluator's
//! topics, feeds them to a [`ViewModel`], publishes the frames as JSON on a watch channel,
//! and carries the pages' commands to the simulator's `~/pause`, `~/resume` and `~/step`.
//!
//! Every subscription is reliable (the nodes publish reliably) with a deep enough history
//! that nothing is lost while the node is busy; the pages only ever get the latest frame,
//! so a slow browser never holds the DDS side back.

use std::future::Future;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use futures::StreamExt;
use msgs::ekf_slam_msgs::{EvaluationState, SlamState, UpdateDetails};
use msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::Odometry;
use msgs::std_srvs::{Trigger, TriggerRequest, TriggerResponse};
use msgs::visualization_msgs::MarkerArray;
use msgs::RosService;
use ros2_client::{Client, Context, Node, NodeOptions, ServiceMapping};
use ros_runtime::{names::to_ros2_name, pubsub, qos, shutdown, NodeIdentity, RuntimeError};
use tokio::sync::{mpsc, watch};

use super::frame::{RunInfo, ViewModel};
use super::play::{Command, GateClient, Service};

/// How often frames go out at most.
const FRAME_PERIOD: Duration = Duration::from_millis(50);

/// How long a simulator service call may take.
const CALL_TIMEOUT: Duration = Duration::from_secs(10);

/// The absolute topic names the view reads.
#[derive(Debug, Clone, PartialEq)]
pub struct Topics {
    /// `slam/state`.
    pub state: String,
    /// `slam/pose`.
    pub pose: String,
    /// `slam/update`.
    pub update: String,
    /// `evaluation`.
    pub evaluation: String,
    /// `odom`.
    pub odom: String,
    /// `landmark_detections`.
    pub detections: String,
    /// `ground_truth/pose`.
    pub truth_pose: String,
    /// `ground_truth/landmarks`.
    pub truth_landmarks: String,
}

impl Topics {
    /// The default names in namespace `ns` (`/` or `/robot1`).
    pub fn in_namespace(ns: &str) -> Topics {
        let base = ns.trim_end_matches('/');
        let t = |name: &str| format!("{base}/{name}");
        Topics {
            state: t("slam/state"),
            pose: t("slam/pose"),
            update: t("slam/update"),
            evaluation: t("evaluation"),
            odom: t("odom"),
            detections: t("landmark_detections"),
            truth_pose: t("ground_truth/pose"),
            truth_landmarks: t("ground_truth/landmarks"),
        }
    }
}

/// What the bridge attaches to.
#[derive(Debug, Clone)]
pub struct BridgeConfig {
    /// Topics to read.
    pub topics: Topics,
    /// The simulator node whose `~/pause`, `~/resume`, `~/step` the controls call.
    pub sim_node: String,
    /// Step length, s, when known.
    pub dt_s: Option<f64>,
    /// Steps of the run, when known.
    pub total_steps: Option<u64>,
    /// Sensing radius, m, when known (else from the detections messages).
    pub sensor_range_m: Option<f64>,
    /// Whether the simulator starts paused, when known.
    pub start_paused: Option<bool>,
    /// Shown on the page: where the view is attached.
    pub source: String,
    /// The demo's run, and where to ask for a new one with another seed: `None` when the
    /// view does not run the simulator itself.
    pub run: Option<(RunInfo, mpsc::Sender<u64>)>,
}

/// The bridge's ends for the web server.
#[derive(Debug, Clone)]
pub struct BridgeLink {
    /// The latest frame as JSON.
    pub frames: watch::Receiver<Arc<str>>,
    /// Commands from the pages.
    pub commands: mpsc::Sender<Command>,
    /// Pages connected (the server counts, the frame shows it).
    pub viewers: Arc<AtomicUsize>,
}

/// The bridge's own ends (see [`link`]).
pub struct BridgeEnds {
    pub(crate) frames: watch::Sender<Arc<str>>,
    pub(crate) commands: mpsc::Receiver<Command>,
    pub(crate) viewers: Arc<AtomicUsize>,
}

/// A connected pair of ends.
pub fn link() -> (BridgeLink, BridgeEnds) {
    let (ftx, frx) = watch::channel(Arc::<str>::from("{}"));
    let (ctx, crx) = mpsc::channel(64);
    let viewers = Arc::new(AtomicUsize::new(0));
    (
        BridgeLink {
            frames: frx,
            commands: ctx,
            viewers: viewers.clone(),
        },
        BridgeEnds {
            frames: ftx,
            commands: crx,
            viewers,
        },
    )
}

type TriggerClient = Client<TriggerRequest, TriggerResponse>;

/// A finished service call: `(success, message)`, or why there is none.
type CallResult = Result<(bool, String), String>;

fn create_client(node: &mut Node, service: &str) -> Result<TriggerClient, RuntimeError> {
    let name = to_ros2_name(service)?;
    let q = qos::default_qos();
    node.create_client::<TriggerRequest, TriggerResponse>(
        ServiceMapping::Enhanced,
        &name,
        &Trigger::type_name(),
        q.clone(),
        q,
    )
    .map_err(|source| RuntimeError::Create {
        what: format!("creating the client of {service}"),
        source,
    })
}

/// Runs the view's node `identity` on `context` until `stop` resolves. The ends stay the
/// caller's, so that another node (the demo's next run) can take them over.
pub async fn run_bridge(
    context: &Context,
    identity: NodeIdentity,
    cfg: BridgeConfig,
    ends: &mut BridgeEnds,
    stop: impl Future<Output = ()>,
) -> Result<(), RuntimeError> {
    let mut node = ros_runtime::context::create_node(context, &identity, NodeOptions::new())?;
    let spinner = tokio::spawn(
        node.spinner()
            .map_err(|e| RuntimeError::Node {
                node: identity.fully_qualified_name(),
                reason: format!("no spinner: {e}"),
            })?
            .spin(),
    );
    let result = serve(&mut node, cfg, ends, stop).await;
    shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    result
}

async fn serve(
    node: &mut Node,
    cfg: BridgeConfig,
    ends: &mut BridgeEnds,
    stop: impl Future<Output = ()>,
) -> Result<(), RuntimeError> {
    let t = &cfg.topics;
    let deep = qos::sensor_reliable(1000);
    let states = pubsub::create_subscription_absolute::<SlamState>(
        node,
        &t.state,
        &qos::transient_local(1),
    )?;
    let poses =
        pubsub::create_subscription_absolute::<PoseWithCovarianceStamped>(node, &t.pose, &deep)?;
    let updates = pubsub::create_subscription_absolute::<UpdateDetails>(node, &t.update, &deep)?;
    let evaluations =
        pubsub::create_subscription_absolute::<EvaluationState>(node, &t.evaluation, &deep)?;
    let odoms = pubsub::create_subscription_absolute::<Odometry>(node, &t.odom, &deep)?;
    let detections = pubsub::create_subscription_absolute::<ObservationRangeBearing>(
        node,
        &t.detections,
        &deep,
    )?;
    let truth_poses =
        pubsub::create_subscription_absolute::<PoseStamped>(node, &t.truth_pose, &deep)?;
    let truth_landmarks = pubsub::create_subscription_absolute::<MarkerArray>(
        node,
        &t.truth_landmarks,
        &qos::latched(),
    )?;
    let sim = cfg.sim_node.trim_end_matches('/');
    let client =
        |node: &mut Node, s: &str| create_client(node, &format!("{sim}/{s}")).map(Arc::new);
    let (pause, resume, step) = (
        client(node, "pause")?,
        client(node, "resume")?,
        client(node, "step")?,
    );
    let node = &*node;

    let mut model = ViewModel::new(cfg.dt_s, cfg.total_steps, cfg.source.clone());
    if let Some(r) = cfg.sensor_range_m {
        model.set_sensor_range(r);
    }
    if let Some((run, _)) = &cfg.run {
        model.set_run(*run);
    }
    let restart = cfg.run.as_ref().map(|(_, tx)| tx.clone());
    let mut gate = GateClient::new(cfg.start_paused);
    let BridgeEnds {
        frames,
        commands,
        viewers,
    } = ends;
    let (done_tx, mut done_rx) = mpsc::channel::<CallResult>(8);
    let call = |which: Option<Service>| {
        let Some(which) = which else { return };
        let c = match which {
            Service::Pause => pause.clone(),
            Service::Resume => resume.clone(),
            Service::Step => step.clone(),
        };
        let tx = done_tx.clone();
        tokio::spawn(async move {
            let r = tokio::time::timeout(
                CALL_TIMEOUT,
                c.async_call_service(TriggerRequest::default()),
            )
            .await;
            let r = match r {
                Ok(Ok(resp)) => Ok((resp.success, resp.message)),
                Ok(Err(e)) => Err(format!("the call failed: {e:?}")),
                Err(_) => Err(format!(
                    "no answer within {} s (has the simulator ended?)",
                    CALL_TIMEOUT.as_secs()
                )),
            };
            let _ = tx.send(r).await;
        });
    };

    let state_stream = states.async_stream();
    let pose_stream = poses.async_stream();
    let update_stream = updates.async_stream();
    let eval_stream = evaluations.async_stream();
    let odom_stream = odoms.async_stream();
    let det_stream = detections.async_stream();
    let truth_stream = truth_poses.async_stream();
    let truth_lm_stream = truth_landmarks.async_stream();
    futures::pin_mut!(
        state_stream,
        pose_stream,
        update_stream,
        eval_stream,
        odom_stream,
        det_stream,
        truth_stream,
        truth_lm_stream,
        stop
    );
    let mut tick = tokio::time::interval(FRAME_PERIOD);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        // The view's play: the next step goes when the previous one is answered and the
        // wall clock has caught up with it.
        let step_now = gate.play_ready(Instant::now());
        let due = gate.play_due();
        let play_timer = async {
            match due {
                Some(d) if !step_now => tokio::time::sleep_until(d.into()).await,
                _ => std::future::pending().await,
            }
        };
        tokio::select! {
            biased;
            _ = &mut stop => break,
            _ = step.wait_for_service(node), if !gate.controls.available => gate.attached(sim),
            Some(r) = done_rx.recv() => {
                let dt = model.dt_s().unwrap_or(0.1);
                call(gate.answered(r, dt, Instant::now()));
            }
            Some(cmd) = commands.recv() => match cmd {
                Command::Restart { seed } => {
                    if gate.restart(seed, restart.is_some()) {
                        let sent = restart.as_ref().is_some_and(|tx| tx.try_send(seed).is_ok());
                        if !sent {
                            gate.controls.status =
                                "the demo is not taking a new seed now; try again".into();
                        }
                    }
                }
                cmd => call(gate.command(cmd)),
            },
            _ = play_timer => {}
            _ = async {}, if step_now => call(gate.play_step(Instant::now())),
            Some(Ok((m, _))) = state_stream.next() => model.on_state(&m),
            Some(Ok((m, _))) = pose_stream.next() => model.on_pose(&m),
            Some(Ok((m, _))) = update_stream.next() => model.on_update(&m),
            Some(Ok((m, _))) = eval_stream.next() => model.on_evaluation(&m),
            Some(Ok((m, _))) = odom_stream.next() => model.on_odometry(&m),
            Some(Ok((m, _))) = det_stream.next() => model.on_detections(&m),
            Some(Ok((m, _))) = truth_stream.next() => model.on_truth_pose(&m),
            Some(Ok((m, _))) = truth_lm_stream.next() => model.on_truth_landmarks(&m),
            _ = tick.tick() => {
                model.set_controls(gate.controls.clone());
                model.set_viewers(viewers.load(Ordering::Relaxed));
                if model.changed() {
                    let f = model.take_frame();
                    match serde_json::to_string(&f) {
                        Ok(json) => { frames.send_replace(Arc::from(json)); }
                        Err(e) => log::warn!("view: a frame did not serialize: {e}"),
                    }
                }
            }
        }
    }
    Ok(())
}
