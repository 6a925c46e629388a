//! `ekf-slam demo A.yaml B.yaml …`: several robots of one recorded run replayed at once on
//! one DDS domain, each robot's nodes in its own namespace `/robotN` (N = the scenario's
//! `dataset.robot`). Each robot is the dataset demo ([`super::dataset`]) in that
//! namespace, all running concurrently in one process:
//!
//! | node | what |
//! |---|---|
//! | `/robotN/dataset_player` | `/robotN/odom`, `/robotN/landmark_detections`, odom → base_link on `/robotN/tf`; no `/clock` |
//! | `/robotN/slam_node` | EKF-SLAM (`use_sim_time: false`), `/robotN/slam/…`, map → odom on `/robotN/tf` |
//! | `/robotN/evaluator` | collects `/robotN/slam/associations` and `/robotN/slam/state` |
//!
//! * TF: each robot has its own tree on `/robotN/tf` with the usual frame names
//!   (`map`, `odom`, `base_link`), the layout of Nav2's multi-robot bringup: each robot's
//!   map frame is its own start pose, so the trees have nothing to connect, and no slam
//!   node reads the other robots' transforms.
//! * Time: the players publish no `/clock`. Each paces on its own slam node, so the five
//!   replays run at five paces and one shared clock would jump back and forth; every slam
//!   output is stamped with the odometry it refers to, so nothing needs it.
//! * The odometry-only baseline is the offline run's (one slam node per robot keeps the
//!   process at 15 DDS participants).
//!
//! Every robot's report is compared with its offline run (`ekf-slam run` of the same file,
//! computed here): equal means every field but the wall-clock `run_time_s`.

use std::collections::BTreeSet;
use std::path::PathBuf;

use super::dataset::{run_dataset_demo, DatasetDemoConfig, DatasetDemoOutcome};
use super::DemoError;
use crate::dataset_run::report::DatasetReport;

/// One robot of the fleet: what came over DDS and how it compares with the offline run.
#[derive(Debug, Clone)]
pub struct RobotOutcome {
    /// The robot's namespace.
    pub namespace: String,
    /// What the robot's dataset demo produced.
    pub outcome: DatasetDemoOutcome,
    /// `ekf-slam run` of the same scenario.
    pub offline: DatasetReport,
}

impl RobotOutcome {
    /// The report over DDS equals the offline one in every field but `run_time_s`.
    pub fn equal_to_offline(&self) -> bool {
        without_run_time(&self.outcome.report) == without_run_time(&self.offline)
    }
}

/// The report as JSON with the wall-clock run times zeroed.
fn without_run_time(r: &DatasetReport) -> String {
    let mut r = r.clone();
    for m in &mut r.methods {
        m.run_time_s = 0.0;
    }
    r.to_json()
}

/// The namespace of the robot a dataset demo replays.
pub fn robot_namespace(cfg: &DatasetDemoConfig) -> String {
    format!("/robot{}", cfg.input.log.robot)
}

/// `cfgs` as fleet members: each in its robot's namespace, the baseline offline. Two
/// scenarios of the same robot would share a namespace, so they are refused.
pub fn into_fleet(mut cfgs: Vec<DatasetDemoConfig>) -> Result<Vec<DatasetDemoConfig>, DemoError> {
    let mut seen = BTreeSet::new();
    for c in &mut cfgs {
        c.namespace = robot_namespace(c);
        c.baseline_over_dds = false;
        if !seen.insert(c.namespace.clone()) {
            return Err(DemoError::Setup(format!(
                "two scenarios replay robot {} ({}): each robot runs once, in {}",
                c.input.log.robot, c.scenario.name, c.namespace
            )));
        }
    }
    Ok(cfgs)
}

/// Everything the fleet demo produced.
#[derive(Debug, Clone)]
pub struct FleetOutcome {
    /// Per robot, in the order given.
    pub robots: Vec<RobotOutcome>,
    /// Wall time of the replays, all robots at once (s).
    pub replay_wall_time_s: f64,
    /// Wall time of the offline runs that follow them (s).
    pub offline_wall_time_s: f64,
}

/// Runs every robot's dataset demo at once, then each robot's offline run.
pub async fn run_fleet_demo(cfgs: &[DatasetDemoConfig]) -> Result<FleetOutcome, DemoError> {
    let started = std::time::Instant::now();
    let tasks: Vec<_> = cfgs
        .iter()
        .cloned()
        .map(|cfg| tokio::spawn(async move { run_dataset_demo(&cfg).await }))
        .collect();
    let mut outcomes = Vec::new();
    for (cfg, task) in cfgs.iter().zip(tasks) {
        let outcome = task.await.map_err(|e| DemoError::Node {
            node: cfg.namespace.clone(),
            reason: e.to_string(),
        })??;
        outcomes.push(outcome);
    }
    let replay_wall_time_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let mut robots = Vec::new();
    for (cfg, outcome) in cfgs.iter().zip(outcomes) {
        let run = crate::dataset_run::run_on(&cfg.scenario, cfg.input.clone())
            .map_err(|e| DemoError::Setup(format!("offline run of {}: {e}", cfg.scenario.name)))?;
        robots.push(RobotOutcome {
            namespace: cfg.namespace.clone(),
            offline: DatasetReport::new(&run),
            outcome,
        });
    }
    Ok(FleetOutcome {
        robots,
        replay_wall_time_s,
        offline_wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// The `--json` object: per robot its namespace, report, slam node counters, whether the
/// replay was lossless, and whether it equals the offline run.
pub fn fleet_json(fleet: &FleetOutcome) -> serde_json::Value {
    let robots: Vec<_> = fleet
        .robots
        .iter()
        .map(|r| {
            let report: serde_json::Value =
                serde_json::from_str(&r.outcome.report.to_json()).expect("a report is JSON");
            let nodes: Vec<_> = r
                .outcome
                .slam_nodes
                .iter()
                .map(|s| {
                    let c = &s.counters;
                    serde_json::json!({
                        "node": s.node,
                        "dropped_total": c.dropped_total(),
                        "dropped": c
                            .dropped
                            .iter()
                            .map(|(k, v)| (k.as_str().to_owned(), serde_json::json!(v)))
                            .collect::<serde_json::Map<_, _>>(),
                        "applied_without_odometry": c.applied_without_odometry,
                        "applied_late": c.applied_late,
                        "pending_at_shutdown": s.pending_at_shutdown,
                        "odometry_received": c.odometry_received,
                        "detection_messages_applied": c.detection_messages_applied,
                    })
                })
                .collect();
            serde_json::json!({
                "namespace": r.namespace,
                "report": report,
                "slam_nodes": nodes,
                "flow_control_timeouts": r.outcome.replay.flow_control_timeouts,
                "exact": r.outcome.exact(),
                "equal_to_offline": r.equal_to_offline(),
                "wall_time_s": r.outcome.wall_time_s,
            })
        })
        .collect();
    serde_json::json!({
        "robots": robots,
        "replay_wall_time_s": fleet.replay_wall_time_s,
        "offline_wall_time_s": fleet.offline_wall_time_s,
    })
}

/// `ekf-slam demo A.yaml B.yaml … [--json] [--speed X] [--out DIR]`: per robot the table
/// (or JSON) of `ekf-slam run` on its file, its slam node's drops and whether it equals the
/// offline run; `DIR/robotN/report.json` + `map.svg` [default DIR: out/demo/fleet].
pub fn main(paths: &[PathBuf], args: &super::DemoArgs, domain: u16) -> anyhow::Result<()> {
    let cfgs = paths
        .iter()
        .map(|p| super::dataset::config_of(p, args, domain))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let cfgs = into_fleet(cfgs)?;
    if !args.quiet {
        let list: Vec<_> = cfgs
            .iter()
            .map(|c| format!("{} in {}", c.scenario.name, c.namespace))
            .collect();
        eprintln!(
            "ekf-slam demo: {} robots over DDS, domain {domain} (loopback only): {}; each \
             robot's dataset_player, slam_node and evaluator in its namespace, the baseline \
             offline",
            cfgs.len(),
            list.join(", ")
        );
    }
    let fleet = super::dataset::demo_runtime()?.block_on(async {
        let mut signals = ros_runtime::ShutdownSignal::install()?;
        tokio::select! {
            r = run_fleet_demo(&cfgs) => anyhow::Ok(r?),
            _ = signals.wait() => Err(DemoError::Interrupted.into()),
        }
    })?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/demo/fleet"));
    let mut text = String::new();
    for r in &fleet.robots {
        let dir = out.join(r.namespace.trim_start_matches('/'));
        let written = super::dataset::write_outputs(&r.outcome, &dir)?;
        text.push_str(&format!("== {} ==\n", r.namespace));
        text.push_str(&r.outcome.report.text_table());
        text.push_str(&super::dataset::over_dds_line(
            &r.outcome,
            written.len(),
            &dir,
        ));
        text.push('\n');
        for line in super::dataset::drops_lines(&r.outcome) {
            text.push_str(&format!("{line}\n"));
        }
        text.push_str(&format!(
            "equal to offline: {}\n\n",
            if r.equal_to_offline() { "yes" } else { "no" }
        ));
    }
    if args.json {
        println!("{}", fleet_json(&fleet));
    } else {
        print!("{text}");
        println!(
            "{} robots replayed at once in {:.2} s; their offline runs took {:.2} s",
            fleet.robots.len(),
            fleet.replay_wall_time_s,
            fleet.offline_wall_time_s
        );
    }
    let differ: Vec<_> = fleet
        .robots
        .iter()
        .filter(|r| !r.equal_to_offline())
        .map(|r| r.namespace.as_str())
        .collect();
    if !differ.is_empty() {
        eprintln!(
            "warning: {} differ from their offline runs",
            differ.join(", ")
        );
    }
    Ok(())
}
