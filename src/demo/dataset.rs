//! `ekf-slam demo DATASET_SCENARIO`: a recorded robot log replayed over DDS
//! ([`sim_node::node::replay`]) to EKF-SLAM and the odometry-only baseline (the same slam
//! nodes as the simulator demo), each followed by a collector of its `slam/associations`
//! and `slam/state`; the collected outcomes are booked by the offline run's own
//! [`TrackBuilder`] and scored by its report ([`DatasetReport`]).
//!
//! | node | namespace | what |
//! |---|---|---|
//! | `/dataset_player` | `/` | [`run_replay_node`]: `odom`, `landmark_detections`, `/tf`, `/clock` with the log's stamps |
//! | `/slam_node`, `/baseline/slam_node` | `/`, `/baseline` | the scenario's filter, initial pose 0 (the map frame is the robot's start) |
//! | `/evaluator`, `/baseline/evaluator` | `/`, `/baseline` | collect each estimator's outputs |
//!
//! The replay waits for both estimators and paces on their outputs, so every scan update
//! is the offline one: the report equals that of `ekf-slam run` on the same file, except
//! the wall-clock `run_time_s` (here the time of the whole replay).
//!
//! In a fleet ([`super::fleet`]) the same nodes run in the robot's namespace
//! ([`DatasetDemoConfig::namespace`], [`robot_ros_args`]), with the baseline offline.

use std::collections::{BTreeMap, HashSet};
use std::time::{Duration, Instant};

use futures::StreamExt;
use msgs::ekf_slam_msgs::{Associations, SlamState};
use ros_runtime::{pubsub, qos, LogLevel, NodeIdentity};
use sim_node::config::{OdometryNoiseStd, SensorNoiseStd};
use sim_node::dataset::DatasetSource;
use sim_node::node::params::SimNodeParams;
use sim_node::node::replay::{run_replay_node, ReplayInput, ReplaySetup};
use sim_node::node::sim::SimRunSummary;
use slam_node::node::{spawn_slam_node, SlamNodeSummary, SlamNodeTopics, SpawnedSlamNode};
use tokio::sync::watch;

use super::{
    args_of, baseline_args, context, filter_node_options, ready, DemoError, BASELINE_NAMESPACE,
};
use crate::dataset_run::report::DatasetReport;
use crate::dataset_run::track::BatchInnovation;
use crate::dataset_run::{
    DatasetInput, DatasetRun, DatasetScenario, DatasetTrack, DetectionFate, ScanUpdate,
    TrackBuilder,
};
use crate::runner::Method;

/// What [`run_dataset_demo`] runs.
#[derive(Debug, Clone)]
pub struct DatasetDemoConfig {
    /// The scenario.
    pub scenario: DatasetScenario,
    /// Its log, survey corrected.
    pub input: DatasetInput,
    /// Log-time seconds per wall-clock second (0 = as fast as the estimators go).
    pub speed: f64,
    /// DDS domain (loopback only).
    pub domain_id: u16,
    /// Minimum level of the nodes' log messages.
    pub log_level: LogLevel,
    /// Give up after this long.
    pub timeout: Duration,
    /// Namespace of the robot's nodes: `/` for one robot, `/robotN` in a fleet
    /// ([`super::fleet`]). A namespaced robot has its own `/tf` (see [`robot_ros_args`])
    /// and no `/clock`: lockstep players of several robots run at their own paces, so one
    /// shared clock would jump back and forth between their stamps.
    pub namespace: String,
    /// Run the odometry-only baseline as a slam node over DDS; otherwise its track is the
    /// offline run's (a fleet keeps to one slam node per robot).
    pub baseline_over_dds: bool,
}

impl DatasetDemoConfig {
    /// The demo of the dataset scenario file `path` on `domain_id`, as fast as possible.
    pub fn load(path: &std::path::Path, domain_id: u16) -> Result<DatasetDemoConfig, DemoError> {
        let scenario = DatasetScenario::load(path)?;
        let input = DatasetInput::load(&scenario.dataset)
            .map_err(|e| DemoError::Setup(format!("{}: {e}", path.display())))?;
        Ok(DatasetDemoConfig {
            scenario,
            input,
            speed: 0.0,
            domain_id,
            log_level: LogLevel::Warn,
            timeout: Duration::from_secs(3600),
            namespace: "/".into(),
            baseline_over_dds: true,
        })
    }

    /// Whether the robot's nodes are in a namespace of their own.
    pub fn namespaced(&self) -> bool {
        self.namespace != "/"
    }
}

/// Everything the dataset demo produced.
#[derive(Debug, Clone)]
pub struct DatasetDemoOutcome {
    /// The run (its tracks booked from what came over DDS).
    pub run: DatasetRun,
    /// Its report.
    pub report: DatasetReport,
    /// The slam nodes' final counters (EKF-SLAM, then the baseline when over DDS).
    pub slam_nodes: Vec<SlamNodeSummary>,
    /// The replay's counts.
    pub replay: SimRunSummary,
    /// Wall time from the first sample to the last collected output, s.
    pub wall_time_s: f64,
}

impl DatasetDemoOutcome {
    /// No node dropped an input and the flow control never gave up.
    pub fn exact(&self) -> bool {
        self.slam_nodes.iter().all(|s| {
            s.counters.dropped_total() == 0
                && s.counters.applied_without_odometry == 0
                && s.pending_at_shutdown == 0
        }) && self.replay.flow_control_timeouts == 0
    }
}

/// One usable scan of the log, as the estimators are given it.
struct ExpectedScan {
    stamp_ns: i64,
    step: sim_node::dataset::DatasetStep,
    scan: sim_node::Scan,
}

/// The scans with usable detections and the detections the edge gate dropped in all.
fn expected_scans(input: &DatasetInput) -> Result<(Vec<ExpectedScan>, usize), DemoError> {
    let source = DatasetSource::new(&input.log, input.window)
        .map_err(|e| DemoError::Setup(e.to_string()))?;
    let mut scans = Vec::new();
    let mut dropped = 0;
    for step in source {
        if let Some((scan, d)) = step.usable_scan(input.max_abs_bearing_rad) {
            dropped += d;
            if !scan.detections.is_empty() {
                scans.push(ExpectedScan {
                    stamp_ns: step.stamp_ns,
                    step,
                    scan,
                });
            }
        }
    }
    Ok((scans, dropped))
}

/// What one collector received, by stamp.
#[derive(Default)]
struct Collected {
    associations: BTreeMap<i64, Associations>,
    states: BTreeMap<i64, SlamState>,
}

impl Collected {
    fn complete(&self, scans: &[i64]) -> bool {
        scans.iter().all(|t| self.associations.contains_key(t))
            && scans.last().is_none_or(|t| self.states.contains_key(t))
    }
}

/// The detection fates and innovation of one `slam/associations` message.
fn fates_of(a: &Associations) -> Result<(Vec<DetectionFate>, Option<BatchInnovation>), String> {
    a.validate()?;
    let fates = a
        .outcomes
        .iter()
        .zip(&a.landmark_ids)
        .zip(&a.reject_reasons)
        .map(|((&o, &id), why)| {
            let id = u32::try_from(id).map_err(|_| format!("landmark id {id}"));
            Ok(match o {
                Associations::INITIALIZED => DetectionFate::Initialized(id?),
                Associations::UPDATED | Associations::IGNORED => DetectionFate::Fused(id?),
                _ => DetectionFate::Rejected(why.clone()),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let innovation = (a.nis_dof > 0).then_some((a.nis, a.nis_dof as usize, a.innovation_log_det));
    Ok((fates, innovation))
}

/// Books the collected outputs of one estimator into its track, as the offline run books
/// the filter's own: every usable scan's associations, the state after it, and the final
/// map of confirmed landmarks (landmarks stay tentative from their founding until
/// `confirmed_ids` names them when the filter confirms after more than one sighting).
fn track_of(
    method: Method,
    confirm_count: u32,
    scans: &[ExpectedScan],
    edge_dropped: usize,
    c: &Collected,
    final_pose: [f64; 3],
) -> Result<DatasetTrack, String> {
    let mut track = TrackBuilder::new(method);
    track.edge_dropped(edge_dropped);
    let mut tentative: HashSet<i32> = HashSet::new();
    let mut last_state = None;
    for s in scans {
        let a = &c.associations[&s.stamp_ns];
        let state = c
            .states
            .get(&s.stamp_ns)
            .ok_or_else(|| format!("no slam/state at the scan stamped {} ns", s.stamp_ns))?;
        let (fates, innovation) = fates_of(a)?;
        if fates.len() != s.scan.detections.len() {
            return Err(format!(
                "{} outcomes for the {} detections at {} ns",
                fates.len(),
                s.scan.detections.len(),
                s.stamp_ns
            ));
        }
        for f in &fates {
            if let (DetectionFate::Initialized(id), true) = (f, confirm_count > 1) {
                tentative.insert(*id as i32);
            }
        }
        for id in a.confirmed_ids.iter().chain(&a.removed_ids) {
            tentative.remove(id);
        }
        let pose = state.robot_pose().ok_or("invalid slam/state")?;
        let cov = |i: usize, j: usize| state.covariance_entry(i, j).unwrap_or(f64::NAN);
        track.scan(
            &s.step,
            &s.scan,
            &ScanUpdate {
                fates,
                innovation,
                pose,
                pose_covariance: [0usize, 1, 2].map(|i| [0usize, 1, 2].map(|j| cov(i, j))),
            },
        );
        last_state = Some(state);
    }
    let confirmed: Vec<_> = last_state
        .map(|st| {
            st.landmark_ids
                .iter()
                .enumerate()
                .filter(|(_, id)| !tentative.contains(id))
                .filter_map(|(l, &id)| {
                    let p = st.landmark_position(l)?;
                    let (r, q) = (3 + 2 * l, 4 + 2 * l);
                    let cov = |i, j| st.covariance_entry(i, j).unwrap_or(f64::NAN);
                    Some((
                        u32::try_from(id).ok()?,
                        p,
                        [[cov(r, r), cov(r, q)], [cov(q, r), cov(q, q)]],
                    ))
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(track.finish(final_pose, confirmed))
}

/// Subscribes to one estimator's outputs and collects them until `done` and complete (or
/// `drain` after `done`).
async fn collect(
    domain: u16,
    identity: NodeIdentity,
    topics: SlamNodeTopics,
    scans: Vec<i64>,
    ready: watch::Sender<bool>,
    mut done: watch::Receiver<bool>,
    drain: Duration,
) -> Result<Collected, String> {
    let context = context(domain).map_err(|e| e.to_string())?;
    let mut node = ros_runtime::context::create_node(
        &context,
        &identity,
        ros2_client::NodeOptions::new().enable_rosout(false),
    )
    .map_err(|e| e.to_string())?;
    let spinner = tokio::spawn(node.spinner().map_err(|e| format!("{e:?}"))?.spin());
    let q = qos::sensor_reliable(1000);
    let assoc =
        pubsub::create_subscription_absolute::<Associations>(&mut node, &topics.associations, &q)
            .map_err(|e| e.to_string())?;
    let states = pubsub::create_subscription_absolute::<SlamState>(&mut node, &topics.state, &q)
        .map_err(|e| e.to_string())?;
    let t = Duration::from_secs(60);
    pubsub::wait_for_publisher(&node, &assoc, &topics.associations, t)
        .await
        .map_err(|e| e.to_string())?;
    pubsub::wait_for_publisher(&node, &states, &topics.state, t)
        .await
        .map_err(|e| e.to_string())?;
    let _ = ready.send(true);
    let mut c = Collected::default();
    let mut drain_deadline: Option<tokio::time::Instant> = None;
    {
        let a_stream = assoc.async_stream();
        let s_stream = states.async_stream();
        futures::pin_mut!(a_stream);
        futures::pin_mut!(s_stream);
        loop {
            if *done.borrow() {
                if c.complete(&scans) {
                    break;
                }
                let d = *drain_deadline.get_or_insert_with(|| tokio::time::Instant::now() + drain);
                if tokio::time::Instant::now() >= d {
                    break;
                }
            }
            tokio::select! {
                Some(Ok((m, _))) = a_stream.next() => {
                    c.associations.insert(m.header.stamp.to_nanos(), m);
                }
                Some(Ok((m, _))) = s_stream.next() => {
                    c.states.insert(m.header.stamp.to_nanos(), m);
                }
                _ = done.changed() => {}
                _ = tokio::time::sleep(Duration::from_millis(50)) => {}
            }
        }
    }
    drop(assoc);
    drop(states);
    ros_runtime::shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    drop(context);
    Ok(c)
}

/// The `--ros-args` of one robot's nodes in `namespace`: none in the root namespace;
/// otherwise the namespace, and `/tf` and `/tf_static` moved into it, so that each robot of
/// a fleet has its own TF tree with the usual frame names (`map`, `odom`, `base_link`), as
/// Nav2's multi-robot bringup has it, and no node reads the other robots' transforms.
pub fn robot_ros_args(namespace: &str) -> Vec<String> {
    if namespace == "/" {
        return Vec::new();
    }
    [
        format!("__ns:={namespace}"),
        "/tf:=tf".into(),
        "/tf_static:=tf_static".into(),
    ]
    .into_iter()
    .flat_map(|rule| ["-r".to_owned(), rule])
    .collect()
}

/// The fully qualified name of node `name` in `namespace`.
fn fqn(namespace: &str, name: &str) -> String {
    format!("{}/{name}", namespace.trim_end_matches('/'))
}

/// The scenario's log as the replay node publishes it: the window, the image-edge gate,
/// and the filter's noise as the σ of the published odometry and detections (so that a
/// slam node taking the messages' σ runs the scenario's filter).
pub fn replay_input(scenario: &DatasetScenario, input: &DatasetInput) -> ReplayInput {
    let f = &scenario.filter;
    ReplayInput {
        log: input.log.clone(),
        window: input.window,
        max_abs_bearing_rad: input.max_abs_bearing_rad,
        odometry_noise_std: OdometryNoiseStd {
            v_mps: f.motion_noise_std.v_mps,
            omega_radps: f.motion_noise_std.omega_radps,
        },
        sensor_noise_std: SensorNoiseStd {
            range_m: f.observation_noise_std.range_m,
            bearing_rad: f.observation_noise_std.bearing_rad,
        },
    }
}

/// The parameters file (`/**: ros__parameters:`) of the EKF-SLAM node this demo runs for
/// `scenario`, for a `slam_node` process fed by `dataset_player` (`--print-slam-params`):
/// the scenario's filter, initial pose 0, `odometry_source: twist`, the filter's sensor
/// noise, a state after every scan, reliable input, and `use_sim_time: false` (stamps come
/// from the odometry either way).
pub fn slam_params_yaml(scenario: &DatasetScenario) -> Result<String, DemoError> {
    let filter = Method::EkfSlam.filter_config(&scenario.filter);
    let options = filter_node_options(&filter, [0.0; 3], args_of(&[], &[])?, true)?;
    let mut params = serde_yaml_ng::Mapping::new();
    for (k, v) in options.params {
        params.insert(k.into(), v);
    }
    params.insert("use_sim_time".into(), false.into());
    let mut section = serde_yaml_ng::Mapping::new();
    section.insert("ros__parameters".into(), params.into());
    let mut doc = serde_yaml_ng::Mapping::new();
    doc.insert("/**".into(), section.into());
    serde_yaml_ng::to_string(&doc).map_err(|e| DemoError::Setup(e.to_string()))
}

fn start_slam(
    cfg: &DatasetDemoConfig,
    method: Method,
    args: ros_runtime::RosArgs,
    publish_tf: bool,
) -> Result<SpawnedSlamNode, DemoError> {
    let filter = method.filter_config(&cfg.scenario.filter);
    let mut options = filter_node_options(&filter, [0.0; 3], args, publish_tf)?;
    if cfg.namespaced() {
        // A namespaced robot's player publishes no `/clock` (see `DatasetDemoConfig::
        // namespace`); every output is stamped with its odometry's stamp either way.
        options = options
            .with_param("use_sim_time", false)
            .map_err(|e| DemoError::Setup(format!("slam_node parameter: {e}")))?;
    }
    Ok(spawn_slam_node(context(cfg.domain_id)?, options))
}

/// One estimator of the demo, started.
struct Estimator {
    method: Method,
    name: String,
    node: SpawnedSlamNode,
}

fn stop_all(estimators: Vec<Estimator>) {
    for e in estimators {
        let _ = e.node.stop.send(());
    }
}

/// Runs the dataset demo (see the module documentation).
pub async fn run_dataset_demo(cfg: &DatasetDemoConfig) -> Result<DatasetDemoOutcome, DemoError> {
    let setup_timeout = Duration::from_secs(60);
    let setup = |e: String| DemoError::Setup(e);
    let ns = cfg.namespace.as_str();
    let robot_args = robot_ros_args(ns);
    let player_args = args_of(&[], &robot_args)?;
    let player_id = player_args
        .node_identity("dataset_player", "/")
        .map_err(|e| setup(e.to_string()))?;
    let resolve = |t: &str| {
        player_args
            .resolve_topic(&player_id, t)
            .map_err(|e| setup(e.to_string()))
    };
    let (odom, detections) = (resolve("odom")?, resolve("landmark_detections")?);
    let mut estimators = vec![Estimator {
        method: Method::EkfSlam,
        name: fqn(ns, "slam_node"),
        node: start_slam(cfg, Method::EkfSlam, args_of(&[], &robot_args)?, true)?,
    }];
    if cfg.baseline_over_dds {
        let baseline_ns = fqn(ns, BASELINE_NAMESPACE.trim_start_matches('/'));
        let args = baseline_args(&baseline_ns, &odom, &detections)?;
        estimators.push(Estimator {
            method: Method::OdometryOnly,
            name: fqn(&baseline_ns, "slam_node"),
            node: start_slam(cfg, Method::OdometryOnly, args, false)?,
        });
    }
    let mut ready_topics = Vec::new();
    for e in &mut estimators {
        match ready(&mut e.node.progress, setup_timeout).await {
            Some(p) => ready_topics.push(p.topics),
            None => {
                let name = e.name.clone();
                stop_all(estimators);
                return Err(setup(format!("{name} did not start")));
            }
        }
    }

    let (scans, edge_dropped) = expected_scans(&cfg.input)?;
    let stamps: Vec<i64> = scans.iter().map(|s| s.stamp_ns).collect();
    let (done_tx, done_rx) = watch::channel(false);
    let mut collectors = Vec::new();
    for (e, topics) in estimators.iter().zip(&ready_topics) {
        let node_ns = e.name.trim_end_matches("/slam_node");
        let node_ns = if node_ns.is_empty() { "/" } else { node_ns };
        let id = NodeIdentity::new("evaluator", node_ns).map_err(|e| setup(e.to_string()))?;
        let (ready_tx, mut ready_rx) = watch::channel(false);
        let task = tokio::spawn(collect(
            cfg.domain_id,
            id,
            topics.clone(),
            stamps.clone(),
            ready_tx,
            done_rx.clone(),
            Duration::from_secs(20),
        ));
        let ok = tokio::time::timeout(setup_timeout, ready_rx.wait_for(|r| *r)).await;
        if !matches!(ok, Ok(Ok(_))) {
            let why = format!("the collector in {node_ns} did not start");
            stop_all(estimators);
            return Err(setup(why));
        }
        collectors.push(task);
    }
    // The estimators' writers must have matched the collectors' readers (discovery is not
    // symmetric, and slam/associations goes only to matched readers).
    for e in estimators.iter_mut() {
        let matched = e.node.progress.wait_for(|p| p.associations_readers > 0);
        if !matches!(
            tokio::time::timeout(setup_timeout, matched).await,
            Ok(Ok(_))
        ) {
            let why = format!("{}'s slam/associations never matched its collector", e.name);
            stop_all(estimators);
            return Err(setup(why));
        }
    }

    let mut params = SimNodeParams {
        speed: cfg.speed,
        min_subscribers: estimators.len() as u64,
        exit_when_done: true,
        linger_s: 0.2,
        evaluate: false,
        publish_clock: !cfg.namespaced(),
        ..SimNodeParams::default()
    };
    params.flow_control.pose_topics = ready_topics.iter().map(|t| t.pose.clone()).collect();
    params.flow_control.state_topics = ready_topics.iter().map(|t| t.state.clone()).collect();
    let player_name = player_id.fully_qualified_name();
    let setup_player = ReplaySetup {
        args: player_args.clone(),
        identity: player_id,
        options: ros2_client::NodeOptions::new().enable_rosout(false),
        params,
        input: replay_input(&cfg.scenario, &cfg.input),
        log_level: Some(cfg.log_level),
        wait_for_flow_publishers: true,
        progress: None,
    };
    let started = Instant::now();
    let player_context = context(cfg.domain_id)?;
    let replay = tokio::time::timeout(
        cfg.timeout,
        run_replay_node(&player_context, setup_player, std::future::pending()),
    )
    .await;
    drop(player_context);
    let _ = done_tx.send(true);
    let node_err = |node: &str, reason: String| DemoError::Node {
        node: node.into(),
        reason,
    };
    let replay = match replay {
        Ok(r) => r.map_err(|e| node_err(&player_name, e.to_string())),
        Err(_) => Err(DemoError::Timeout(cfg.timeout)),
    };
    let mut collected = Vec::new();
    for (e, c) in estimators.iter().zip(collectors) {
        let name = e.name.replace("/slam_node", "/evaluator");
        collected.push(Some(
            c.await
                .map_err(|e| e.to_string())
                .and_then(|r| r)
                .map_err(|r| node_err(&name, r)),
        ));
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    let mut names = Vec::new();
    let mut tasks = Vec::new();
    for e in estimators {
        let _ = e.node.stop.send(());
        names.push((e.method, e.name));
        tasks.push(e.node.task);
    }
    let mut summaries = Vec::new();
    for ((_, name), task) in names.iter().zip(tasks) {
        summaries.push(
            task.await
                .map_err(|e| e.to_string())
                .and_then(|r| r.map_err(|e| e.to_string()))
                .map_err(|r| node_err(name, r))?,
        );
    }
    let replay = replay?;
    let mut tracks = Vec::new();
    for method in Method::ALL {
        let filter = method.filter_config(&cfg.scenario.filter);
        let Some(i) = names.iter().position(|(m, _)| *m == method) else {
            // Not run over DDS: the offline run's own track.
            let t = Instant::now();
            let track = crate::dataset_run::run_filter(&cfg.input, &filter)
                .map_err(|e| setup(e.to_string()))?;
            tracks.push((track, t.elapsed().as_secs_f64()));
            continue;
        };
        let evaluator = names[i].1.replace("/slam_node", "/evaluator");
        let c = collected[i].take().expect("one collector per estimator")?;
        if !c.complete(&stamps) {
            return Err(node_err(
                &evaluator,
                format!(
                    "{} of {} scans' associations arrived",
                    c.associations.len(),
                    stamps.len()
                ),
            ));
        }
        let track = track_of(
            method,
            filter.confirm_count,
            &scans,
            edge_dropped,
            &c,
            summaries[i].filter.pose(),
        )
        .map_err(|e| node_err(&evaluator, e))?;
        tracks.push((track, wall_time_s));
    }
    let run = DatasetRun {
        scenario: cfg.scenario.name.clone(),
        input: cfg.input.clone(),
        tracks,
    };
    Ok(DatasetDemoOutcome {
        report: DatasetReport::new(&run),
        run,
        slam_nodes: summaries,
        replay,
        wall_time_s,
    })
}

/// The path of a dataset scenario (a YAML file with a top-level `dataset` key), if `arg`
/// names one.
pub fn dataset_scenario_path(arg: &str) -> anyhow::Result<Option<std::path::PathBuf>> {
    use anyhow::Context as _;
    let Some(path) = crate::dataset_run::scenario::resolve(arg) else {
        return Ok(None);
    };
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Ok(crate::dataset_run::scenario::is_dataset_scenario(&text).then_some(path))
}

/// The demo of `path` as `ekf-slam demo` runs it: `args`' speed and log level on `domain`.
pub(crate) fn config_of(
    path: &std::path::Path,
    args: &super::DemoArgs,
    domain: u16,
) -> anyhow::Result<DatasetDemoConfig> {
    anyhow::ensure!(
        args.seed.is_none() && args.record.is_none(),
        "--seed and --record do not apply to a recorded run"
    );
    let mut cfg = DatasetDemoConfig::load(path, domain)?;
    cfg.speed = args.speed;
    cfg.log_level = if args.verbose {
        LogLevel::Info
    } else {
        LogLevel::Warn
    };
    Ok(cfg)
}

/// The runtime the demo's nodes share (two workers: the machine the demo targets).
pub(crate) fn demo_runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    use anyhow::Context as _;
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")
}

/// Writes `report.json` and `map.svg` of `outcome` to `out`; returns the files written.
pub(crate) fn write_outputs(
    outcome: &DatasetDemoOutcome,
    out: &std::path::Path,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    crate::output::create_dir(out)?;
    let mut files = crate::output::OutputDir::new(out);
    files.write("report.json", &(outcome.report.to_json() + "\n"))?;
    let title = format!("{}: aligned map (over DDS)", outcome.run.scenario);
    files.write(
        "map.svg",
        &crate::plot::dataset_map::dataset_map_svg(&outcome.run, &title)?,
    )?;
    Ok(files.into_written())
}

/// One line per slam node with what it dropped or applied out of order, e.g.
/// `/robot2/slam_node: 0 dropped, 0 without odometry, 0 late, 0 pending at shutdown`.
pub fn drops_lines(outcome: &DatasetDemoOutcome) -> Vec<String> {
    outcome
        .slam_nodes
        .iter()
        .map(|s| {
            let c = &s.counters;
            let mut line = format!(
                "{}: {} dropped, {} without odometry, {} late, {} pending at shutdown",
                s.node,
                c.dropped_total(),
                c.applied_without_odometry,
                c.applied_late,
                s.pending_at_shutdown
            );
            for (reason, n) in &c.dropped {
                line.push_str(&format!(" {reason}={n}"));
            }
            line
        })
        .collect()
}

/// The line after the table: what went over DDS, and where the files are.
pub(crate) fn over_dds_line(
    outcome: &DatasetDemoOutcome,
    written: usize,
    out: &std::path::Path,
) -> String {
    format!(
        "over DDS: {} steps, {} scans, {} detections in {:.2} s; wrote {} files to {}",
        outcome.replay.steps,
        outcome.replay.scans,
        outcome.replay.detections,
        outcome.wall_time_s,
        written,
        out.display()
    )
}

/// `ekf-slam demo DATASET_SCENARIO [--json] [--speed X] [--out DIR]`: the table (or JSON)
/// of `ekf-slam run` on the same file, and `report.json` + `map.svg` in the output
/// directory.
pub fn main(path: &std::path::Path, args: &super::DemoArgs, domain: u16) -> anyhow::Result<()> {
    let cfg = config_of(path, args, domain)?;
    if !args.quiet {
        eprintln!(
            "ekf-slam demo: {} (robot {} log) over DDS, domain {domain} (loopback only): \
             /dataset_player, /slam_node, /baseline/slam_node, /evaluator, /baseline/evaluator",
            cfg.scenario.name, cfg.input.log.robot
        );
    }
    let outcome = demo_runtime()?.block_on(async {
        let mut signals = ros_runtime::ShutdownSignal::install()?;
        tokio::select! {
            r = run_dataset_demo(&cfg) => anyhow::Ok(r?),
            _ = signals.wait() => Err(DemoError::Interrupted.into()),
        }
    })?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| std::path::PathBuf::from("out/demo").join(&cfg.scenario.name));
    let written = write_outputs(&outcome, &out)?;
    if args.json {
        println!("{}", outcome.report.to_json());
    } else {
        print!("{}", outcome.report.text_table());
        println!("{}", over_dds_line(&outcome, written.len(), &out));
    }
    if !outcome.exact() {
        eprintln!(
            "warning: a slam node dropped inputs or the flow control gave up ({} times): the \
             numbers may differ from `ekf-slam run`\n  {}",
            outcome.replay.flow_control_timeouts,
            drops_lines(&outcome).join("\n  ")
        );
    }
    Ok(())
}
