//! `ekf-slam demo`: the simulator node, EKF-SLAM, the odometry-only baseline and their
//! evaluators as ROS 2 nodes in one process, talking over DDS on a loopback-only domain.
//!
//! | node | namespace | what |
//! |---|---|---|
//! | `/sim_node` | `/` | [`sim_node::node::run_sim_node`]: `odom`, `landmark_detections`, ground truth, `/tf`, `/clock` |
//! | `/slam_node` | `/` | [`slam_node::node::spawn_slam_node`], the scenario's filter, `odometry_source: twist` |
//! | `/baseline/slam_node` | `/baseline` | the same in `mode: odometry_only`, subscribed to the simulator's `/odom` and `/landmark_detections` |
//! | `/evaluator`, `/baseline/evaluator` | `/`, `/baseline` | [`sim_node::node::run_evaluator_node`] on each estimator's `slam/pose` + `slam/state` |
//!
//! Every node has its own DDS participant, as separate processes would. The domain is
//! `--domain`, else `ROS_DOMAIN_ID` when set, else [`DEFAULT_DOMAIN_ID`]; the participants
//! only use the loopback interface. Simulated time (`/clock`, every stamp) runs at `--speed`
//! (1 = real time for RViz, 0 = as fast as the estimators go) and nothing is dropped: the
//! simulator waits for the subscribers before the first sample and paces itself on the
//! estimators' outputs ([`sim_node::node::sim`]). So the result is exactly that of
//! `ekf-slam run` on the same scenario and seed: the evaluators see the filters' own numbers
//! ([`sim_node::node::eval`]), and [`report`] turns them into the same report, table and
//! files. [`DemoOutcome::exact`] says whether every step's estimate arrived exactly.

mod cli;
pub mod dataset;
pub mod export;
pub mod fleet;
mod record;
pub mod report;
mod web;

pub use cli::{main, progress_line};

use std::path::PathBuf;
use std::time::{Duration, Instant};

use ros_runtime::{
    self as runtime, make_context, ContextSettings, LogLevel, NodeIdentity, RosArgs,
};
use sim_node::node::eval::{run_evaluator_node, EvalProgress, EvaluatorOutcome, EvaluatorSetup};
use sim_node::node::params::SimNodeParams;
use sim_node::node::scenario::NodeScenario;
use sim_node::node::sim::{run_sim_node, SimNodeSetup, SimProgress, SimRunSummary};
use sim_node::node::StateCadence;
use slam_node::node::{
    spawn_slam_node, SlamNodeError, SlamNodeOptions, SlamNodeSummary, SlamProgress, SpawnedSlamNode,
};
use tokio::sync::watch;

use crate::monte_carlo::MonteCarlo;
use crate::report::RunReport;
use crate::runner::Method;
use crate::scenario::{self, Scenario};

/// The DDS domain of the demo when neither `--domain` nor `ROS_DOMAIN_ID` is given.
pub const DEFAULT_DOMAIN_ID: u16 = 77;

/// Namespace of the odometry-only baseline.
pub const BASELINE_NAMESPACE: &str = "/baseline";

/// `ekf-slam demo` arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct DemoArgs {
    /// Scenario file, or a bare name looked up in config/scenarios/; a dataset scenario
    /// (config/datasets/) replays its recorded log instead of simulating.
    #[arg(default_value = "lab_yard")]
    pub scenario: String,
    /// Print only the JSON report object on stdout (the same object as `ekf-slam run --json`).
    #[arg(long)]
    pub json: bool,
    /// Simulated seconds per wall-clock second: 1 = real time (for RViz), 0 = as fast as
    /// the estimators go.
    #[arg(long, default_value_t = 0.0)]
    pub speed: f64,
    /// Simulator seed [default: the scenario's `seed`].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory for CSV, SVG and JSON files [default: out/demo/SCENARIO].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// DDS domain [default: ROS_DOMAIN_ID if set, else 77]. Always loopback-only.
    #[arg(long)]
    pub domain: Option<u16>,
    /// Log the nodes' info messages (default: warnings only).
    #[arg(long)]
    pub verbose: bool,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// More dataset scenarios, one robot each: all of them, the first included, are
    /// replayed at once on one domain, each robot's nodes in `/robotN` (N = the file's
    /// `dataset.robot`; see `ekf_slam::demo::fleet`).
    #[arg(value_name = "MORE_DATASET_SCENARIOS")]
    pub more: Vec<String>,
    /// Record every topic of the run into this rosbag2 bag directory (MCAP), like
    /// `ros2 bag record`: replay it with `ekf-slam play` or `ros2 bag play`, or run the
    /// estimator on it with `ekf-slam run SCENARIO --bag DIR`.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Serve the lab page on http://127.0.0.1:PORT while the demo runs: the simulator
    /// starts paused and the page plays, pauses and steps it; the page stays up after the
    /// run until Ctrl-C.
    #[arg(long)]
    pub web: bool,
    /// Port of `--web` (0 = any free port, printed at start).
    #[arg(long, default_value_t = crate::web::DEFAULT_PORT, requires = "web")]
    pub port: u16,
}

/// What [`run_demo`] runs.
#[derive(Debug, Clone)]
pub struct DemoConfig {
    /// The scenario.
    pub scenario: Scenario,
    /// The same scenario for the simulator node (from the same file text).
    pub node_scenario: NodeScenario,
    /// Simulator seed.
    pub seed: u64,
    /// Speed factor (0 = as fast as possible).
    pub speed: f64,
    /// DDS domain (loopback only).
    pub domain_id: u16,
    /// Extra `--ros-args` given to every node (e.g. `-r odom:=wheel_odom`); the baseline's
    /// and the evaluators' inputs follow the resolved names.
    pub ros_args: Vec<String>,
    /// Publish on `/rosout`.
    pub rosout: bool,
    /// Minimum level of the nodes' log messages.
    pub log_level: LogLevel,
    /// Give up if the run has not finished in this time.
    pub timeout: Duration,
    /// Record every topic into this bag directory (the demo's `record` module).
    pub record: Option<PathBuf>,
    /// Hold the simulator after its time origin until `~/step` or `~/resume` (a viewer
    /// drives it).
    pub start_paused: bool,
    /// Subscribers of `odom` and `landmark_detections` besides the estimators and the
    /// recorder that the simulator waits for (a viewer).
    pub extra_subscribers: u64,
}

impl DemoConfig {
    /// The demo of `scenario` (path or bare name) with its own seed, as fast as possible, on
    /// `domain_id`.
    pub fn new(scenario: &str, domain_id: u16) -> Result<DemoConfig, DemoError> {
        let path = scenario::resolve(scenario)?;
        let text =
            std::fs::read_to_string(&path).map_err(|source| scenario::ScenarioError::Io {
                file: path.clone(),
                source,
            })?;
        let parsed = Scenario::from_yaml_str(&path, &text)?;
        let node_scenario = sim_node::node::scenario::parse(&text, &path.display().to_string())
            .map_err(|e| DemoError::Setup(e.to_string()))?;
        Ok(DemoConfig {
            seed: parsed.seed,
            scenario: parsed,
            node_scenario,
            speed: 0.0,
            domain_id,
            ros_args: Vec::new(),
            rosout: false,
            log_level: LogLevel::Warn,
            timeout: Duration::from_secs(600),
            record: None,
            start_paused: false,
            extra_subscribers: 0,
        })
    }
}

/// Why the demo failed.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// The scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] scenario::ScenarioError),
    /// Setting up a node or the DDS participants failed.
    #[error("{0}")]
    Setup(String),
    /// A node failed while running.
    #[error("{node}: {reason}")]
    Node {
        /// Which node.
        node: String,
        /// What happened.
        reason: String,
    },
    /// The run did not finish in time.
    #[error("the demo did not finish within {0:?}")]
    Timeout(Duration),
    /// Interrupted (SIGINT/SIGTERM).
    #[error("interrupted")]
    Interrupted,
}

/// Live progress of the demo, for progress lines.
#[derive(Debug, Clone, Default)]
pub struct DemoProgress {
    /// The simulator.
    pub sim: SimProgress,
    /// The EKF-SLAM evaluator.
    pub slam: EvalProgress,
    /// The baseline's evaluator.
    pub baseline: EvalProgress,
}

/// Everything the demo produced.
#[derive(Debug, Clone)]
pub struct DemoOutcome {
    /// The report (`--json` object).
    pub report: RunReport,
    /// The single-run statistics and the run (for the table, CSV and plots).
    pub monte_carlo: MonteCarlo,
    /// The evaluators' own results (EKF-SLAM, baseline).
    pub evaluations: [EvaluatorOutcome; 2],
    /// The slam nodes' final states and counters (EKF-SLAM, baseline).
    pub slam_nodes: [SlamNodeSummary; 2],
    /// The simulator's counts.
    pub sim: SimRunSummary,
    /// The domain used.
    pub domain_id: u16,
    /// Wall time of the run (first sample to last evaluation), s.
    pub wall_time_s: f64,
    /// The bag written with [`DemoConfig::record`].
    pub bag: Option<rosbag::BagSummary>,
}

impl DemoOutcome {
    /// Every step of both estimators arrived, exactly, and no node dropped an input.
    pub fn exact(&self) -> bool {
        self.evaluations.iter().all(|e| e.exact)
            && self.slam_nodes.iter().all(|s| {
                s.counters.dropped_total() == 0
                    && s.counters.applied_without_odometry == 0
                    && s.pending_at_shutdown == 0
            })
            && self.sim.flow_control_timeouts == 0
    }
}

/// The odometry-only baseline's remapping: its own namespace (`namespace`), and the inputs
/// of the EKF-SLAM node (`odom`, `detections`: resolved topic names).
pub(crate) fn baseline_args(
    namespace: &str,
    odom: &str,
    detections: &str,
) -> Result<RosArgs, DemoError> {
    args_of(
        &[
            "-r",
            &format!("__ns:={namespace}"),
            "-r",
            &format!("odom:={odom}"),
            "-r",
            &format!("landmark_detections:={detections}"),
        ],
        &[],
    )
}

fn args_of(list: &[&str], extra: &[String]) -> Result<RosArgs, DemoError> {
    let mut all: Vec<String> = vec!["--ros-args".into()];
    all.extend(extra.iter().cloned());
    all.extend(list.iter().map(|s| s.to_string()));
    RosArgs::parse(all).map_err(|e| DemoError::Setup(format!("ROS arguments: {e}")))
}

fn context(domain: u16) -> Result<ros2_client::Context, DemoError> {
    make_context(&ContextSettings::localhost(domain)).map_err(|e| DemoError::Setup(e.to_string()))
}

/// The slam node of `method` as the demo runs it: the scenario's filter, its initial pose,
/// the simulator's twist and sensor noise, a state after every scan. `ekf-slam run --bag`
/// runs the node's logic with these same options.
pub fn slam_node_options(
    scenario: &Scenario,
    method: Method,
    initial_pose: [f64; 3],
    args: RosArgs,
    publish_tf: bool,
) -> Result<SlamNodeOptions, DemoError> {
    // slam_node takes a mounted sensor's pose from the simulator's /tf_static, the frame
    // its detections are stamped in; a mount in its parameters would only be ignored.
    let mut filter = method.filter_config(&scenario.filter);
    filter.sensor_mount = Default::default();
    filter_node_options(&filter, initial_pose, args, publish_tf)
}

/// The slam node running `filter` as the demo runs it (see [`slam_node_options`]).
pub fn filter_node_options(
    filter: &slam_node::FilterConfig,
    initial_pose: [f64; 3],
    args: RosArgs,
    publish_tf: bool,
) -> Result<SlamNodeOptions, DemoError> {
    let param_err = |e: serde_yaml_ng::Error| DemoError::Setup(format!("slam_node parameter: {e}"));
    SlamNodeOptions::new(args)
        .with_filter_config(filter)
        .with_param("initial_pose", initial_pose)
        .map_err(param_err)?
        // The offline runner feeds (v·dt, ω·dt) and the filter's own sensor noise.
        .with_param("odometry_source", "twist")
        .map_err(param_err)?
        .with_param("sensor_noise_override", filter.observation_noise_std)
        .map_err(param_err)?
        .with_param("use_sim_time", true)
        .map_err(param_err)?
        // A state after every scan: the evaluator and the simulator's flow control use it.
        .with_param("map_publish_rate_hz", 0.0)
        .map_err(param_err)?
        .with_param("publish_tf", publish_tf)
        .map_err(param_err)?
        .with_param("diagnostics_period_s", 0.0)
        .map_err(param_err)?
        // Deterministic: every simulated message reaches the filter, as offline.
        .with_param("input_reliability", "reliable")
        .map_err(param_err)
}

fn start_slam(
    cfg: &DemoConfig,
    method: Method,
    args: RosArgs,
    publish_tf: bool,
) -> Result<SpawnedSlamNode, DemoError> {
    let pose = cfg.node_scenario.simulation.initial_pose;
    let mut options = slam_node_options(
        &cfg.scenario,
        method,
        [pose.x_m, pose.y_m, pose.theta_rad],
        args,
        publish_tf,
    )?;
    options.enable_rosout = cfg.rosout;
    Ok(spawn_slam_node(context(cfg.domain_id)?, options))
}

async fn ready(rx: &mut watch::Receiver<SlamProgress>, timeout: Duration) -> Option<SlamProgress> {
    let r = tokio::time::timeout(timeout, rx.wait_for(|p| p.ready)).await;
    match r {
        Ok(Ok(p)) => Some(p.clone()),
        _ => None,
    }
}

/// Runs the demo; `on_progress` is called whenever the simulator or an evaluator advanced
/// (at most every 100 ms). Stops early when `stop` resolves.
pub async fn run_demo(
    cfg: &DemoConfig,
    on_progress: impl Fn(&DemoProgress),
    stop: impl std::future::Future<Output = ()>,
) -> Result<DemoOutcome, DemoError> {
    let deadline = Instant::now() + cfg.timeout;
    let setup_timeout = Duration::from_secs(60);
    let node_err = |node: &str| {
        let node = node.to_owned();
        move |reason: String| DemoError::Node {
            node: node.clone(),
            reason,
        }
    };

    // Estimators first: their resolved topics tell everyone else where to listen.
    let slam_args = args_of(&[], &cfg.ros_args)?;
    let mut slam = start_slam(cfg, Method::EkfSlam, slam_args, true)?;
    let slam_ready = ready(&mut slam.progress, setup_timeout).await;
    let sim_id = NodeIdentity::new("sim_node", "/").map_err(|e| DemoError::Setup(e.to_string()))?;
    let sim_args = args_of(&[], &cfg.ros_args)?;
    let resolve = |topic: &str| {
        sim_args
            .resolve_topic(&sim_id, topic)
            .map_err(|e| DemoError::Setup(e.to_string()))
    };
    let (odom, detections) = (resolve("odom")?, resolve("landmark_detections")?);
    let baseline_args = baseline_args(BASELINE_NAMESPACE, &odom, &detections)?;
    let mut baseline = start_slam(cfg, Method::OdometryOnly, baseline_args, false)?;
    let baseline_ready = ready(&mut baseline.progress, setup_timeout).await;
    let (Some(slam_ready), Some(baseline_ready)) = (slam_ready, baseline_ready) else {
        let _ = slam.stop.send(());
        let _ = baseline.stop.send(());
        let mut why = Vec::new();
        for (name, h) in [
            ("/slam_node", slam.task),
            ("/baseline/slam_node", baseline.task),
        ] {
            if let Ok(Err(e)) = h.await {
                why.push(format!("{name}: {e}"));
            }
        }
        return Err(DemoError::Setup(format!(
            "the slam nodes did not start: {}",
            why.join("; ")
        )));
    };

    // Evaluators, subscribed to the estimators' resolved outputs.
    let (sim_done_tx, sim_done_rx) = watch::channel(false);
    let (stop_all_tx, stop_all_rx) = watch::channel(false);
    let wait_true = |mut rx: watch::Receiver<bool>| async move {
        let _ = rx.wait_for(|v| *v).await;
    };
    let mut eval_progress = Vec::new();
    let mut evaluators = Vec::new();
    for (method, ns, p) in [
        (Method::EkfSlam, "/", &slam_ready),
        (Method::OdometryOnly, BASELINE_NAMESPACE, &baseline_ready),
    ] {
        let id = NodeIdentity::new("evaluator", ns).map_err(|e| DemoError::Setup(e.to_string()))?;
        let mut setup =
            EvaluatorSetup::new(id, cfg.node_scenario.clone(), cfg.seed, method.as_str());
        setup.args = args_of(
            &[
                "-r",
                &format!("slam/pose:={}", p.topics.pose),
                "-r",
                &format!("slam/state:={}", p.topics.state),
                "-r",
                &format!("slam/associations:={}", p.topics.associations),
            ],
            &[],
        )?;
        setup.options = ros2_client::NodeOptions::new().enable_rosout(cfg.rosout);
        setup.reobservations_fused = method == Method::EkfSlam;
        setup.cadence = StateCadence::PerScan;
        setup.log_level = Some(cfg.log_level);
        setup.log_summary = false;
        setup.wait_for_publishers = Some(setup_timeout);
        setup.associations = true;
        setup.drain_timeout = Duration::from_secs(20);
        let (tx, rx) = watch::channel(EvalProgress::default());
        setup.progress = Some(tx);
        eval_progress.push(rx);
        let context = context(cfg.domain_id)?;
        let done = wait_true(sim_done_rx.clone());
        let stop = wait_true(stop_all_rx.clone());
        evaluators.push(tokio::spawn(async move {
            let r = run_evaluator_node(&context, setup, done, stop)
                .await
                .map_err(|e| e.to_string());
            drop(context);
            r
        }));
    }
    for rx in &mut eval_progress {
        let ok = tokio::time::timeout(setup_timeout, rx.wait_for(|p| p.ready)).await;
        if !matches!(ok, Ok(Ok(_))) {
            let _ = stop_all_tx.send(true);
            let _ = slam.stop.send(());
            let _ = baseline.stop.send(());
            return Err(DemoError::Setup(
                "an evaluator did not see the estimator's slam/pose and slam/state".into(),
            ));
        }
    }
    // Discovery is not symmetric: an evaluator can see a slam node's slam/associations
    // writer before that writer has matched the evaluator, and the writer publishes only to
    // matched readers. Every scan's decisions must reach the evaluator, so the data waits.
    for rx in [&mut slam.progress, &mut baseline.progress] {
        let ok =
            tokio::time::timeout(setup_timeout, rx.wait_for(|p| p.associations_readers > 0)).await;
        if !matches!(ok, Ok(Ok(_))) {
            let _ = stop_all_tx.send(true);
            let _ = slam.stop.send(());
            let _ = baseline.stop.send(());
            return Err(DemoError::Setup(
                "a slam node's slam/associations never matched its evaluator".into(),
            ));
        }
    }
    let recorder = match &cfg.record {
        Some(dir) => {
            let topics = record::topics(&resolve, [&slam_ready.topics, &baseline_ready.topics])?;
            Some(record::DemoRecorder::start(cfg.domain_id, dir, &topics)?)
        }
        None => None,
    };
    // Discovery is symmetric but not simultaneous: give the estimators' writers a moment
    // to learn about the evaluators' readers before the first sample exists.
    tokio::time::sleep(Duration::from_millis(300)).await;

    // The simulator: waits for both estimators' subscriptions and paces on their outputs.
    let mut params = SimNodeParams {
        scenario: cfg.node_scenario.source.clone(),
        seed: i64::try_from(cfg.seed).map_err(|_| DemoError::Setup("seed too large".into()))?,
        speed: cfg.speed,
        // Both estimators, the recorder and a viewer.
        min_subscribers: if recorder.is_some() { 3 } else { 2 } + cfg.extra_subscribers,
        start_paused: cfg.start_paused,
        exit_when_done: true,
        linger_s: 0.2,
        evaluate: false,
        ..SimNodeParams::default()
    };
    params.flow_control.pose_topics = vec![
        slam_ready.topics.pose.clone(),
        baseline_ready.topics.pose.clone(),
    ];
    params.flow_control.state_topics = vec![
        slam_ready.topics.state.clone(),
        baseline_ready.topics.state.clone(),
    ];
    let mut setup = SimNodeSetup::new(sim_id, params, cfg.node_scenario.clone());
    setup.args = sim_args.clone();
    setup.options = ros2_client::NodeOptions::new().enable_rosout(cfg.rosout);
    setup.log_level = Some(cfg.log_level);
    setup.wait_for_flow_publishers = true;
    let (sim_tx, sim_rx) = watch::channel(SimProgress::default());
    setup.progress = Some(sim_tx);
    let sim_context = context(cfg.domain_id)?;
    let sim_stop = wait_true(stop_all_rx.clone());
    let sim_task = tokio::spawn(async move {
        let r = run_sim_node(&sim_context, setup, sim_stop)
            .await
            .map_err(|e| e.to_string());
        drop(sim_context);
        r
    });
    let started = Instant::now();

    // Progress until the simulator and both evaluators are done; any node ending early
    // ends the demo at once.
    let snapshot = |sim_rx: &watch::Receiver<SimProgress>| DemoProgress {
        sim: *sim_rx.borrow(),
        slam: *eval_progress[0].borrow(),
        baseline: *eval_progress[1].borrow(),
    };
    let mut sim_task = Some(sim_task);
    let mut slam_task = Some(slam.task);
    let mut baseline_task = Some(baseline.task);
    let (mut slam_stop, mut baseline_stop) = (Some(slam.stop), Some(baseline.stop));
    let mut sim_summary = None;
    tokio::pin!(stop);
    let mut tick = tokio::time::interval(Duration::from_millis(100));
    let mut interrupted = false;
    let mut failure: Option<DemoError> = None;
    let join_err =
        |name: &str, r: Result<Result<SlamNodeSummary, SlamNodeError>, tokio::task::JoinError>| {
            let reason = match r {
                Ok(Ok(_)) => "stopped before the end of the run".to_owned(),
                Ok(Err(e)) => e.to_string(),
                Err(e) => e.to_string(),
            };
            DemoError::Node {
                node: name.to_owned(),
                reason,
            }
        };
    loop {
        let now = snapshot(&sim_rx);
        on_progress(&now);
        if now.sim.done && !*sim_done_rx.borrow() {
            let _ = sim_done_tx.send(true);
        }
        if sim_summary.is_some() && now.slam.done && now.baseline.done {
            break;
        }
        if Instant::now() >= deadline {
            failure = Some(DemoError::Timeout(cfg.timeout));
            break;
        }
        tokio::select! {
            _ = &mut stop => { interrupted = true; break; }
            _ = tick.tick() => {}
            r = async { sim_task.as_mut().expect("checked").await }, if sim_task.is_some() => {
                sim_task = None;
                match r.map_err(|e| e.to_string()).and_then(|r| r) {
                    Ok(summary) => {
                        let _ = sim_done_tx.send(true);
                        sim_summary = Some(summary);
                    }
                    Err(e) => {
                        failure = Some(node_err("/sim_node")(e));
                        break;
                    }
                }
            }
            r = async { slam_task.as_mut().expect("checked").await }, if slam_task.is_some() => {
                slam_task = None;
                failure = Some(join_err("/slam_node", r));
                break;
            }
            r = async { baseline_task.as_mut().expect("checked").await }, if baseline_task.is_some() => {
                baseline_task = None;
                failure = Some(join_err("/baseline/slam_node", r));
                break;
            }
        }
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    if interrupted || failure.is_some() {
        // Stop everything and let the nodes leave the graph cleanly.
        let _ = stop_all_tx.send(true);
        for s in [slam_stop.take(), baseline_stop.take()]
            .into_iter()
            .flatten()
        {
            let _ = s.send(());
        }
        let grace = Duration::from_secs(5);
        for e in evaluators {
            let _ = tokio::time::timeout(grace, e).await;
        }
        for t in [sim_task.take()].into_iter().flatten() {
            let _ = tokio::time::timeout(grace, t).await;
        }
        for t in [slam_task.take(), baseline_task.take()]
            .into_iter()
            .flatten()
        {
            let _ = tokio::time::timeout(grace, t).await;
        }
        return Err(failure.unwrap_or(DemoError::Interrupted));
    }
    let mut outcomes = Vec::new();
    for (name, e) in ["/evaluator", "/baseline/evaluator"].iter().zip(evaluators) {
        outcomes.push(
            e.await
                .map_err(|e| e.to_string())
                .and_then(|r| r)
                .map_err(node_err(name))?,
        );
    }
    for s in [slam_stop.take(), baseline_stop.take()]
        .into_iter()
        .flatten()
    {
        let _ = s.send(());
    }
    let mut summaries = Vec::new();
    for (name, h) in [
        ("/slam_node", slam_task),
        ("/baseline/slam_node", baseline_task),
    ] {
        let h = h.expect("still running");
        summaries.push(
            h.await
                .map_err(|e| e.to_string())
                .and_then(|r| r.map_err(|e| e.to_string()))
                .map_err(node_err(name))?,
        );
    }
    let bag = match recorder {
        Some(r) => Some(r.finish().await?),
        None => None,
    };
    let [slam_eval, baseline_eval]: [EvaluatorOutcome; 2] =
        outcomes.try_into().expect("two evaluators");
    let sim = sim_node::Simulator::new(&cfg.node_scenario.simulation, cfg.seed)
        .map_err(|e| DemoError::Setup(e.to_string()))?;
    let run = report::run_result(
        &cfg.scenario.name,
        cfg.seed,
        sim.initial_pose(),
        sim.landmarks().to_vec(),
        &slam_eval,
        &baseline_eval,
    );
    let monte_carlo = crate::monte_carlo::of_single_run(run);
    Ok(DemoOutcome {
        report: RunReport::from_monte_carlo(&monte_carlo),
        monte_carlo,
        evaluations: [slam_eval, baseline_eval],
        slam_nodes: summaries.try_into().expect("two slam nodes"),
        sim: sim_summary.expect("the simulator finished"),
        domain_id: cfg.domain_id,
        wall_time_s,
        bag,
    })
}

/// The domain: `--domain`, else `ROS_DOMAIN_ID` when set and not empty, else
/// [`DEFAULT_DOMAIN_ID`].
pub fn demo_domain(arg: Option<u16>) -> Result<u16, DemoError> {
    if let Some(d) = arg {
        if d > runtime::context::MAX_DOMAIN_ID {
            return Err(DemoError::Setup(format!(
                "--domain {d}: ROS 2 domain IDs are 0..={}",
                runtime::context::MAX_DOMAIN_ID
            )));
        }
        return Ok(d);
    }
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => {
            runtime::context::parse_domain_id(Some(&v)).map_err(|e| DemoError::Setup(e.to_string()))
        }
        _ => Ok(DEFAULT_DOMAIN_ID),
    }
}
